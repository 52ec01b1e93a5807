"""The README's examples run as written, and its synopsis names every command."""

from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys

import pytest

from helpers import REPO

README = (REPO / "README.md").read_text()


def _examples() -> list[str]:
    block = re.search(r"One example each.*?```sh\n(.*?)```", README, re.S)
    assert block, "the README's examples block is missing"
    return [line for line in block[1].splitlines() if line.startswith("wgpu-skybox ")]


def test_the_synopsis_lists_every_command():
    from wgpu_skybox.cli import build_parser

    parser = build_parser()
    commands = next(a for a in parser._actions if a.dest == "command").choices
    synopsis = README[README.index("## The commands") : README.index("One example each")]
    for name in commands:
        assert f"wgpu-skybox {name} " in synopsis, name
    for example in _examples():
        assert example.split()[1] in commands


# What an example says it needs beyond ``pip install .``.
_NEEDS = re.compile(r"\s+# needs the \[(\w+)\] extra\b.*$")


def _extras() -> dict[str, list[str]]:
    """Each optional extra of pyproject.toml (the test one aside) and the modules it
    brings (a distribution's name, "-" read as "_")."""
    import tomllib

    project = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]
    return {
        extra: [re.match(r"[\w.-]+", r)[0].replace("-", "_") for r in requirements]
        for extra, requirements in project["optional-dependencies"].items()
        if extra != "test"
    }


def _plain_install(folder, but=()) -> dict:
    """The environment of a process in which the extras' modules (but those of ``but``)
    cannot be imported, as after a plain ``pip install .``: a stub of each, first on the
    path, raises the ModuleNotFoundError of a missing module. Faster than a fresh venv,
    and the same to the package, which asks for an extra's module only by importing it."""
    import importlib.util

    stubs = folder / "not-installed"
    stubs.mkdir()
    for extra, modules in _extras().items():
        for module in modules:
            assert importlib.util.find_spec(module), f"{module} of [{extra}] is not installed"
            if extra not in but:
                (stubs / f"{module}.py").write_text(
                    "raise ModuleNotFoundError(f'No module named {__name__!r}', name=__name__)"
                )
    path = os.pathsep.join(p for p in (str(stubs), os.environ.get("PYTHONPATH")) if p)
    return {**os.environ, "PYTHONPATH": path}


def _run_example(command: str, folder, env) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "wgpu_skybox", *shlex.split(command)[1:]],
        capture_output=True,
        text=True,
        cwd=folder,
        timeout=300,
        env=env,
    )


def test_the_plain_install_is_what_the_examples_are_run_in(tmp_path):
    """The stubs do hide the extras: the [hdr] example's sky cannot be read without it."""
    env = _plain_install(tmp_path)
    code = "import OpenEXR"
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    assert result.returncode == 1 and "ModuleNotFoundError" in result.stderr
    assert set(_extras()) >= {"hdr", "video"}


@pytest.mark.parametrize("example", _examples(), ids=lambda e: e.split()[1])
def test_each_readme_example_runs_as_written(device, display, tmp_path, example):
    """In a plain install, with the one extra an example names beside it: and an example
    that names one does need it (without it, exit 2 and the error names the extra)."""
    (tmp_path / "docs").symlink_to(REPO / "docs")  # "from the repository's folder"
    needs = _NEEDS.search(example)
    command = _NEEDS.sub("", example)
    assert "#" not in command, f"an example's comment says what it needs: {example}"
    but = (needs[1],) if needs else ()
    assert set(but) <= set(_extras()), example
    env = {**_plain_install(tmp_path, but=but), "DISPLAY": display}
    result = _run_example(command, tmp_path, env)
    assert result.returncode == 0, result.stderr
    assert "error" not in result.stderr.lower(), result.stderr
    if needs:
        (tmp_path / "without").mkdir()
        (tmp_path / "without" / "docs").symlink_to(REPO / "docs")
        env = {**_plain_install(tmp_path / "without"), "DISPLAY": display}
        result = _run_example(command, tmp_path / "without", env)
        assert result.returncode == 2 and f"[{needs[1]}]" in result.stderr, result.stderr


def test_the_library_example_runs_as_written(device, tmp_path):
    """The README's Python block, run as a script from the repository's folder, in a
    plain install."""
    block = re.search(r"## The library\n\n```python\n(.*?)```", README, re.S)
    assert block, "the README's library block is missing"
    (tmp_path / "docs").symlink_to(REPO / "docs")
    (tmp_path / "example.py").write_text(block[1])
    result = subprocess.run(
        [sys.executable, "example.py"],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        timeout=300,
        env=_plain_install(tmp_path),
    )
    assert result.returncode == 0, result.stderr
    assert "pass skybox" in result.stdout  # the plan it prints
    assert len(list(tmp_path.glob("out_*.png"))) == 120  # write_frames' files


def test_the_canvas_loop_example_shows_the_snapshot_s_bytes(device, tmp_path):
    """The README's loop on a canvas of one's own, run as written on rendercanvas's
    offscreen canvas (its automatic backend, told so by rendercanvas's own variable; its
    stub loop returns at once): the frame the canvas then draws, in the format it
    prefers (an -srgb one), is ``render``'s."""
    block = re.search(r"The whole loop on a canvas.*?```python\n(.*?)```", README, re.S)
    assert block, "the README's canvas loop is missing"
    check = (
        "\nimport numpy as np\n"
        "assert fmt.endswith('-srgb'), fmt\n"
        "shown = np.asarray(canvas.draw())\n"
        "expected = np.asarray(ws.render(scene=scene, time=0.0, size=(640, 480)))\n"
        "assert np.array_equal(shown, expected), np.abs(shown - expected.astype(int)).max()\n"
        "print('the same bytes')\n"
    )
    (tmp_path / "docs").symlink_to(REPO / "docs")
    (tmp_path / "canvas_loop.py").write_text(block[1] + check)
    result = subprocess.run(
        [sys.executable, "canvas_loop.py"],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        timeout=300,
        env={**os.environ, "RENDERCANVAS_FORCE_OFFSCREEN": "1"},
    )
    assert result.returncode == 0, result.stderr
    assert "the same bytes" in result.stdout


def _pictures() -> dict[str, list[str]]:
    """Each committed picture's caption command (``*`wgpu-skybox snapshot docs/X.png ...`*``)
    in the README and docs/, by picture."""
    captions = {}
    for page in [REPO / "README.md", *sorted((REPO / "docs").glob("*.md"))]:
        for command in re.findall(r"\*`(wgpu-skybox snapshot docs/[^`]+)`", page.read_text()):
            argv = shlex.split(command)
            captions.setdefault(argv[2], argv[3:])
    return captions


@pytest.mark.parametrize("picture", sorted(_pictures()))
def test_each_picture_is_what_its_caption_writes(device, tmp_path, monkeypatch, picture):
    """A picture left behind by a change to the renderer (the 8-bit sky's colour rule once
    moved docs/image-sky.png by up to 51 levels) fails here: run its caption, compare."""
    import numpy as np
    from PIL import Image

    from wgpu_skybox.cli import main

    out = tmp_path / "picture.png"
    monkeypatch.chdir(REPO)  # the captions' paths are the repository's
    assert main(["snapshot", str(out), *_pictures()[picture]]) == 0
    ours = np.asarray(Image.open(out)).astype(int)
    committed = np.asarray(Image.open(REPO / picture)).astype(int)
    assert ours.shape == committed.shape
    assert np.array_equal(ours, committed), np.abs(ours - committed).max()


def test_the_notebook_block_runs_as_written_from_the_repository_s_folder(device, tmp_path):
    """The README's notebook lines, pasted as they are into Python run from the
    repository's folder with no display (ws.show then draws offscreen): the sun set from
    code is the view's at its next frame."""
    block = re.search(r"## In a notebook.*?```python\n(.*?)```", README, re.S)
    assert block, "the README's notebook block is missing"
    check = (
        "\nview.snapshot()\nassert view.sun_elevation == 12, view.sun_elevation\nprint('shown')\n"
    )
    (tmp_path / "docs").symlink_to(REPO / "docs")
    (tmp_path / "notebook_lines.py").write_text(block[1] + check)
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    result = subprocess.run(
        [sys.executable, "notebook_lines.py"],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        timeout=300,
        env=env,
    )
    assert result.returncode == 0, result.stderr
    assert "shown" in result.stdout
