"""The package's layers: each folder imports only the folders its ``__init__`` docstring
allows (the layers below it), and the model and plan never load wgpu."""

from __future__ import annotations

import ast
import re
import subprocess
import sys
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[2] / "wgpu_skybox"
ROOT_MODULES = {"__init__", "__main__", "entry", "cli"}
RULE = re.compile(r"Layer rule: modules here may import (.*?); never a folder above\.", re.S)


def layers() -> dict:
    """Each folder of the package -> the folders it may import (from its docstring)."""
    allowed = {}
    for init in sorted(PACKAGE.glob("*/__init__.py")):
        doc = " ".join((ast.get_docstring(ast.parse(init.read_text())) or "").split())
        match = RULE.search(doc)
        assert match, f"{init.relative_to(PACKAGE.parent)}: its docstring states no layer rule"
        allowed[init.parent.name] = set(re.findall(r"``(\w+)``", match.group(1)))
    return allowed


def imported_folders(path: Path) -> set:
    """The package's folders a module imports, lazily or not (relative imports)."""
    tree = ast.parse(path.read_text())
    here = path.relative_to(PACKAGE).parts[:-1]
    folders = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.level:
            base = list(here[: len(here) - (node.level - 1)])
            target = base + (node.module.split(".") if node.module else [])
            if target:
                folders.add(target[0])
            else:  # from .. import name: a root module or a folder
                folders.update(alias.name for alias in node.names)
        elif isinstance(node, (ast.Import, ast.ImportFrom)):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else [node.module]
            for name in names:
                parts = (name or "").split(".")
                if parts[0] == "wgpu_skybox" and len(parts) > 1:
                    folders.add(parts[1])
    return folders


def test_each_folder_states_its_rule_and_the_rules_run_downwards():
    allowed = layers()
    assert set(allowed) >= {"runtime", "skies", "model", "plan", "gpu", "outputs", "web"}
    for folder, below in allowed.items():
        assert folder not in below
        for other in below:  # no two folders may import each other: an order exists
            assert folder not in allowed[other], (folder, other)


@pytest.mark.quick
def test_every_module_imports_only_the_layers_below_it():
    allowed = layers()
    broken = []
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = path.relative_to(PACKAGE).parts
        if len(parts) == 1:
            assert path.stem in ROOT_MODULES, f"{path.name}: only the entry points stay at the root"
            continue
        folder = parts[0]
        for other in imported_folders(path) - {folder}:
            if other in allowed and other not in allowed[folder]:
                broken.append(f"{path.relative_to(PACKAGE)} imports {other}")
            elif other in ROOT_MODULES - {"__init__"}:
                broken.append(f"{path.relative_to(PACKAGE)} imports the root's {other}")
    assert not broken, "\n".join(broken)


WITHOUT_WGPU = """
import sys, importlib, pkgutil
sys.modules["wgpu"] = None  # import wgpu raises ImportError
import wgpu_skybox
for folder in ("runtime", "skies", "model", "plan"):
    package = importlib.import_module("wgpu_skybox." + folder)
    for info in pkgutil.walk_packages(package.__path__, package.__name__ + "."):
        importlib.import_module(info.name)
from wgpu_skybox.model.scene import SEED_SCENE, Scene, Sky, Sphere
from wgpu_skybox.model.atmosphere import Atmosphere
from wgpu_skybox import make_plan
from wgpu_skybox.model.settings import RenderSettings
make_plan(SEED_SCENE).describe()
rough = Scene(spheres=(Sphere(roughness=0.5), Sphere(center=(2, 1, 0), material="diffuse")))
make_plan(rough).memory_bytes()
physical = Scene(sky=Sky(atmosphere=Atmosphere()))
print(make_plan(physical, RenderSettings()).describe_memory())
print("ok")
"""


@pytest.mark.quick
def test_the_model_and_plan_layers_run_without_wgpu():
    run = subprocess.run(
        [sys.executable, "-c", WITHOUT_WGPU], capture_output=True, text=True, timeout=120
    )
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip().endswith("ok")


@pytest.mark.quick
def test_every_import_of_the_package_names_what_exists():
    """Imports inside functions run only when called: each is resolved here."""
    import importlib

    missing = []
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = path.relative_to(PACKAGE).with_suffix("").parts
        package = (
            ["wgpu_skybox", *parts[:-1]]
            if parts[-1] != "__init__"
            else ["wgpu_skybox", *parts[:-1]]
        )
        for node in ast.walk(ast.parse(path.read_text())):
            if not (isinstance(node, ast.ImportFrom) and node.level):
                continue
            base = package[: len(package) - (node.level - 1)]
            name = ".".join(base + ([node.module] if node.module else []))
            if name.endswith("__main__"):
                continue
            module = importlib.import_module(name)
            for alias in node.names:
                if not hasattr(module, alias.name):
                    try:
                        importlib.import_module(f"{name}.{alias.name}")
                    except ImportError:
                        missing.append(f"{path.relative_to(PACKAGE)}: {name}.{alias.name}")
    assert not missing, "\n".join(missing)


@pytest.mark.quick
def test_the_plan_decodes_no_image(tmp_path, monkeypatch, capsys):
    """What the plan needs of a sky's files comes from their headers, or from the sky's
    loader (skies.images.clamped_in), handed in: the plan and the ``plan`` command of a
    Radiance panorama never decode it (a Radiance file holds no negative value)."""
    import numpy as np

    from wgpu_skybox.cli import main
    from wgpu_skybox.model.scene import Scene, Sky
    from wgpu_skybox.plan.make import make_plan
    from wgpu_skybox.skies import hdr_image, images

    path = tmp_path / "sky.hdr"
    path.write_bytes(hdr_image.encode_radiance(np.ones((64, 128, 3), np.float32)))

    def refused(*args, **kwargs):
        raise AssertionError("an image was decoded")

    monkeypatch.setattr(hdr_image, "read_radiance", refused)
    monkeypatch.setattr(hdr_image, "read_exr", refused)
    scene = Scene(sky=Sky(image=str(path)))
    assert images.clamped_in(scene.sky) == 0
    assert make_plan(scene, clamped=images.clamped_in(scene.sky)).cubemap.source_size == (128, 64)
    main(["plan", "--sky-image", str(path)])
    assert "converted on the GPU from the 128x64 panorama" in capsys.readouterr().out
