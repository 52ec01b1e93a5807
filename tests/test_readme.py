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
