"""A real, non-editable wheel installed into a fresh venv renders (the shaders and the
web page ship)."""

import os
import subprocess
import sys
import zipfile

import pytest

from helpers import REPO
from helpers.images import read_png

pytestmark = pytest.mark.slow


def test_wheel_ships_the_shaders_and_runs_in_a_fresh_venv(device, tmp_path):
    dist = tmp_path / "dist"
    subprocess.run(
        [sys.executable, "-m", "build", "--wheel", "--outdir", dist, REPO],
        check=True,
        capture_output=True,
    )
    (wheel,) = dist.glob("wgpu_skybox-*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    shaders = sorted(
        str(p.relative_to(REPO / "shaders")) for p in (REPO / "shaders").rglob("*.wgsl")
    )
    assert len(shaders) >= 10 and "checks/face_table.wgsl" in shaders
    for shader in shaders:
        assert f"wgpu_skybox/shaders/{shader}" in names, shader
    from wgpu_skybox.web.site import PAGE_FILES

    assert "skybox.js" in PAGE_FILES and "maths.js" in PAGE_FILES
    for page_file in PAGE_FILES:  # what `wgpu-skybox web` copies: the page and its modules
        assert f"wgpu_skybox/web/page/{page_file}" in names, page_file
    (metadata,) = [n for n in names if n.endswith(".dist-info/METADATA")]
    text = zipfile.ZipFile(wheel).read(metadata).decode()
    assert "License-Expression: BSD-2-Clause" in text
    assert "Requires-Python: >=3.11" in text
    assert any(n.endswith("licenses/LICENSE") for n in names)

    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", venv], check=True)
    pip = [venv / "bin" / "python", "-m", "pip", "install", "-q"]
    subprocess.run([*pip, wheel], check=True, capture_output=True)

    out = tmp_path / "installed.png"
    # Run from a folder without the checkout, so only the installed package is found.
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    result = subprocess.run(
        [venv / "bin" / "wgpu-skybox", "snapshot", out, "--size", "64x48", "--time", "1"],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
    )
    assert result.returncode == 0, result.stderr
    located = subprocess.run(
        [
            venv / "bin" / "python",
            "-c",
            "import wgpu_skybox.gpu.wgsl as s; print(s.shader_folder())",
        ],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        check=True,
    ).stdout.strip()
    assert located.startswith(str(venv))
    assert read_png(out).shape == (48, 64, 3)
    # The installed package writes the web site from its own copy of the page.
    site = tmp_path / "site"
    result = subprocess.run(
        [venv / "bin" / "wgpu-skybox", "web", site],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
    )
    assert result.returncode == 0, result.stderr
    for page_file in PAGE_FILES:
        assert (site / page_file).read_bytes() == (
            REPO / "wgpu_skybox/web/page" / page_file
        ).read_bytes(), page_file
    assert len(list((site / "shaders").glob("*.wgsl"))) >= 8


def test_the_dependency_lower_bounds_install_together(tmp_path):
    """The oldest release each dependency admits resolves as one set (pip, no install)."""
    import re
    import tomllib

    project = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]
    oldest = [re.sub(r">=([^,]+).*", r"==\1", dep) for dep in project["dependencies"]]
    assert all("==" in pin for pin in oldest), oldest
    result = subprocess.run(
        [sys.executable, "-m", "pip", "install", "--dry-run", "--ignore-installed", "-q", *oldest],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert result.returncode == 0, result.stderr[-2000:]


def test_the_package_names_its_public_api_and_nothing_else():
    """Each public name resolves to the object its module defines; dir() shows those
    names, and the package's __init__ leaves no helper of its own in the namespace."""
    import importlib

    import wgpu_skybox

    for name in wgpu_skybox.__all__:
        module = importlib.import_module(f"wgpu_skybox.{wgpu_skybox._EXPORTS[name]}")
        assert getattr(wgpu_skybox, name) is getattr(module, name), name
    public = [n for n in dir(wgpu_skybox) if not n.startswith("_")]
    assert public == wgpu_skybox.__all__
    # What the README's atmosphere example builds from the package's names alone.
    sky = wgpu_skybox.Sky(model="atmosphere", atmosphere=wgpu_skybox.Atmosphere(sun_elevation=2))
    assert sky.atmosphere.sun_elevation == 2.0
    for helper in ("importlib", "annotations"):
        assert not hasattr(wgpu_skybox, helper), helper
