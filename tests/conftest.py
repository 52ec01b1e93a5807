"""Shared fixtures: one real wgpu device per session (lavapipe here), Xvfb for windows."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, settings

REPO = Path(__file__).resolve().parent.parent
IN_CI = os.environ.get("CI", "").lower() in ("1", "true", "yes")

# Under CI the property tests draw the same examples every run, so a red run can be
# reproduced; locally they explore new examples each time.
settings.register_profile("ci", derandomize=True, suppress_health_check=[HealthCheck.too_slow])
settings.load_profile("ci" if IN_CI else "default")


@pytest.fixture(scope="session", autouse=True)
def private_cache(tmp_path_factory):
    """Keep the baked-sky cache of the tests (and their subprocesses) out of ~/.cache."""
    folder = tmp_path_factory.mktemp("cache")
    previous = os.environ.get("XDG_CACHE_HOME")
    os.environ["XDG_CACHE_HOME"] = str(folder)
    yield folder
    if previous is None:
        os.environ.pop("XDG_CACHE_HOME", None)
    else:
        os.environ["XDG_CACHE_HOME"] = previous


@pytest.fixture(scope="session")
def device():
    """The package's shared device. Without an adapter: skip locally, fail under CI."""
    from wgpu_skybox.gpu.device import NoGPUError, get_device

    try:
        return get_device()
    except NoGPUError as exc:
        if IN_CI:
            pytest.fail(f"CI=true and no GPU adapter: {exc}")
        # Skip, not fail, only outside CI: someone running pytest without `make test`
        # on a machine with no Vulkan driver gets told what to install; every test
        # that needs the device is then skipped, and CI (above) fails instead.
        pytest.skip(f"no GPU adapter here (install mesa-vulkan-drivers): {exc}")


@pytest.fixture(scope="session", params=["analytic", "mesh"], ids=["ray-cast", "mesh"])
def offscreen(device, request):
    """An offscreen renderer with the seed's settings, shared by the pixel tests: once
    with the ray-cast sphere (the default), once with the seed's 48x64 mesh."""
    from wgpu_skybox import OffscreenRenderer, RenderSettings

    return OffscreenRenderer(device, settings=RenderSettings(sphere=request.param))


def _free_display() -> int:
    # Each pytest-xdist worker (gw0, gw1, ...) searches its own range of numbers, so
    # two workers starting Xvfb at the same moment never pick the same display.
    worker = os.environ.get("PYTEST_XDIST_WORKER", "gw0")
    first = 90 + 40 * int(worker.removeprefix("gw") or 0)
    for number in range(first, first + 40):
        if (
            not Path(f"/tmp/.X11-unix/X{number}").exists()
            and not Path(f"/tmp/.X{number}-lock").exists()
        ):
            return number
    raise RuntimeError(f"no free X display number in :{first}..:{first + 39}")


@pytest.fixture(scope="session")
def display():
    """A DISPLAY to open windows on: the user's, or an Xvfb started for the session."""
    if os.environ.get("DISPLAY"):
        yield os.environ["DISPLAY"]
        return
    if shutil.which("Xvfb") is None:
        if IN_CI:
            pytest.fail("CI=true and Xvfb is missing (apt-get install xvfb)")
        # Outside CI only, as for the device: the window tests need an X server and
        # say which package gives one; `make test` installs it, and CI fails above.
        pytest.skip("Xvfb is not installed (apt-get install xvfb)")
    number = _free_display()
    server = subprocess.Popen(
        ["Xvfb", f":{number}", "-screen", "0", "1280x1024x24", "-nolisten", "tcp"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        for _ in range(100):
            if Path(f"/tmp/.X11-unix/X{number}").exists():
                break
            time.sleep(0.05)
        else:
            pytest.fail("Xvfb did not start")
        yield f":{number}"
    finally:
        server.terminate()
        server.wait(timeout=10)


def disk_full_after(limit: int):
    """A ``preexec_fn`` making the child's disk "full" after ``limit`` bytes a file.

    Past the limit a write fails with EFBIG (SIGXFSZ is ignored, so it does not kill).
    """
    import resource
    import signal

    def apply():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))

    return apply


def run_cli(*args, env=None, cwd=None, timeout=120):
    """Run ``python -m wgpu_skybox ARGS`` in a subprocess and return the result."""
    environment = dict(os.environ)
    environment.update(env or {})
    return subprocess.run(
        [sys.executable, "-m", "wgpu_skybox", *map(str, args)],
        capture_output=True,
        text=True,
        env=environment,
        cwd=cwd,
        timeout=timeout,
    )


def read_png(path) -> np.ndarray:
    """An image file as an HxWxC uint8 array."""
    from PIL import Image

    with Image.open(path) as image:
        return np.asarray(image.convert("RGB"))


OUTPUT = REPO / "tests" / "output"  # failure images land here (git-ignored)


def levels(image, expected01) -> np.ndarray:
    """|image - 255 expected| per channel, in 8-bit levels (HxWx3 float)."""
    return np.abs(image[..., :3].astype(np.float64) - 255.0 * np.asarray(expected01)[..., :3])


def near(mask, grow: int = 1) -> np.ndarray:
    """``mask`` grown by ``grow`` pixels in x and y."""
    grown = mask.copy()
    for _ in range(grow):
        step = grown.copy()
        for axis in (0, 1):
            for shift in (1, -1):
                step |= np.roll(grown, shift, axis=axis)
        grown = step
    return grown


def away_from_edges(labels, grow: int = 1) -> np.ndarray:
    """Pixels whose neighbourhood holds one label only: no silhouette or seam nearby.

    At a geometric edge one sample a pixel cannot match an analytic reference (that
    is aliasing, measured by the accuracy study), so pixel tests compare the rest.
    """
    labels = np.asarray(labels)
    edge = np.zeros(labels.shape, bool)
    for axis in (0, 1):
        changed = np.diff(labels, axis=axis) != 0
        pad = [(0, 0), (0, 0)]
        pad[axis] = (0, 1)
        edge |= np.pad(changed, pad)
        pad[axis] = (1, 0)
        edge |= np.pad(changed, pad)
    return ~near(edge, grow)


# Where nothing aliases, a pixel differs from the formulas by the 8-bit cube map's
# truncation (below 1 level), linear filtering between texels, and the target's own
# rounding (half a level): within 2 levels, 1.5 for 99 % of them.
SMOOTH_P99, SMOOTH_MAX = 1.5, 2.0


def assert_levels(
    image, expected01, mask, *, p99: float = SMOOTH_P99, most: float = SMOOTH_MAX, name: str
) -> None:
    """Over ``mask``: the 99th percentile and the maximum of the error, in levels.

    On failure the actual, expected and difference images are written to
    tests/output/NAME/ and the message says where.
    """
    diff = levels(image, expected01).max(axis=-1)
    values = diff[mask]
    assert values.size > 0, "the mask selects no pixel"
    measured_p99, measured_max = float(np.percentile(values, 99)), float(values.max())
    if measured_p99 <= p99 and measured_max <= most:
        return
    from PIL import Image

    folder = OUTPUT / name
    folder.mkdir(parents=True, exist_ok=True)
    expected8 = np.clip(np.rint(255.0 * np.asarray(expected01)[..., :3]), 0, 255).astype(np.uint8)
    shown = np.where(mask, np.clip(diff * 16, 0, 255), 0).astype(np.uint8)
    Image.fromarray(np.ascontiguousarray(image[..., :3])).save(folder / "actual.png")
    Image.fromarray(expected8).save(folder / "expected.png")
    Image.fromarray(shown).save(folder / "difference-x16.png")
    raise AssertionError(
        f"{name}: p99 {measured_p99:.2f} (allowed {p99}), max {measured_max:.2f} "
        f"(allowed {most}) over {values.size} pixels; images in {folder}"
    )
