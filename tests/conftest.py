"""Shared fixtures: one real wgpu device per session (lavapipe here), one headless
Chromium per session (the page's tests and three.js), Xvfb for windows, and the command
line run in this process."""

from __future__ import annotations

import os
import shutil
import subprocess
import time
from pathlib import Path

import pytest
from hypothesis import HealthCheck, settings

from helpers import IN_CI
from helpers.browser import CHROMIUM, launch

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


@pytest.fixture
def cli(capsys):
    """``cli(*args)``: the command line run in this process, as ``run_cli`` runs it in a
    fresh one, giving a CompletedProcess (returncode, stdout, stderr). For the tests
    where what is checked is the command's work and words, not a real process's exit;
    it saves an interpreter and a device a call. The process-wide choices a command
    makes (--memory-budget, --adapter) are undone after the test."""
    from wgpu_skybox.cli import main
    from wgpu_skybox.gpu.device import prefer_adapter
    from wgpu_skybox.plan.memory import set_budget

    def run(*args):
        arguments = [str(a) for a in args]
        capsys.readouterr()  # what the test printed before is not the command's
        try:
            status = main(arguments)
        except SystemExit as exit:  # argparse's own: --help, a usage error
            status = exit.code
        out, err = capsys.readouterr()
        return subprocess.CompletedProcess(["wgpu-skybox", *arguments], status, out, err)

    yield run
    set_budget(None)
    prefer_adapter(None)


@pytest.fixture(scope="session")
def playwright():
    """Playwright's driver, once a session (a second sync driver in one process fails)."""
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        # As for the device: outside CI a run without `make test`'s extras is told what
        # to install and its page tests are skipped; CI fails instead.
        if IN_CI:
            pytest.fail("CI=true and Playwright is missing (pip install -e '.[test]')")
        pytest.skip("Playwright is not installed: pip install -e '.[test]' (make test does)")
    if not os.path.exists(CHROMIUM):
        if IN_CI:
            pytest.fail("CI=true and Chromium is missing (apt-get install chromium)")
        pytest.skip("Chromium is not installed: apt-get install chromium (make test does)")
    with sync_playwright() as driver:
        yield driver


@pytest.fixture(scope="session")
def browser(playwright):
    """One headless Chromium with WebGPU for the session; each test opens its own pages."""
    chromium = launch(playwright)
    yield chromium
    chromium.close()


def pytest_collection_modifyitems(items):
    """Mark by what a test needs: ``browser`` (Chromium) and ``window`` (an X display),
    so that ``make test-quick`` can leave both out whatever else a test is marked."""
    for item in items:
        needs = set(getattr(item, "fixturenames", ()))
        if needs & {"playwright", "browser"}:
            item.add_marker(pytest.mark.browser)
        if "display" in needs:
            item.add_marker(pytest.mark.window)
