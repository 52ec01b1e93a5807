"""The README's examples run as written, and its synopsis names every command."""

from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys

import pytest
from conftest import REPO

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


@pytest.mark.parametrize("example", _examples(), ids=lambda e: e.split()[1])
def test_each_readme_example_runs_as_written(device, display, tmp_path, example):
    (tmp_path / "docs").symlink_to(REPO / "docs")  # "from the repository's folder"
    argv = shlex.split(example)
    result = subprocess.run(
        [sys.executable, "-m", "wgpu_skybox", *argv[1:]],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        timeout=300,
        env={**os.environ, "DISPLAY": display},
    )
    assert result.returncode == 0, result.stderr
    assert "error" not in result.stderr.lower(), result.stderr


def test_the_library_example_runs_as_written(device, tmp_path):
    """The README's Python block, run as a script from the repository's folder."""
    block = re.search(r"## The library\n\n```python\n(.*?)```", README, re.S)
    assert block, "the README's library block is missing"
    (tmp_path / "docs").symlink_to(REPO / "docs")
    (tmp_path / "example.py").write_text(block[1])
    result = subprocess.run(
        [sys.executable, "example.py"], capture_output=True, text=True, cwd=tmp_path, timeout=300
    )
    assert result.returncode == 0, result.stderr
    assert "pass skybox" in result.stdout  # the plan it prints
    assert len(list(tmp_path.glob("out_*.png"))) == 120  # write_frames' files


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
