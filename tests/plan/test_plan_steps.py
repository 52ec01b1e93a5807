"""The plan's passes and steps as data: one module a pass kind, found through one table
and named nowhere else; the sky's build in dependency order, each step saying what it
reads, writes and what runs it again; one executor running that list as it is."""

from __future__ import annotations

import ast
import pkgutil
import re
from pathlib import Path

import pytest

from wgpu_skybox.model.atmosphere import Atmosphere
from wgpu_skybox.model.scene import Floor, Scene, Sky, Sphere
from wgpu_skybox.model.settings import RenderSettings
from wgpu_skybox.plan import passes
from wgpu_skybox.plan.make import make_plan

PACKAGE = Path(__file__).resolve().parents[2] / "wgpu_skybox"


@pytest.mark.quick
def test_every_pass_kind_is_one_module_of_the_one_table():
    modules = {
        info.name
        for info in pkgutil.iter_modules(passes.__path__)
        if info.name != "context"  # what the kinds share
    }
    table = passes.RENDER_PASSES
    assert {m.__name__.rsplit(".", 1)[1] for m in table} == modules
    names = [m.NAME for m in table]
    assert len(set(names)) == len(names)
    assert all(callable(m.plan) for m in table)


@pytest.mark.quick
def test_no_pass_kind_is_named_outside_its_module():
    """No switch on pass kinds: neither the Python nor the page names one (the names
    that are a word alone, "floor", "sphere", "skybox", are meshes' and keys' too)."""
    names = {m.NAME for m in passes.RENDER_PASSES if " " in m.NAME}
    found = []
    for path in PACKAGE.rglob("*.py"):
        if "passes" in path.parts:
            continue
        tree = ast.parse(path.read_text())
        labels = {  # the names arguments go by in messages, as check_choice(x, "tone map")
            id(arg)
            for call in ast.walk(tree)
            if isinstance(call, ast.Call) and getattr(call.func, "id", "").startswith("check_")
            for arg in call.args
        }
        for node in ast.walk(tree):
            if isinstance(node, ast.Constant) and node.value in names and id(node) not in labels:
                found.append(f"{path.relative_to(PACKAGE)}: {node.value!r}")
    for path in (PACKAGE / "web" / "page").glob("*.js"):
        for name in re.findall(r"[\"'`]([a-z -]+)[\"'`]", path.read_text()):
            if name in names | {"tone_map", "sphere_edges", "floor_edges", "probe_spheres"}:
                found.append(f"{path.relative_to(PACKAGE)}: {name!r}")
    assert not found, found


PHYSICAL = Sky(atmosphere=Atmosphere(sun_elevation=5.0), face_size=32)
BUILDS = {
    "procedural": Scene(
        spheres=(Sphere(roughness=0.5), Sphere(center=(2, 1, 0), material="diffuse"))
    ),
    "gpu bake": Scene(spheres=(Sphere(roughness=0.5),), floor=Floor(lit="sky")),
    "atmosphere": Scene(sky=PHYSICAL, spheres=(Sphere(roughness=0.3),), floor=Floor(lit="sky")),
}


def _build(name):
    settings = RenderSettings(bake="gpu") if name == "gpu bake" else RenderSettings()
    return make_plan(BUILDS[name], settings).cubemap.build


@pytest.mark.quick
@pytest.mark.parametrize("name", list(BUILDS))
def test_each_step_reads_what_an_earlier_step_wrote(name):
    build = _build(name)
    kinds = {r.name: r.kind for r in build.resources}
    written = set()
    for step in build.steps:
        for resource in step.reads:
            assert resource in kinds, (step.name, resource)
            # Uniforms hold their words from the start, a buffer its zeros (WebGPU
            # clears what it creates): a texture is read only once written.
            if kinds[resource] in ("cube", "texture"):
                assert resource in written, f"{step.name} reads {resource} before it is written"
        written.update(step.writes)
    assert build.sampled in written
    assert len({s.name for s in build.steps}) == len(build.steps)


@pytest.mark.quick
def test_what_the_sun_runs_again_follows_what_each_step_reads():
    build = _build("atmosphere")
    again = build.again("sun")
    # The LUTs hold every sun angle; the bake reads the sun, and everything made from
    # its cube (the mips, the irradiance) follows it.
    assert again[0] == "sky bake" and "transmittance LUT" not in again
    bake = [s.name for s in build.steps].index("sky bake")
    assert again == tuple(s.name for s in build.steps[bake:])
    assert _build("procedural").again("sun") == ()


def test_the_executor_makes_exactly_the_plan_s_resources(device):
    from wgpu_skybox.gpu.compute import SkyBuilder

    for name in BUILDS:
        build = _build(name)
        builder = SkyBuilder(device, build)
        assert set(builder.resources) == {r.name for r in build.resources}, name
        for resource in build.resources:
            if resource.kind == "cube":
                texture = builder.resources[resource.name]
                assert texture.format == resource.format
                assert texture.mip_level_count == resource.mip_levels
