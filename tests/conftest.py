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
    from wgpu_skybox.gpu import NoGPUError, get_device

    try:
        return get_device()
    except NoGPUError as exc:
        if IN_CI:
            pytest.fail(f"CI=true and no GPU adapter: {exc}")
        # Skip, not fail, only outside CI: someone running pytest without `make test`
        # on a machine with no Vulkan driver gets told what to install; every test
        # that needs the device is then skipped, and CI (above) fails instead.
        pytest.skip(f"no GPU adapter here (install mesa-vulkan-drivers): {exc}")


@pytest.fixture(scope="session")
def offscreen(device):
    """One offscreen renderer with the seed's settings, shared by the pixel tests."""
    from wgpu_skybox import OffscreenRenderer

    return OffscreenRenderer(device)


def _free_display() -> int:
    for number in range(90, 140):
        if (
            not Path(f"/tmp/.X11-unix/X{number}").exists()
            and not Path(f"/tmp/.X{number}-lock").exists()
        ):
            return number
    raise RuntimeError("no free X display number in :90..:139")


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
