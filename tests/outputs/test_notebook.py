"""docs/notebook.ipynb, executed by nbclient in a real Jupyter kernel (ipykernel), as a
headless kernel runs it: every code cell's output holds an image (the live view's
widget carries its frame beside it), and the notebook is stored without outputs."""

from __future__ import annotations

import base64
import io

import numpy as np

from helpers import REPO

NOTEBOOK = REPO / "docs" / "notebook.ipynb"


def test_the_notebook_is_stored_without_outputs():
    import nbformat  # the test extra's (pyproject.toml)

    notebook = nbformat.read(NOTEBOOK, as_version=4)
    code = [cell for cell in notebook.cells if cell.cell_type == "code"]
    assert code and all(not cell.outputs and cell.execution_count is None for cell in code)


def _image(output) -> np.ndarray:
    from PIL import Image

    data = base64.b64decode(output["data"]["image/png"])
    return np.asarray(Image.open(io.BytesIO(data)).convert("RGB"))


def test_the_notebook_runs_in_a_kernel_and_every_cell_shows_a_picture(device):
    import nbformat
    from nbclient import NotebookClient

    notebook = nbformat.read(NOTEBOOK, as_version=4)
    client = NotebookClient(
        notebook,
        timeout=600,
        kernel_name="python3",
        resources={"metadata": {"path": str(REPO / "docs")}},  # the scenes' paths
    )
    client.execute()
    code = [cell for cell in notebook.cells if cell.cell_type == "code"]
    pictures = []
    for cell in code:
        assert not any(o.output_type == "error" for o in cell.outputs), cell.source
        shown = [o for o in cell.outputs if "image/png" in o.get("data", {})]
        assert shown, f"no picture from: {cell.source[:80]}"
        pictures.append(_image(shown[-1]))
    inline, live, moved, handed = pictures
    # The live view is the widget, with its frame beside it.
    view_outputs = code[1].outputs[-1]["data"]
    assert "application/vnd.jupyter.widget-view+json" in view_outputs
    assert live.shape == moved.shape == handed.shape == (360, 640, 3)
    assert inline.shape == (360, 640, 3)
    # The slider's sun, at 12 degrees where the scene has it at 2: its disc (the frame's
    # brightest pixel) higher up, by about 10 / 60 of the 360 rows (60 near the centre).
    live_row, moved_row = (np.argmax(p.astype(int).sum(-1).max(axis=1)) for p in (live, moved))
    assert 40 < live_row - moved_row < 70, (live_row, moved_row)
    # Every picture is a scene, not a flat colour (a 1 x 1 canvas once showed as one).
    assert all(picture.std() > 10 for picture in pictures)
