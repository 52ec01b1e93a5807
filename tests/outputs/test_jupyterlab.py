"""ws.show in a real JupyterLab, in headed Chromium on Xvfb: the cell's output is the live
widget (rendercanvas's anywidget canvas, drawn by the kernel), it shows the frame
``render`` gives, and a drag with the real mouse orbits the camera."""

from __future__ import annotations

import io
import os
import socket
import subprocess
import sys
import time

import numpy as np
import pytest

from helpers.browser import launch_headed

CELLS = [
    "import wgpu_skybox as ws\n"
    "view = ws.show(size=(320, 240))\n"
    "view.paused, view.time = True, 1.0\n"
    "view",
    "print('orbited' if view.control.manual else 'scripted')",
]


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


@pytest.fixture
def lab(tmp_path):
    """JupyterLab serving a folder with live.ipynb (CELLS), its settings and runtime
    files in the test's own folder; yields the notebook's URL."""
    import nbformat  # the test extra's, as jupyterlab (pyproject.toml)

    folder = tmp_path / "notebooks"
    folder.mkdir()
    notebook = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(c) for c in CELLS])
    notebook.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3"}
    nbformat.write(notebook, folder / "live.ipynb")
    port, token = _free_port(), "wgpu-skybox-test"
    env = {
        **os.environ,
        "JUPYTER_CONFIG_DIR": str(tmp_path / "config"),
        "JUPYTER_RUNTIME_DIR": str(tmp_path / "runtime"),
        "JUPYTER_DATA_DIR": str(tmp_path / "data"),
    }
    server = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "jupyter",
            "lab",
            "--no-browser",
            "--allow-root",  # the tests may run as root
            "--ip=127.0.0.1",
            f"--port={port}",
            f"--IdentityProvider.token={token}",
            f"--ServerApp.root_dir={folder}",
            f"--LabApp.user_settings_dir={tmp_path / 'settings'}",
            f"--LabApp.workspaces_dir={tmp_path / 'workspaces'}",
            "--LabApp.check_for_updates_class=jupyterlab.NeverCheckForUpdate",
            "--LabApp.news_url=",
        ],
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        try:
            socket.create_connection(("127.0.0.1", port), timeout=1).close()
            break
        except OSError:
            assert server.poll() is None, "jupyter lab ended at start"
            time.sleep(0.3)
    try:
        yield f"http://127.0.0.1:{port}/lab/tree/live.ipynb?token={token}"
    finally:
        server.terminate()
        try:
            server.wait(timeout=30)
        except subprocess.TimeoutExpired:
            server.kill()
            server.wait()


def _pixels(element) -> np.ndarray:
    """The frame the element shows: its last 240 rows (a line of the widget's border may
    sit above them) and first 320 columns."""
    from PIL import Image

    image = np.asarray(Image.open(io.BytesIO(element.screenshot())).convert("RGB"))
    return image[-240:, :320].astype(int)


def _run_cell(page, index: int) -> None:
    page.locator(".jp-Cell .jp-InputArea-editor").nth(index).click()
    page.keyboard.press("Shift+Enter")


def test_the_live_view_draws_in_jupyterlab_and_a_drag_orbits_it(device, display, playwright, lab):
    import wgpu_skybox as ws

    browser = launch_headed(playwright, display)
    try:
        page = browser.new_page(viewport={"width": 1200, "height": 900})
        page.goto(lab)
        page.wait_for_selector(".jp-Notebook .jp-Cell .jp-InputArea-editor", timeout=90_000)
        # The kernel started and idle (the status bar says so): a cell run before is lost.
        page.wait_for_selector("text=Python 3 (ipykernel) | Idle", timeout=90_000)
        _run_cell(page, 0)
        frame = page.wait_for_selector(".jp-OutputArea-output img", timeout=120_000)
        # The widget's frame: the seed's at t = 1 s, as render() draws it (sent from the
        # kernel to the page as an image; the screenshot is of what the page shows).
        expected = np.asarray(ws.render(time=1.0, size=(320, 240)))[..., :3].astype(int)
        shown = None
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            shown = _pixels(frame)
            if shown.shape == expected.shape and np.abs(shown - expected).mean() < 2.0:
                break
            time.sleep(0.5)
        assert shown.shape == expected.shape, shown.shape
        assert np.abs(shown - expected).mean() < 2.0, np.abs(shown - expected).mean()
        box = frame.bounding_box()
        x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
        page.mouse.move(x, y)
        page.mouse.down()
        for step in range(1, 11):
            page.mouse.move(x + 8 * step, y + 2 * step)
        page.mouse.up()
        moved = shown
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and np.abs(moved - shown).mean() < 10:
            time.sleep(0.5)
            moved = _pixels(frame)
        assert np.abs(moved - shown).mean() >= 10  # the frame turned with the camera
        _run_cell(page, 1)
        said = page.wait_for_selector(".jp-OutputArea-output pre", timeout=60_000)
        assert said.inner_text().strip() == "orbited"  # the drag reached the orbit control
    finally:
        browser.close()
