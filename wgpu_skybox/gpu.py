"""The shared adapter and device: requested once per process, preferring Vulkan."""

from __future__ import annotations

import os
import stat
import tempfile
from functools import cache


class NoGPUError(RuntimeError):
    """No usable WebGPU adapter or device could be obtained."""


_INSTALL_HINT = (
    "install a GPU driver with Vulkan support, or Debian's mesa-vulkan-drivers for "
    "software Vulkan (lavapipe)"
)


def quiet_runtime_dir() -> None:
    """Point XDG_RUNTIME_DIR at a private 0700 folder when it is unset or unusable.

    Vulkan loaders print 'XDG_RUNTIME_DIR is invalid or not set' on every adapter
    request otherwise; a clean command line wants silence.
    """
    current = os.environ.get("XDG_RUNTIME_DIR")
    if current:
        try:
            info = os.stat(current)
            if stat.S_ISDIR(info.st_mode) and info.st_uid == os.getuid():
                return
        except OSError:
            pass
    folder = os.path.join(tempfile.gettempdir(), f"wgpu-skybox-runtime-{os.getuid()}")
    os.makedirs(folder, mode=0o700, exist_ok=True)
    os.chmod(folder, 0o700)
    os.environ["XDG_RUNTIME_DIR"] = folder


# Optional features we use when the adapter has them (timings in the benchmarks).
WANTED_FEATURES = ("timestamp-query", "float32-filterable")


@cache
def get_device():
    """Return the process-wide ``wgpu.GPUDevice``, or raise NoGPUError."""
    quiet_runtime_dir()
    import wgpu

    try:
        adapters = wgpu.gpu.enumerate_adapters_sync()
    except Exception as exc:  # noqa: BLE001 - any backend failure means "no GPU"
        raise NoGPUError(f"no WebGPU adapter could be listed ({exc}): {_INSTALL_HINT}") from exc
    if not adapters:
        raise NoGPUError(f"no WebGPU adapter was found: {_INSTALL_HINT}")
    # Vulkan (lavapipe on machines without a GPU) before OpenGL and the rest.
    order = {"Vulkan": 0, "Metal": 0, "D3D12": 1, "OpenGL": 2}
    adapters.sort(key=lambda a: order.get(a.info.get("backend_type"), 3))
    adapter = adapters[0]
    features = [f for f in WANTED_FEATURES if f in adapter.features]
    limits = {
        "max-texture-dimension-2d": adapter.limits["max-texture-dimension-2d"],
        "max-buffer-size": adapter.limits["max-buffer-size"],
    }
    try:
        return adapter.request_device_sync(
            label="wgpu-skybox device",
            required_features=features,
            required_limits=limits,
        )
    except Exception as exc:  # noqa: BLE001
        raise NoGPUError(f"the WebGPU device could not be created: {exc}") from exc


def adapter_summary() -> str:
    """One line naming the adapter in use, for logs and benchmarks."""
    info = get_device().adapter.info
    return f"{info.get('device', '?')} via {info.get('backend_type', '?')}"
