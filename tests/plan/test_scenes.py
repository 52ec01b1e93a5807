"""Scene files and the render plan: only what a scene calls for is built and run."""

import json
import math
import re
from dataclasses import replace

import numpy as np
import pytest

from wgpu_skybox import Camera, OffscreenRenderer
from wgpu_skybox.model.scene import SEED_SCENE, CameraRig, Floor, Scene, Sky, Sphere
from wgpu_skybox.model.scene_file import SceneFileError, load_scene, parse_scene
from wgpu_skybox.plan.make import make_plan
from wgpu_skybox.skies.cache import cache_path

from helpers import raytrace as rt
from helpers.images import assert_levels, away_from_edges, levels, near
from helpers.processes import run_cli

CAMERA = Camera(eye=(4.0, 2.5, 3.5), target=(0.0, 0.8, 0.0))
SIZE = (120, 90)


def render(scene, camera=CAMERA, time=0.0, size=SIZE, device=None, settings="seed"):
    """The image and the SceneRenderer that drew it: by the seed's preset, as the ray
    tracer's formulas are (every scene here is a variant of the seed's, whose default
    would otherwise be "fine")."""
    offscreen = OffscreenRenderer(device, scene=scene, settings=settings)
    return offscreen.render(time, size, camera), offscreen.scene_renderer


def traced(scene, camera=CAMERA, time=0.0, size=SIZE):
    rays = rt.camera_rays(camera.eye, camera.target, camera.fov, *size)
    colour, hit = rt.trace_scene(scene, camera.eye, rays, time)
    return colour, hit


def smooth(scene, camera=CAMERA, size=SIZE):
    """Pixels away from every edge of the traced image (see raytrace.scene_labels)."""
    rays = rt.camera_rays(camera.eye, camera.target, camera.fov, *size)
    return away_from_edges(rt.scene_labels(scene, camera.eye, rays))


# -- the plan leaves out what a scene does not have ------------------------------------


def test_the_seed_plan_has_every_pass(device):
    plan = make_plan(SEED_SCENE, "seed")
    assert [p.name for p in plan.passes] == ["sphere", "floor", "skybox"]
    assert plan.cubemap.size == 256 and plan.cubemap.format == "rgba8unorm"
    assert all("env" in p.features for p in plan.passes)
    _, renderer = render(SEED_SCENE, device=device)
    assert renderer.stats.pipelines_created == 3


def test_no_sky_builds_no_cube_map_and_no_skybox(device):
    background = (0.2, 0.3, 0.4)
    scene = replace(SEED_SCENE, sky=None, background=background)
    plan = make_plan(scene, "seed")
    assert plan.cubemap is None and plan.pass_named("skybox") is None
    assert not any("env" in p.features for p in plan.passes)
    image, renderer = render(scene, device=device)
    assert renderer.cube_texture is None and renderer.environment_bind_group is None
    assert renderer.stats.pipelines_created == 2
    expected, hit = traced(scene)
    # The background where nothing is, and reflections of the background colour.
    nothing = hit == -1
    assert np.all(levels(image, expected)[nothing] <= 0.5)
    assert_levels(image, expected, smooth(scene), name="no-sky")


def test_a_floor_without_reflection_samples_nothing_and_equals_weight_zero(device):
    matte = replace(SEED_SCENE, floor=Floor(reflection=0.0))
    plan = make_plan(matte, "seed")
    floor = plan.pass_named("floor")
    assert floor.pipeline == "floor matte" and "env" not in floor.features
    assert floor.environment == "flat" and "environment_cube" not in floor.shader
    full, _ = render(SEED_SCENE, device=device)
    image, _ = render(matte, device=device)
    _, hit = traced(SEED_SCENE)
    floor_pixels = hit == len(SEED_SCENE.spheres)
    # The floor formula with w = 0 is the checker colour itself, exactly.
    cam = CAMERA
    rays = rt.camera_rays(cam.eye, cam.target, cam.fov, *SIZE)
    t, p = rt.hit_floor(cam.eye, rays)
    cell = np.floor(p[..., [0, 2]] / 2.0 + 100)
    light = (cell[..., 0] + cell[..., 1]) % 2 == 0
    base = np.where(light, 0.85, 0.28)[..., None] * np.array([0.72, 0.74, 0.80])
    inside = (
        floor_pixels
        & (np.abs(np.modf(p[..., 0] / 2.0)[0]) > 0.05)
        & (np.abs(np.modf(p[..., 2] / 2.0)[0]) > 0.05)
    )
    assert np.all(levels(image, base)[inside] <= 0.5)
    # Everything that is not floor is the full render, untouched.
    assert np.array_equal(
        image[~floor_pixels & ~near(floor_pixels)], full[~floor_pixels & ~near(floor_pixels)]
    )


def test_no_floor_builds_no_floor_pass(device):
    scene = replace(SEED_SCENE, floor=None)
    assert make_plan(scene, "seed").pass_named("floor") is None
    image, renderer = render(scene, device=device)
    assert renderer.stats.pipelines_created == 2 and "floor" not in [
        p.name for p in renderer.passes
    ]
    full, _ = render(SEED_SCENE, device=device)
    _, hit_full = traced(SEED_SCENE)
    sphere = hit_full == 0
    # The sphere reflects only the sky, so where it is seen nothing changed.
    inner = sphere & ~near(~sphere)
    assert np.array_equal(image[inner], full[inner])
    expected, hit = traced(scene)
    assert_levels(image, expected, smooth(scene), name="no-floor")


def test_no_spheres_builds_no_sphere_pass_or_buffers(device):
    scene = replace(SEED_SCENE, spheres=())
    plan = make_plan(scene, "seed")
    assert not any("sphere" in p.name for p in plan.passes)
    image, renderer = render(scene, device=device)
    assert renderer.stats.pipelines_created == 2 and renderer.resources.instance_buffer is None
    full, _ = render(SEED_SCENE, device=device)
    _, hit_full = traced(SEED_SCENE)
    away = (hit_full != 0) & ~near(hit_full == 0)
    assert np.array_equal(image[away], full[away])


def test_sky_only(device):
    scene = Scene(spheres=(), floor=None)
    plan = make_plan(scene, "seed")
    assert [p.name for p in plan.passes] == ["skybox"]
    image, renderer = render(scene, device=device)
    assert renderer.stats.pipelines_created == 1
    expected, _ = traced(scene)
    assert np.percentile(levels(image, expected), 99.5) <= 2.0


def grid_of_spheres(count: int, reflect_first: bool = False, probe_size: int = 128):
    spheres = []
    side = math.ceil(math.sqrt(count))
    for i in range(count):
        x, z = i % side, i // side
        radius = 0.9 / side + 0.1
        material = ("chrome", "gold", "copper", "steel", "cycle")[i % 5]
        reflects = "scene" if reflect_first and i == 0 else "sky"
        center = (
            2.6 * (x - (side - 1) / 2) / side * 2,
            radius,
            2.6 * (z - (side - 1) / 2) / side * 2,
        )
        spheres.append(
            Sphere(
                center=center,
                radius=radius,
                material=material,
                reflects=reflects,
                probe_size=probe_size,
            )
        )
    return Scene(spheres=tuple(spheres))


@pytest.mark.parametrize("count", [0, 1, 3, 16])
def test_scenes_of_many_spheres_match_the_ray_tracer_with_one_draw(device, count):
    scene = grid_of_spheres(count)
    camera = Camera(eye=(5.0, 4.0, 6.0), target=(0.0, 0.3, 0.0))
    image, renderer = render(scene, camera, time=1.0, device=device)
    plan = make_plan(scene, "seed")
    spheres = [p for p in plan.passes if p.name == "sphere"]
    assert len(spheres) == (1 if count else 0)
    if count:
        assert spheres[0].instances == count and "instanced" in spheres[0].features
    assert renderer.stats.pipelines_created == (3 if count else 2)
    expected, hit = traced(scene, camera, time=1.0)
    assert_levels(image, expected, smooth(scene, camera), name=f"spheres-{count}")


@pytest.mark.parametrize("count", [1, 3, 16])
def test_a_scene_reflecting_sphere_shows_the_floor(device, count):
    scene = grid_of_spheres(count, reflect_first=True, probe_size=128)
    mirror_sphere = scene.spheres[0]
    eye = np.array(mirror_sphere.center) + mirror_sphere.radius * np.array([-2.0, 1.4, -2.6])
    camera = Camera(eye=tuple(eye), target=mirror_sphere.center)
    size = (160, 120)
    image, renderer = render(scene, camera, time=1.0, size=size, device=device)
    plan = make_plan(scene, "seed")
    assert plan.pass_named("sphere probe").instances == 1
    assert plan.pass_named("sphere scene-reflection").instances == 1
    expected, hit = traced(scene, camera, time=1.0, size=size)
    mirror = (hit == 0) & ~near(hit != 0)
    assert mirror.sum() > 200
    diff = levels(image, expected)[mirror]
    inner = mirror & smooth(scene, camera, size)
    # One more 8-bit step: the reflection passes through the probe's own cube map.
    assert_levels(image, expected, inner, most=3.0, name=f"scene-reflection-{count}")
    # The floor is really seen in it: the sky-only reflection is far from the image.
    sky_only = replace(
        scene, spheres=(replace(scene.spheres[0], reflects="sky"),) + scene.spheres[1:]
    )
    plain, _ = traced(sky_only, camera, time=1.0, size=size)
    assert levels(image, plain)[mirror].mean() > 4 * diff.mean()


def test_probes_render_once_for_a_still_scene_and_again_when_a_metal_changes(device):
    still = Scene(
        spheres=(
            Sphere(material="chrome", reflects="scene"),
            Sphere(center=(2, 0.5, 0), radius=0.5, material="gold"),
        ),
        camera=CameraRig(eye=(4.0, 2.0, 3.0)),
    )
    renderer = OffscreenRenderer(device, scene=still)
    for t in (0.0, 1.0, 2.0):
        renderer.render(t, (32, 24))
    assert renderer.stats.probe_renders == 1
    assert make_plan(still, "seed").pass_named("sphere probe").per_frame == ()
    cycling = replace(
        still, spheres=(still.spheres[0], replace(still.spheres[1], material="cycle"))
    )
    assert make_plan(cycling, "seed").pass_named("sphere probe").per_frame == ("re-render",)
    renderer = OffscreenRenderer(device, scene=cycling)
    for t in (0.0, 1.0, 2.0):
        renderer.render(t, (32, 24))
    assert renderer.stats.probe_renders == 3


def test_spheres_without_probes_cost_no_probe(device):
    _, renderer = render(SEED_SCENE, device=device)
    assert (
        renderer.probes == [] and make_plan(SEED_SCENE, "seed").pass_named("sphere probe") is None
    )


def test_a_still_scene_writes_its_uniforms_once(device):
    still = replace(
        SEED_SCENE, camera=CameraRig(eye=(4.0, 2.0, 3.0)), spheres=(Sphere(material="gold"),)
    )
    plan = make_plan(still, "seed")
    assert plan.static and plan.per_frame == ()
    renderer = OffscreenRenderer(device, scene=still)
    for t in range(20):
        renderer.render(float(t), (32, 24), Camera(eye=(4.0, 2.0, 3.0)))
    assert renderer.stats.uniform_writes == 2  # the frame block and the sphere instances
    moving = OffscreenRenderer(device)
    for t in range(20):
        moving.render(float(t), (32, 24))
    assert moving.stats.uniform_writes >= 20


def test_a_static_sky_is_baked_once_and_cached(device, private_cache):
    scene = SEED_SCENE.with_sky(face_size=24, sun=(0.1, 0.9, 0.2))
    path = cache_path(make_plan(scene).cubemap)
    assert path is not None and str(path).startswith(str(private_cache))
    if path.exists():
        path.unlink()
    first = OffscreenRenderer(device, scene=scene)
    assert first.stats.cube_source == "cpu" and path.is_file()
    second = OffscreenRenderer(device, scene=scene)
    assert second.stats.cube_source == "cache"
    np.testing.assert_array_equal(first.render(0.0, (40, 30)), second.render(0.0, (40, 30)))
    path.write_bytes(b"damaged")  # a damaged cache file is ignored and replaced
    third = OffscreenRenderer(device, scene=scene)
    assert third.stats.cube_source == "cpu"
    assert OffscreenRenderer(device, scene=scene).stats.cube_source == "cache"


def test_the_cache_can_be_switched_off(device, monkeypatch):
    monkeypatch.setenv("WGPU_SKYBOX_CACHE", "0")
    scene = SEED_SCENE.with_sky(face_size=20)
    assert cache_path(make_plan(scene).cubemap) is None
    assert OffscreenRenderer(device, scene=scene).stats.cube_source == "cpu"


def test_a_still_scene_draws_on_demand_in_the_window(device, display, tmp_path):
    import os
    import subprocess
    import sys

    scene_file = tmp_path / "still.toml"
    scene_file.write_text(
        '[sky]\n[camera]\neye = [4, 2, 3]\n[[sphere]]\nmaterial = "gold"\n[floor]\n'
    )
    script = f"""
from wgpu_skybox.model.scene_file import load_scene
from wgpu_skybox.outputs.window import SkyboxWindow, check_display
from rendercanvas.glfw import loop
check_display()
app = SkyboxWindow(scene=load_scene({str(scene_file)!r}))
seed = SkyboxWindow()
def close_later():
    # 1.5 s from the seed's first frame: its start (a bake, pipelines) is not counted,
    # which on a loaded machine had left room for one frame.
    if seed.frames_drawn == 0:
        loop.call_later(0.05, close_later)
        return
    loop.call_later(1.5, app.canvas.close)
    loop.call_later(1.5, seed.canvas.close)
loop.call_later(0.05, close_later)
loop.run()
print(app.update_mode, app.frames_drawn, seed.update_mode, seed.frames_drawn)
"""
    result = subprocess.run(
        [sys.executable, "-c", script],
        capture_output=True,
        text=True,
        timeout=60,
        env={**os.environ, "DISPLAY": display},
    )
    assert result.returncode == 0, result.stderr
    mode, drawn, seed_mode, seed_drawn = result.stdout.split()
    assert mode == "ondemand" and seed_mode == "continuous"
    assert int(drawn) <= 3 < int(seed_drawn)


# -- scene files ---------------------------------------------------------------------


def test_the_example_scenes_load_and_render(device):
    from helpers import REPO

    for path in sorted((REPO / "docs" / "scenes").glob("*.toml")):
        scene = load_scene(path)
        image, _ = render(scene, size=(32, 24), device=device)
        assert image.shape == (24, 32, 4), path


def test_a_scene_file_describes_every_part():
    scene = parse_scene(
        """
        background = [0.1, 0.2, 0.3]
        [sky]
        sun = [0, 2, 0]
        face_size = 64
        [camera]
        eye = [1, 2, 3]
        target = [0, 1, 0]
        fov = 50
        near = 0.5
        far = 20
        [[sphere]]
        center = [1, 1, 1]
        radius = 0.5
        material = [0.5, 0.5, 0.5, 0.9]
        [[sphere]]
        material = "gold"
        reflects = "scene"
        probe_size = 64
        [floor]
        half_size = 4
        reflection = 0.1
        cell_size = 1
        light = 0.9
        dark = 0.1
        tint = [1, 1, 1]
        """
    )
    assert scene.background == (0.1, 0.2, 0.3)
    assert scene.sky == Sky(sun=(0.0, 1.0, 0.0), face_size=64)
    assert scene.camera.fixed and scene.camera.at(5.0).eye == (1.0, 2.0, 3.0)
    assert scene.spheres[0].material == (0.5, 0.5, 0.5, 0.9)
    assert scene.spheres[1] == Sphere(material="gold", reflects="scene", probe_size=64)
    assert scene.floor == Floor(
        half_size=4, reflection=0.1, cell_size=1, light=0.9, dark=0.1, tint=(1.0, 1.0, 1.0)
    )


def test_an_empty_scene_file_is_an_empty_scene():
    scene = parse_scene("")
    assert scene.sky is None and scene.floor is None and scene.spheres == ()
    assert not scene.camera.fixed  # the seed's orbit


def test_a_scene_file_saved_with_a_byte_order_mark_and_crlf_reads_as_without(tmp_path):
    """As Windows editors save it: the mark is not part of the TOML, CRLF is TOML's own."""
    text = '[camera]\nfov = 60\n\n[[sphere]]\nmaterial = "gold"\n'
    plain, windows = tmp_path / "plain.toml", tmp_path / "windows.toml"
    plain.write_text(text)
    windows.write_bytes(b"\xef\xbb\xbf" + text.replace("\n", "\r\n").encode())
    assert load_scene(windows) == load_scene(plain)
    assert load_scene(plain).camera.fov == 60.0


def test_an_orbit_can_be_configured():
    scene = parse_scene("[camera]\nradius = 2\nheight = 1\nbob = 0\nspeed = 1\n")
    eye = scene.camera.at(math.pi / 2).eye
    np.testing.assert_allclose(eye, (0.0, 1.0, 2.0), atol=1e-12)


BAD_SCENES = {
    "not toml": ("[sky", "not valid TOML"),
    "unknown top-level key": ("lights = 3", "unknown key 'lights'"),
    "unknown sky key": ("[sky]\nclouds = 1", "[sky]: unknown key 'clouds'"),
    "sun not a list": ('[sky]\nsun = "up"', "[sky] sun: expected a list of 3"),
    "sun two numbers": ("[sky]\nsun = [0, 1]", "[sky] sun: expected a list of 3"),
    "sun zero": ("[sky]\nsun = [0, 0, 0]", "[sky]: the sun direction must be a non-zero"),
    "sun nan": ("[sky]\nsun = [nan, 1, 0]", "[sky] sun: expected a list of 3 finite"),
    # What the atmosphere's keys mean hangs on the model: a model of the wrong type is
    # named first, not the key beside it.
    "model a list beside an atmosphere key": (
        '[sky]\nsun_elevation = 5.0\nmodel = ["atmosphere"]',
        '[sky] model: expected "procedural" or "atmosphere", got [\'atmosphere\']',
    ),
    "model a number before an atmosphere key": (
        "[sky]\nmodel = 1\naltitude = 5.0",
        '[sky] model: expected "procedural" or "atmosphere", got 1',
    ),
    "an atmosphere key beside model procedural": (
        '[sky]\nmodel = "procedural"\nsun_elevation = 5.0',
        '[sky] sun_elevation: a key of model = "atmosphere"',
    ),
    "face size fraction": ("[sky]\nface_size = 2.5", "[sky] face_size: expected a whole number"),
    "face size zero": ("[sky]\nface_size = 0", "face_size must lie in 1..65536"),
    "face size bool": ("[sky]\nface_size = true", "[sky] face_size: expected a whole number"),
    "camera fov string": ('[camera]\nfov = "wide"', "[camera] fov: expected a number"),
    "camera fov zero": ("[camera]\nfov = 0", "fov must lie in 0.01..179.99"),
    "camera eye at target": ("[camera]\neye = [0, 0.9, 0]", "different points"),
    "camera near beyond far": ("[camera]\nnear = 5\nfar = 1", "must be greater than near"),
    "camera unknown key": ("[camera]\nzoom = 2", "[camera]: unknown key 'zoom'"),
    "camera speed inf": ("[camera]\nspeed = inf", "[camera] speed: expected a finite number"),
    "sphere as table": ("[sphere]\nradius = 1", "sphere must be an array of tables"),
    "sphere unknown key": ("[[sphere]]\ncolour = 1", "[[sphere]] #1: unknown key 'colour'"),
    "sphere radius zero": ("[[sphere]]\nradius = 0", "radius must lie in"),
    "sphere radius string": (
        '[[sphere]]\nradius = "big"',
        "[[sphere]] #1 radius: expected a number",
    ),
    "sphere material unknown": (
        '[[sphere]]\nmaterial = "brass"',
        "[[sphere]] #1 material: expected one of",
    ),
    "sphere material out of range": (
        "[[sphere]]\nmaterial = [2, 0, 0, 1]",
        "material components must lie in [0, 1]",
    ),
    "second sphere bad": (
        '[[sphere]]\n[[sphere]]\nreflects = "all"',
        '[[sphere]] #2 reflects: expected "sky" or "scene"',
    ),
    "probe size too big": (
        "[[sphere]]\nprobe_size = 9999",
        "probe_size must lie in 1..2048, not 9999",
    ),
    "floor reflection above 1": ("[floor]\nreflection = 2", "floor reflection must lie in 0..1"),
    "floor tint short": ("[floor]\ntint = [1, 1]", "[floor] tint: expected a list of 3"),
    "floor too many cells": ("[floor]\nhalf_size = 500", "at most 99 cells"),
    "floor unknown key": ("[floor]\nsize = 9", "[floor]: unknown key 'size'"),
    "background out of range": (
        "background = [0, 0, 2]",
        "background must have components in [0, 1]",
    ),
    "background not a list": ('background = "black"', "background: expected a list of 3"),
    "exposure a word": (
        '[sky]\nmodel = "atmosphere"\nexposure = "bright"',
        '[sky] exposure: expected "auto" or a number',
    ),
    "exposure auto on the seed's sky": ('[sky]\nexposure = "auto"', "apply to HDR skies"),
}


@pytest.mark.parametrize("text,message", BAD_SCENES.values(), ids=BAD_SCENES.keys())
def test_bad_scene_files_name_the_file_the_key_and_what_was_expected(tmp_path, text, message):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(SceneFileError) as caught:
        load_scene(path)
    assert str(path) in str(caught.value)
    assert message in str(caught.value), str(caught.value)


def test_bad_scene_files_on_the_command_line(tmp_path, cli):
    path = tmp_path / "bad.toml"
    path.write_text("[sky]\nface_size = -3\n")
    for command in (["snapshot", tmp_path / "x.png"], ["plan"], ["window", "--max-frames", "1"]):
        result = run_cli(*command, "--scene", path, env={"DISPLAY": ""})
        assert result.returncode == 2, command
        assert "error:" in result.stderr and str(path) in result.stderr
        assert "face_size" in result.stderr and "Traceback" not in result.stderr
    assert not (tmp_path / "x.png").exists()
    for missing in (tmp_path / "none.toml", tmp_path):
        result = cli("plan", "--scene", missing)
        assert result.returncode == 2 and "error:" in result.stderr


def test_the_plan_command_prints_json(tmp_path, cli):
    path = tmp_path / "scene.toml"
    path.write_text(
        '[[sphere]]\nmaterial = "steel"\n'
        '[[sphere]]\ncenter = [2, 1, 0]\nreflects = "scene"\n'
        "[floor]\nreflection = 0\n"
    )
    result = cli("plan", "--scene", path, "--json")
    assert result.returncode == 0, result.stderr
    plan = json.loads(result.stdout)
    assert plan["cubemap"] is None
    names = [p["name"] for p in plan["passes"]]
    # A scene file's default quality is "fine": its analytic edges draw edge passes.
    assert names[:4] == ["sphere", "sphere probe", "sphere scene-reflection", "floor"]
    assert names[4:] == ["floor edges", "sphere edges"]
    for p in plan["passes"]:
        assert {"name", "features", "instances", "per_frame"} <= set(p)
        assert any(word in p["name"] for word in ("sky", "sphere", "floor"))
    assert not any("env" in p["features"] for p in plan["passes"])
    seed = json.loads(cli("plan", "--json").stdout)
    assert seed["cubemap"]["size"] == 256
    assert [p["name"] for p in seed["passes"]] == ["sphere", "floor", "skybox"]
    assert all("env" in p["features"] for p in seed["passes"])
    assert cli("plan").stdout.startswith("cubemap: 6 x 256x256")


def _negative_zeros(value) -> list:
    """Every -0.0 in parsed JSON data."""
    if isinstance(value, float):
        return [value] if value == 0 and math.copysign(1.0, value) < 0 else []
    items = value.values() if isinstance(value, dict) else value
    if isinstance(value, (dict, list)):
        return [zero for item in items for zero in _negative_zeros(item)]
    return []


def test_the_plan_never_prints_a_negative_zero(tmp_path, capsys):
    from wgpu_skybox.cli import main

    physical = tmp_path / "physical.toml"
    physical.write_text('[sky]\nmodel = "atmosphere"\nsun_elevation = -0.0\nsun_azimuth = -0.0\n')
    procedural = tmp_path / "procedural.toml"
    procedural.write_text("[sky]\nsun = [-0.0, 1.0, -0.0]\n")
    cases = [
        ["--sky-model", "atmosphere", "--sun-elevation", "-0", "--sun-azimuth", "-0.0"],
        ["--sky-model", "atmosphere", "--sun-elevation=-0e0", "--sun-azimuth", "-0e5"],
        ["--scene", physical],
        ["--scene", procedural],
    ]
    for case in cases:
        assert main(["plan", *map(str, case)]) == 0
        text = capsys.readouterr().out
        assert not re.search(r"(?<![\w.])-0(\.0*)?(?![\w.])", text), text
        assert "procedural" in str(case[-1]) or "(sun at 0 deg, azimuth 0;" in text, text
        assert main(["plan", "--json", *map(str, case)]) == 0
        data = json.loads(capsys.readouterr().out)
        assert _negative_zeros(data) == [], case
    # The check itself finds one: the sun's own vector holds -0.0.
    assert _negative_zeros(json.loads(json.dumps(parse_scene(procedural.read_text()).sky.sun)))


def test_two_probe_spheres_without_a_sky_see_each_other(device):
    scene = Scene(
        background=(0.3, 0.4, 0.5),
        sky=None,
        spheres=(
            Sphere(center=(-1.1, 1.0, 0.0), material="chrome", reflects="scene"),
            Sphere(center=(1.1, 1.0, 0.0), material="gold", reflects="scene"),
        ),
    )
    camera = Camera(eye=(0.0, 1.6, 4.5), target=(0.0, 1.0, 0.0))
    size = (160, 120)
    image, renderer = render(scene, camera, size=size, device=device)
    assert renderer.stats.pipelines_created == 3  # sphere, probe-reflecting sphere, floor
    expected, hit = traced(scene, camera, size=size)
    mirrors = (hit >= 0) & (hit < 2) & ~near(hit >= 2) & ~near(hit < 0)
    inner = mirrors & smooth(scene, camera, size)
    assert_levels(image, expected, inner, name="two-probes")


# The standard positions of 4x MSAA's samples in a pixel (Vulkan, D3D, WebGPU).
MSAA4_SAMPLES = ((0.375, 0.125), (0.875, 0.375), (0.125, 0.625), (0.625, 0.875))


@pytest.mark.parametrize("sphere", ["analytic", "mesh"])
@pytest.mark.parametrize("msaa", [1, 4])
def test_the_mirror_scene_matches_the_ray_tracer_with_and_without_msaa(device, msaa, sphere):
    # Multisampled probe faces must land in their own cube layers (lavapipe resolves
    # every layer into layer 0 unless each face resolves into a 2D texture first).
    from wgpu_skybox import RenderSettings
    from wgpu_skybox.model.scene_file import load_scene

    from helpers import REPO

    scene = load_scene(REPO / "docs" / "scenes" / "mirror.toml")
    camera = scene.camera.at(0.0)
    size = (160, 120)
    settings = RenderSettings(msaa=msaa, sphere=sphere)
    image, _ = render(scene, camera, size=size, device=device, settings=settings)
    expected, hit = traced(scene, camera, size=size)
    if msaa == 4 and sphere == "analytic":
        # The ray-cast sphere casts a ray at each sample: the mirror's reflection of
        # the checker is the average of the four samples' (the mesh's is the centre's).
        rays = [
            rt.camera_rays(camera.eye, camera.target, camera.fov, *size, jitter=j)
            for j in MSAA4_SAMPLES
        ]
        expected = np.mean([rt.trace_scene(scene, camera.eye, r)[0] for r in rays], axis=0)
    mirror = (hit == 0) & ~near(hit != 0)
    assert mirror.sum() > 500
    diff = levels(image, expected)[mirror]
    assert np.percentile(diff, 90) <= 3.0 and diff.mean() <= 2.0
