"""The shared adapter and device: requested once per process, preferring Vulkan."""

from __future__ import annotations

import contextlib
import os
import stat
import tempfile
import threading
from typing import TYPE_CHECKING

from ..runtime.cache_folder import home_folder

if TYPE_CHECKING:  # wgpu is imported only when a device is wanted
    import wgpu


class NoGPUError(RuntimeError):
    """No usable WebGPU adapter or device could be obtained."""


class UnknownAdapterError(NoGPUError, ValueError):
    """The adapter asked for (--adapter, $WGPU_SKYBOX_ADAPTER) is not on this machine."""


_INSTALL_HINT = (
    "install a GPU driver with Vulkan support, or Debian's mesa-vulkan-drivers for "
    "software Vulkan (lavapipe)"
)


def quiet_driver_environment() -> None:
    """Give the drivers the folders they look for, so that they print nothing.

    Vulkan loaders print 'XDG_RUNTIME_DIR is invalid or not set' on every adapter
    request when it is unset or unusable, and Mesa's drivers 'Failed to create ... for
    shader cache' when their cache folder cannot be made (HOME unset or read-only, as
    for Debian's nobody, or XDG_CACHE_HOME relative); a clean command line wants
    silence. Each gets a private 0700 folder then, and keeps working as it would.
    """
    if not _usable_folder(os.environ.get("XDG_RUNTIME_DIR")):
        os.environ["XDG_RUNTIME_DIR"] = _private_folder("runtime")
    if not any(os.environ.get(n) for n in ("MESA_SHADER_CACHE_DIR", "MESA_SHADER_CACHE_DISABLE")):
        # Mesa's own choice: $XDG_CACHE_HOME (as given), else ~/.cache.
        home = home_folder()
        base = os.environ.get("XDG_CACHE_HOME") or (home and os.path.join(home, ".cache"))
        try:
            if not base or not os.path.isabs(base):
                raise OSError("no home, or a relative cache folder")
            for folder in (base, os.path.join(base, "mesa_shader_cache")):
                with contextlib.suppress(FileExistsError):
                    os.mkdir(folder)  # one level at a time, as Mesa does: never a home
        except OSError:
            os.environ["MESA_SHADER_CACHE_DIR"] = _private_folder("mesa-shader-cache")


def _usable_folder(path: str | None) -> bool:
    """An existing folder of this user's."""
    try:
        info = os.stat(path) if path else None
    except OSError:
        return False
    return info is not None and stat.S_ISDIR(info.st_mode) and info.st_uid == os.getuid()


def _private_folder(name: str) -> str:
    folder = os.path.join(tempfile.gettempdir(), f"wgpu-skybox-{name}-{os.getuid()}")
    os.makedirs(folder, mode=0o700, exist_ok=True)
    os.chmod(folder, 0o700)
    return folder


# Optional features we use when the adapter has them (timings in the benchmarks).
WANTED_FEATURES = ("timestamp-query", "float32-filterable")
ADAPTER_ENV = "WGPU_SKYBOX_ADAPTER"
# Hardware first: a machine with a GPU and lavapipe renders on the GPU.
_TYPE_ORDER = {"DiscreteGPU": 0, "IntegratedGPU": 1, "CPU": 3}
_BACKEND_ORDER = {"Vulkan": 0, "Metal": 0, "D3D12": 1, "OpenGL": 2}

_device_lock = threading.Lock()
_devices: dict[str, object] = {}
_preference: str | None = None
_queue_locks: dict[int, threading.RLock] = {}


def adapter_name(adapter) -> str:
    """'device via backend (type)': how adapters are named to the user."""
    info = adapter.info
    return (
        f"{info.get('device') or '?'} via {info.get('backend_type', '?')}"
        f" ({info.get('adapter_type', '?')})"
    )


def _matches(adapter, wanted: str) -> bool:
    info = adapter.info
    words = " ".join(
        str(info.get(k, "")) for k in ("device", "backend_type", "adapter_type", "vendor")
    )
    return wanted.lower() in words.lower()


def choose_adapter(adapters: list, wanted: str | None = None) -> wgpu.GPUAdapter:
    """The adapter to use: the best match of ``wanted``, hardware before software.

    ``wanted`` is a case-insensitive part of the adapter's name, backend or type
    ("vulkan", "llvmpipe", "discrete"), or "#N": the N-th adapter (from 0) in that
    order, hardware first (a Ray worker's GPU, sweeps/on_ray.py); None or blank takes
    the best adapter. Raises NoGPUError, listing the adapters there are, when none
    matches.
    """
    if not adapters:
        raise NoGPUError(f"no WebGPU adapter was found: {_INSTALL_HINT}")
    wanted = (wanted or "").strip()
    if wanted.startswith("#") and wanted[1:].isdigit():
        ordered = sorted(adapters, key=lambda a: adapter_rank(a.info))
        if int(wanted[1:]) >= len(ordered):
            names = "; ".join(adapter_name(a) for a in ordered)
            raise UnknownAdapterError(
                f"no adapter {wanted} here: there are {len(ordered)} ({names}), from #0"
            )
        return ordered[int(wanted[1:])]
    candidates = [a for a in adapters if _matches(a, wanted)] if wanted else list(adapters)
    if not candidates:
        names = "; ".join(adapter_name(a) for a in adapters)
        raise UnknownAdapterError(
            f"no adapter matches {wanted[:60]!r}; the adapters here are: {names} "
            f"(give a part of one of these names, e.g. its backend)"
        )
    return min(candidates, key=lambda a: adapter_rank(a.info))


def adapter_rank(info) -> tuple[int, int]:
    """Sort key of an adapter's info: discrete, integrated, other, then CPU; Vulkan first."""
    return (
        _TYPE_ORDER.get(info.get("adapter_type"), 2),
        _BACKEND_ORDER.get(info.get("backend_type"), 3),
    )


_primary_first = False


def primary_backends_first() -> None:
    """Let the first listing of adapters ask Vulkan, Metal and D3D12 only (3-5 ms here,
    against 43-59 ms for every backend, OpenGL's set-up being most of it), and every
    backend only when those find none. For a one-shot process that names no adapter
    (the command line): wgpu's instance is made once, for the whole process."""
    global _primary_first
    _primary_first = True


def _enumerate(wgpu) -> list:
    global _primary_first
    if _primary_first:
        _primary_first = False
        try:
            from wgpu.backends.wgpu_native import _helpers, extras

            if _helpers._the_instance is None:
                extras.set_instance_extras(backends=["Primary"])
                found = list(wgpu.gpu.enumerate_adapters_sync())
                if found:
                    return found
                # None there: a fresh instance over every backend (nothing uses this one).
                _helpers._the_instance = None
                extras.set_instance_extras(backends=["All"])
        except (ImportError, AttributeError, KeyError, TypeError):
            pass  # another wgpu-py: its own default instance, every backend
    return list(wgpu.gpu.enumerate_adapters_sync())


def list_adapters() -> list:
    """Every adapter wgpu can see (NoGPUError when the backend itself fails)."""
    quiet_driver_environment()
    from ..runtime import cffi_cache

    cffi_cache.install()  # wgpu's header from the cache, not parsed again at each start
    from ..runtime.fast_cffi import install

    install()  # and the C type strings cffi would re-parse one by one, from the import on
    import wgpu

    try:
        return _enumerate(wgpu)
    except Exception as exc:  # noqa: BLE001 - any backend failure means "no GPU"
        raise NoGPUError(f"no WebGPU adapter could be listed ({exc}): {_INSTALL_HINT}") from exc


def prefer_adapter(wanted: str | None) -> None:
    """Set the adapter choice of later ``get_device()`` calls (the CLI's --adapter)."""
    global _preference
    if wanted is not None and not isinstance(wanted, str):
        raise TypeError(f"the adapter choice must be a string, not {type(wanted).__name__}")
    _preference = wanted


def wanted_adapter() -> str:
    """The adapter asked for: prefer_adapter()'s choice, else $WGPU_SKYBOX_ADAPTER."""
    wanted = _preference if _preference is not None else os.environ.get(ADAPTER_ENV, "")
    return wanted.strip()


def get_device(adapter: str | None = None) -> wgpu.GPUDevice:
    """Return the process-wide ``wgpu.GPUDevice`` (one per adapter), or raise NoGPUError.

    ``adapter`` chooses it as ``choose_adapter`` describes; None uses
    ``wanted_adapter()``. Safe to call from several threads.
    """
    if adapter is not None and not isinstance(adapter, str):
        raise TypeError(f"adapter must be a string, not {type(adapter).__name__}")
    wanted = wanted_adapter() if adapter is None else adapter.strip()
    with _device_lock:
        device = _devices.get(wanted.lower())
        if device is None:
            device = _devices[wanted.lower()] = _create_device(wanted)
    return device


def _create_device(wanted: str):
    chosen = choose_adapter(list_adapters(), wanted)
    features = [f for f in WANTED_FEATURES if f in chosen.features]
    limits = {
        "max-texture-dimension-2d": chosen.limits["max-texture-dimension-2d"],
        "max-buffer-size": chosen.limits["max-buffer-size"],
    }
    try:
        return chosen.request_device_sync(
            label="wgpu-skybox device",
            required_features=features,
            required_limits=limits,
        )
    except Exception as exc:  # noqa: BLE001
        raise NoGPUError(f"the WebGPU device could not be created: {exc}") from exc


def device_lock(device) -> threading.RLock:
    """The lock that serialises frames (encode, submit, read back) on ``device``."""
    with _device_lock:
        return _queue_locks.setdefault(id(device), threading.RLock())


def adapter_summary() -> str:
    """One line naming the adapter in use, for logs and benchmarks."""
    return adapter_name(get_device().adapter)
