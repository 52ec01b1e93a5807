"""The page's mirror contract: each function the page computes itself (its maths, the
camera, the orbit control, the metals, the packing ...) against the Python function that
wgpu_skybox/web/page/mirrors.js names for it, over seeded random inputs, in node and in
Python, to float32 tolerance. A mirror without cases here, a case without its mirror,
an export of a mirrored module left out of the list or a name that resolves to nothing
fails."""

from __future__ import annotations

import base64
import importlib
import json
import math
import shutil
import subprocess
from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pytest

from wgpu_skybox.gpu.compute import uniform_words
from wgpu_skybox.gpu.executor import drawn
from wgpu_skybox.gpu.frame_bindings import outside_spheres
from wgpu_skybox.model import controls
from wgpu_skybox.model.atmosphere import EFFECTS, Atmosphere, sun_direction, sun_on_path
from wgpu_skybox.model.camera import Camera, _cross, _unit, look_at, orbit_eye, perspective
from wgpu_skybox.model.materials import PRESETS, cycle_material, material_at, sphere_materials
from wgpu_skybox.model.scene import CameraRig, Floor, Scene, Sky, Sphere
from wgpu_skybox.model.settings import SEED_SETTINGS, RenderSettings
from wgpu_skybox.plan.changes import steps_reading
from wgpu_skybox.plan.make import make_plan
from wgpu_skybox.plan.uniforms import frame_bytes, sphere_instances, tone_map_bytes
from wgpu_skybox.skies.texels import mip_size
from wgpu_skybox.web.site import site_data, web_settings

from helpers import IN_CI, REPO

PAGE = REPO / "wgpu_skybox" / "web" / "page"
RUNNER = REPO / "tests" / "helpers" / "page_mirrors.mjs"
CASES_EACH = 100
FLOAT32 = 4 * 2.0**-24  # four float32 roundings, relative to the result's scale


def _node(*args, stdin=None):
    node = shutil.which("node")
    if node is None:
        # Outside CI only (make test installs node for ESLint): told, not failed.
        if IN_CI:
            pytest.fail("CI=true and node is missing (apt-get install nodejs)")
        pytest.skip("node is not installed: the page's mirrors run in node")
    result = subprocess.run(
        [node, str(RUNNER), str(PAGE), *args],
        input=stdin,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 0, result.stderr
    return json.loads(result.stdout)


# -- random inputs ---------------------------------------------------------------------


def _vector(rng, scale=10.0, n=3):
    return [float(x) for x in rng.uniform(-scale, scale, n)]


def _camera(rng):
    eye = _vector(rng)
    target = [e + d for e, d in zip(eye, _vector(rng, 5.0))]
    near = float(rng.uniform(0.01, 1.0))
    return {
        "eye": eye,
        "target": target,
        "fov": float(rng.uniform(10, 150)),
        "near": near,
        "far": near + float(rng.uniform(1, 100)),
        "up": _vector(rng, 1.0) if rng.random() < 0.5 else [0.0, 1.0, 0.0],
    }


def _py_camera(c):
    return Camera(
        eye=c["eye"], target=c["target"], fov=c["fov"], near=c["near"], far=c["far"], up=c["up"]
    )


def _rig(rng):
    eye = tuple(_vector(rng)) if rng.random() < 0.3 else None
    target = tuple(_vector(rng, 2.0))
    if eye is not None and math.dist(eye, target) < 0.1:
        eye = None
    return CameraRig(
        eye=eye,
        target=target,
        fov=float(rng.uniform(20, 120)),
        orbit_radius=float(rng.uniform(1, 10)),
        orbit_height=float(rng.uniform(-2, 5)),
        orbit_bob=float(rng.uniform(0, 1)),
        orbit_speed=float(rng.choice([0.0, rng.uniform(-2, 2)])),
    )


def _time(rng):
    return float(rng.choice([rng.uniform(0, 100), rng.uniform(-100, 0), rng.uniform(0, 1e7)]))


def _material(rng):
    kind = rng.integers(0, 4)
    if kind == 0:
        return "cycle"
    if kind == 1:
        return "diffuse"
    if kind == 2:
        return str(rng.choice(list(PRESETS)))
    return tuple(float(x) for x in rng.uniform(0, 1, 4))


def _scene(rng, least=0):
    spheres = tuple(
        Sphere(
            center=tuple(_vector(rng, 3.0)),
            radius=float(rng.uniform(0.2, 1.5)),
            material=_material(rng),
            roughness=float(rng.choice([0.0, rng.uniform(0, 1)])),
            albedo=tuple(float(x) for x in rng.uniform(0, 1, 3)),
        )
        for _ in range(rng.integers(least, 4))
    )
    floor = None
    if rng.random() < 0.7:
        floor = Floor(
            half_size=float(rng.uniform(2, 20)),
            reflection=float(rng.uniform(0, 1)),
            cell_size=float(rng.uniform(0.5, 4)),
            light=float(rng.uniform(0.5, 1)),
            dark=float(rng.uniform(0, 0.5)),
            tint=tuple(float(x) for x in rng.uniform(0, 1, 3)),
        )
    sun = _unit(_vector(rng, 1.0))[0]
    return Scene(
        background=tuple(float(x) for x in rng.uniform(0, 1, 3)),
        sky=Sky(sun=sun, face_size=16),
        camera=_rig(rng),
        spheres=spheres,
        floor=floor,
    )


def _data(scene):
    return site_data(scene, SEED_SETTINGS)


def _plan_spheres(scene):
    return make_plan(scene, web_settings(SEED_SETTINGS, scene)).spheres


def _camera_json(camera):
    return {
        "eye": list(camera.eye),
        "target": list(camera.target),
        "fov": camera.fov,
        "near": camera.near,
        "far": camera.far,
        "up": list(camera.up),
    }


# -- each mirror: (JS arguments, the Python result), or a case dict ----------------------


def _view_matrix(rng):
    eye, target, up = _vector(rng), _vector(rng), _vector(rng, 1.0)
    choice = rng.integers(0, 5)
    if choice == 1:  # straight along up: the nudged roll
        up = [0.0, 1.0, 0.0]
        target = [eye[0], eye[1] + float(rng.choice([-1, 1]) * rng.uniform(0.1, 5)), eye[2]]
    elif choice == 2:  # along a z up
        up = [0.0, 0.0, 1.0]
        target = [eye[0], eye[1], eye[2] + float(rng.uniform(0.1, 5))]
    elif choice == 3:
        target = list(eye)  # refused
    try:
        expected = look_at(eye, target, up).ravel().tolist()
    except ValueError as exc:
        expected = {"error": str(exc)}
    return [eye, target, up], expected


def _camera_matrices(rng):
    c = _camera(rng)
    aspect = float(rng.uniform(0.2, 5))
    camera = _py_camera(c)
    projection = camera.projection(aspect)
    expected = {
        "viewProj": (projection @ camera.view()).ravel().tolist(),
        "skyViewProj": (projection @ camera.sky_view()).ravel().tolist(),
        "focal": projection[1, 1],
        "near": c["near"],
        "far": c["far"],
    }
    return [c, aspect], expected


def _orbit_eye(rng):
    orbit = {k: float(rng.uniform(-3, 5)) for k in ("radius", "height", "bob", "speed")}
    time = _time(rng)
    return [time, orbit], orbit_eye(time, **orbit).tolist()


def _camera_at(rng):
    rig = _rig(rng)
    time = _time(rng)
    rig_json = _data(Scene(camera=rig))["scene"]["camera"]
    return [rig_json, time], _camera_json(rig.at(time))


def _orbit_control(rng):
    rig = _rig(rng)
    data = _data(Scene(camera=rig))
    control = controls.OrbitControl(rig)
    calls, expected = [], []
    for _ in range(12):
        step = rng.integers(0, 4)
        time = float(rng.uniform(0, 60))
        if step == 0:
            current = control.camera(time)
            dx, dy = (float(x) for x in rng.uniform(-300, 300, 2))
            calls.append(["drag", dx, dy, _camera_json(current)])
            control.drag(dx, dy, current)
            expected.append(None)
        elif step == 1:
            dy = float(rng.uniform(-500, 500))
            calls.append(["wheel", dy])
            control.wheel(dy)
            expected.append(None)
        elif step == 2 and rng.random() < 0.3:
            calls.append(["reset"])
            control.reset()
            expected.append(None)
        calls.append(["camera", time])
        expected.append(_camera_json(control.camera(time)))
    return {"args": [data["scene"]["camera"], data["controls"]], "calls": calls}, expected


def _stepped_elevation(rng):
    elevation = float(rng.choice([rng.uniform(-90, 90), 90.0, -90.0, 89.5, -89.5]))
    action = str(rng.choice(["sun up", "sun down"]))
    return [elevation, action, controls.SUN_STEP], controls.stepped_elevation(elevation, action)


def _sun_direction(rng):
    elevation, azimuth = float(rng.uniform(-90, 90)), float(rng.uniform(-360, 360))
    return [elevation, azimuth], list(sun_direction(elevation, azimuth))


def _sun_on_path(rng):
    path = [[float(rng.uniform(-90, 90)), float(rng.uniform(-360, 360))] for _ in range(2)]
    path.append(float(rng.choice([rng.uniform(0.01, 100), 1e-3, 1e7])))
    time = float(rng.choice([rng.uniform(-10, 200), 0.0, path[2]]))
    return [path, time], list(sun_on_path(path, time))


def _mip_size(rng):
    size, level = int(rng.integers(1, 4097)), int(rng.integers(0, 15))
    return [size, level], mip_size(size, level)


def _cycle_material(rng):
    time = _time(rng)
    return [_data(Scene())["materials"], time], cycle_material(time).tolist()


def _material_at(rng):
    material = _material(rng)
    if material == "diffuse":
        material = "gold"
    time = _time(rng)
    js = list(material) if isinstance(material, tuple) else material
    return [_data(Scene())["materials"], js, time], material_at(material, time).tolist()


def _sphere_materials(rng):
    scene = _scene(rng)
    data = _data(scene)
    override = rng.choice([None, "cycle", *PRESETS])
    override = None if override is None else str(override)
    time = _time(rng)
    expected = [list(m) for m in sphere_materials(_plan_spheres(scene), time, override)]
    page = {"scene": {"spheres": data["scene"]["spheres"]}, "materials": data["materials"]}
    return [page, time, override], expected


def _animated(rng):
    # The window's answer (SkyboxWindow.animated): the plan of the scene as shown (the
    # chosen metal on every metal sphere) moves, and time runs.
    scene = _scene(rng)
    if rng.random() < 0.5:  # a still camera: the metals alone decide
        scene = replace(scene, camera=CameraRig(eye=(3.0, 2.0, 1.0)))
    if rng.random() < 0.25:  # diffuse spheres alone: no metal to cycle
        scene = replace(scene, spheres=tuple(replace(s, material="diffuse") for s in scene.spheres))
    override = rng.choice([None, "cycle", *PRESETS])
    override = None if override is None else str(override)
    paused = bool(rng.random() < 0.3)
    shown = scene if override is None else scene.with_material(override)
    moving = not make_plan(shown, web_settings(SEED_SETTINGS, shown)).static
    data = _data(scene)
    page = {"plan": {"per_frame": data["plan"]["per_frame"]}, "scene": data["scene"]}
    return [page, override, paused], moving and not paused


def _outside_spheres(rng):
    spheres = [
        SimpleNamespace(center=tuple(_vector(rng, 2.0)), radius=float(rng.uniform(0.2, 2)))
        for _ in range(rng.integers(0, 5))
    ]
    eye = _vector(rng, 3.0)
    if spheres and rng.random() < 0.2:  # on a surface: inside
        s = spheres[0]
        eye = [c + s.radius * d for c, d in zip(s.center, _unit(_vector(rng, 1.0))[0])]
    skip = int(rng.integers(0, len(spheres))) if spheres and rng.random() < 0.5 else None
    js = [{"center": list(s.center), "radius": s.radius} for s in spheres]
    return [eye, js, skip], outside_spheres(eye, spheres, skip)


def _drawn(rng):
    where = str(rng.choice(["outside probes", "inside probes", "everywhere", "nowhere"]))
    first = int(rng.integers(0, 4))
    inside = None if rng.random() < 0.4 else int(rng.integers(0, 4))
    expected = drawn(
        SimpleNamespace(where=where, first=first), SimpleNamespace(inside_probe=inside)
    )
    return [{"where": where, "first": first}, inside], expected


def _from_base64(rng):
    data = rng.integers(0, 256, int(rng.integers(0, 100)), dtype=np.uint8).tobytes()
    return [base64.b64encode(data).decode()], list(base64.b64decode(base64.b64encode(data)))


def _to_base64(rng):
    data = rng.integers(0, 256, int(rng.integers(0, 70000)), dtype=np.uint8).tobytes()
    return {"args": [list(data)], "bytes": [0]}, base64.b64encode(data).decode()


def _pack_frame(rng):
    scene = _scene(rng)
    camera = _py_camera(_camera(rng))
    aspect, height = float(rng.uniform(0.2, 5)), int(rng.integers(1, 4000))
    projection = camera.projection(aspect)
    matrices = {
        "viewProj": (projection @ camera.view()).ravel().tolist(),
        "skyViewProj": (projection @ camera.sky_view()).ravel().tolist(),
        "focal": projection[1, 1],
        "near": camera.near,
        "far": camera.far,
    }
    data = _data(scene)
    page = {"frame_layout": data["frame_layout"], "scene": data["scene"]}
    expected = np.frombuffer(frame_bytes(camera, aspect, scene, height), np.float32)
    return [page, matrices, list(camera.eye), height], expected.tolist()


def _pack_instances(rng):
    scene = _scene(rng, least=1)  # no instance buffer without a sphere
    data = _data(scene)
    spheres = _plan_spheres(scene)
    materials = rng.uniform(-1, 1, (len(spheres), 4))
    page = {"instance_layout": data["instance_layout"], "scene": data["scene"]}
    expected = np.frombuffer(sphere_instances(spheres, materials).tobytes(), np.float32)
    return [page, materials.tolist()], expected.tolist()


def _pack_tone_map(rng):
    # The key's bits are the hash's input: a time float32 cannot hold exactly rounds alike.
    time = float(rng.choice([0.0, -0.0, rng.uniform(0, 1e5), rng.integers(0, 10**6) / 60]))
    still = bool(rng.random() < 0.2)
    return [time, still], np.frombuffer(tone_map_bytes(time, still), np.uint32).tolist()


def _build(rng):
    """The sky's build of a random scene: the atmosphere's (some effects), or a
    procedural or image-less sky with mips and irradiance."""
    spheres = (Sphere(roughness=0.5),) if rng.random() < 0.7 else ()
    floor = Floor(lit="sky") if rng.random() < 0.5 else None
    if rng.random() < 0.6:
        effects = tuple(e for e in EFFECTS if rng.random() < 0.7) or ("rayleigh",)  # one at least
        model = Atmosphere(sun_elevation=float(rng.uniform(-10, 90)), effects=effects)
        sky = Sky(atmosphere=model, face_size=int(rng.choice([16, 32, 64])))
    else:
        sky = Sky(face_size=int(rng.choice([16, 32, 64])))
    settings = RenderSettings(bake=str(rng.choice(["cpu", "gpu"])) if not sky.atmosphere else "gpu")
    scene = Scene(sky=sky, spheres=spheres, floor=floor)
    plan = make_plan(scene, settings)
    return plan.cubemap.build, plan.to_json()["cubemap"]["build"]


def _uniform_words(rng):
    build, data = _build(rng)
    uniforms = [i for i, r in enumerate(build.resources) if r.kind == "uniform"]
    if not uniforms:
        return _uniform_words(rng)
    at = int(rng.choice(uniforms))
    expected = uniform_words(build.resources[at]).view(np.uint32).tolist()
    return [data["resources"][at]], expected


def _steps_reading(rng):
    build, data = _build(rng)
    names = [r.name for r in build.resources]
    changed = [str(n) for n in rng.choice(names, int(rng.integers(0, 4)))]
    return [data["steps"], changed], list(steps_reading(build.steps, changed))


def _vectors(function):
    def case(rng):
        a, b = _vector(rng), _vector(rng)
        value = function(a, b)
        return [a, b], value.tolist() if isinstance(value, np.ndarray) else value

    return case


CASES = {
    "sub": _vectors(np.subtract),
    "dot3": _vectors(lambda a, b: float(np.dot(a, b))),
    "cross": _vectors(lambda a, b: list(_cross(a, b))),
    "unit": lambda rng: (
        [v := _vector(rng) if rng.random() < 0.9 else [0.0, 0.0, 0.0]],
        [list(_unit(v)[0]), _unit(v)[1]],
    ),
    "viewMatrix": _view_matrix,
    "perspective": lambda rng: (
        args := [float(rng.uniform(1, 179)), float(rng.uniform(0.1, 10)), 0.1, 100.0],
        perspective(*args).ravel().tolist(),
    ),
    "multiply": lambda rng: (
        [(a := rng.uniform(-5, 5, 16)).tolist(), (b := rng.uniform(-5, 5, 16)).tolist()],
        np.matmul(a.reshape(4, 4), b.reshape(4, 4)).ravel().tolist(),
    ),
    "cameraMatrices": _camera_matrices,
    "orbitEye": _orbit_eye,
    "cameraAt": _camera_at,
    "OrbitControl": _orbit_control,
    "steppedElevation": _stepped_elevation,
    "sunDirection": _sun_direction,
    "sunOnPath": _sun_on_path,
    "mipSize": _mip_size,
    "cycleMaterial": _cycle_material,
    "materialAt": _material_at,
    "sphereMaterials": _sphere_materials,
    "animated": _animated,
    "outsideSpheres": _outside_spheres,
    "drawn": _drawn,
    "fromBase64": _from_base64,
    "toBase64": _to_base64,
    "packFrame": _pack_frame,
    "packInstances": _pack_instances,
    "packToneMap": _pack_tone_map,
    "uniformWords": _uniform_words,
    "stepsReading": _steps_reading,
}


def _resolve(dotted: str):
    """The Python attribute a dotted name names: the longest importable module, then
    attributes."""
    parts = dotted.split(".")
    for split in range(len(parts), 0, -1):
        try:
            value = importlib.import_module(".".join(parts[:split]))
        except ImportError:
            continue
        for name in parts[split:]:
            value = getattr(value, name, None)
        return value
    return None


def _scale(value) -> float:
    if isinstance(value, bool) or value is None or isinstance(value, str):
        return 0.0
    if isinstance(value, (int, float)):
        return abs(value)
    if isinstance(value, dict):
        return max((_scale(v) for v in value.values()), default=0.0)
    return max((_scale(v) for v in value), default=0.0)


def _same(js, py, scale, where) -> None:
    if isinstance(py, bool) or py is None or isinstance(py, str):
        assert js == py, where
    elif isinstance(py, int):  # words and counts: exactly
        assert js == py and isinstance(js, int) and not isinstance(js, bool), (where, js, py)
    elif isinstance(py, (int, float)):
        assert isinstance(js, (int, float)) and not isinstance(js, bool), (where, js)
        assert abs(js - py) <= FLOAT32 * max(scale, 1.0), (where, js, py)
    elif isinstance(py, dict):
        assert isinstance(js, dict) and sorted(js) == sorted(py), (where, js)
        for key in py:
            _same(js[key], py[key], scale, f"{where}.{key}")
    else:
        assert isinstance(js, list) and len(js) == len(py), (where, js)
        for i, (a, b) in enumerate(zip(js, py)):
            _same(a, b, scale, f"{where}[{i}]")


def test_every_mirror_is_listed_and_named_with_a_python_function_that_exists():
    contract = _node("describe")
    mirrors = contract["mirrors"]
    exported = {name for names in contract["exports"].values() for name in names}
    assert sorted(exported - set(mirrors)) == [], "exports of a mirrored module not in MIRRORS"
    assert sorted(set(mirrors) - exported) == [], "MIRRORS names functions the page lacks"
    assert all(kind == "function" for kind in contract["kinds"].values()), contract["kinds"]
    assert sorted(mirrors) == sorted(CASES), "each mirror needs its cases here, and no more"
    for name, dotted in mirrors.items():
        counterpart = _resolve(dotted)
        assert callable(counterpart), f"{name}'s counterpart {dotted} is no Python function"


def test_every_mirror_agrees_with_its_python_counterpart_over_random_inputs():
    rng = np.random.default_rng(26)
    cases, expected = [], []
    for name, make in sorted(CASES.items()):
        for _ in range(CASES_EACH):
            spec, value = make(rng)
            case = spec if isinstance(spec, dict) else {"args": spec}
            cases.append({"name": name, **case})
            expected.append(value)
    results = _node(stdin=json.dumps(cases))
    assert len(results) == len(cases)
    for i, (case, result, value) in enumerate(zip(cases, results, expected)):
        where = f"{case['name']} case {i}"
        if isinstance(value, dict) and set(value) == {"error"}:
            assert result == value, (where, result)
            continue
        assert "error" not in result, (where, result)
        _same(result["value"], value, _scale(value), where)
