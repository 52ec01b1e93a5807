"""The library under hostile input: TypeError or ValueError naming the argument, or a
correct result; several threads at once; a renderer that cannot fit refuses up front."""

import threading

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import wgpu_skybox as ws
from wgpu_skybox import (
    Camera,
    OffscreenRenderer,
    RenderSettings,
    Scene,
    SceneRenderer,
    Sphere,
    bake_faces,
    look_at,
    material_at,
    parse_scene,
    perspective,
    render,
    sky,
)
from wgpu_skybox.plan.memory import MemoryBudgetError
from wgpu_skybox.runtime.arguments import excerpt

# Wrong kinds of value: TypeError, naming the argument.
WRONG_TYPES = {
    "camera as a string": (lambda: render(camera="front", size=(8, 8)), "camera"),
    "scene None": (lambda: render(scene=None, size=(8, 8)), "scene"),
    # (settings=None is the default: the scene's own quality.)
    "settings as a number": (lambda: render(settings=3, size=(8, 8)), "settings"),
    "settings as a dict": (lambda: render(settings={"msaa": 4}, size=(8, 8)), "settings"),
    "parse_scene(None)": (lambda: parse_scene(None), "text"),
    "size as bytes": (lambda: render(size=b"\x10\x10"), "size"),
    "size as a set": (lambda: render(size={16, 17}), "size"),
    "size of floats": (lambda: render(size=(16.0, 8.0)), "size"),
    "material 0": (lambda: render(size=(8, 8), material=0), "material"),
    "eye as a string": (lambda: Camera(eye="123"), "eye"),
    "msaa True": (lambda: RenderSettings(msaa=True), "msaa"),
    "msaa 4.0": (lambda: RenderSettings(msaa=4.0), "msaa"),
    "time as a string": (lambda: render(time="1", size=(8, 8)), "time"),
    "face size as a float": (lambda: bake_faces(8.0), "size"),
    "faces as a list": (lambda: SceneRenderer(ws.get_device(), faces=[1, 2]), "faces"),
    "sphere in place of spheres": (lambda: Scene(spheres=Sphere()), "spheres"),
    "a string in spheres": (lambda: Scene(spheres=("chrome",)), "spheres"),
    "resize by floats": (lambda: _fresh_renderer().resize(10.0, 10.0), "width"),
    "directions as text": (lambda: sky(["a", "b", "c"]), "directions"),
    "texel format as a number": (lambda: RenderSettings(texel_format=8), "texel_format"),
    "adapter as a number": (lambda: ws.get_device(adapter=3), "adapter"),
    "device as a string": (lambda: ws.OffscreenRenderer(device="x"), "device must be a GPUDevice"),
    "an atmosphere of the wrong kind": (lambda: ws.Sky(atmosphere="earth"), "an Atmosphere"),
}

# The right kind, a wrong value: ValueError, naming the argument.
WRONG_VALUES = {
    "a tessellation of the ray-cast sphere": (
        lambda: RenderSettings(sphere_bands=12, sphere_segments=16),
        "mesh sphere's",
    ),
    "time 10**400": (lambda: render(time=10**400, size=(8, 8)), "time"),
    "eye 10**400": (lambda: Camera(eye=(10**400, 0, 0)), "eye"),
    "material ''": (lambda: render(size=(8, 8), material=""), "material"),
    "material []": (lambda: render(size=(8, 8), material=[]), "material"),
    "look_at with a zero up": (lambda: look_at((1, 2, 3), (0, 0, 0), up=(0, 0, 0)), "up"),
    "perspective fov 0": (lambda: perspective(0.0, 1.0, 0.1, 10), "fov"),
    "perspective far < near": (lambda: perspective(60, 1.0, 1.0, 0.5), "far"),
    "sky of NaN": (lambda: sky([np.nan, 1.0, 0.0]), "finite"),
    "sky of shape (2,)": (lambda: sky([1.0, 0.0]), "shape"),
    "unknown colour format": (lambda: SceneRenderer(ws.get_device(), "rgb9e5ufloat"), "format"),
    "resize 100000x100000": (lambda: _fresh_renderer().resize(100000, 100000), "at most"),
    "faces of the wrong shape": (
        lambda: SceneRenderer(ws.get_device(), faces=np.zeros((6, 8, 8, 4), np.uint8)),
        "shape",
    ),
    "faces of the wrong dtype": (
        lambda: SceneRenderer(ws.get_device(), faces=np.zeros((6, 256, 256, 4), np.float32)),
        "float32",
    ),
    "faces with NaN texels": (
        lambda: SceneRenderer(
            ws.get_device(),
            settings=RenderSettings(texel_format="rgba32float"),
            faces=np.full((6, 256, 256, 4), np.nan, np.float32),
        ),
        "finite",
    ),
    "size (3,)": (lambda: render(size=(3,)), "size"),
    "frame -1": (lambda: ws.frame_time(-1), "frame"),
    "unknown adapter": (lambda: ws.get_device(adapter="no such adapter"), "adapters here"),
}


def _fresh_renderer():
    return SceneRenderer(ws.get_device())


@pytest.mark.parametrize("call,name", WRONG_TYPES.values(), ids=WRONG_TYPES.keys())
def test_the_wrong_kind_of_value_is_a_type_error_naming_it(device, call, name):
    with pytest.raises(TypeError, match=name):
        call()


@pytest.mark.parametrize("call,name", WRONG_VALUES.values(), ids=WRONG_VALUES.keys())
def test_a_wrong_value_is_a_value_error_naming_it(device, call, name):
    with pytest.raises(ValueError, match=name):
        call()


def test_error_messages_quote_only_an_excerpt():
    huge = [0.5] * 8_000_000
    with pytest.raises(ValueError) as caught:
        Camera(eye=huge)
    assert len(str(caught.value)) < 200
    assert len(excerpt("x" * 10**6)) <= 60 and len(excerpt(list(range(10**6)))) <= 60


# Arbitrary values of every kind a caller might pass by mistake.
anything = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(),
    st.integers(min_value=10**300),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=8),
    st.binary(max_size=4),
    st.lists(st.floats(-10, 10), max_size=5).map(tuple),
    st.lists(st.integers(-3, 40), max_size=4),
    st.dictionaries(st.text(max_size=3), st.integers(), max_size=2),
    st.sampled_from(["cycle", "gold", "chrome", "rgba8unorm", "analytic", "scene"]),
    st.just(np.float32(0.5)),
    st.just(np.array([1.0, 2.0, 3.0])),
)

# Each public entry point with the arguments it is fuzzed over; the others are valid.
ENTRY_POINTS = {
    "Camera": lambda a, b: Camera(eye=a, target=(0, 0.9, 0), fov=b if b is not None else 70),
    "look_at": lambda a, b: look_at(a, (0, 0, 0), b if b is not None else (0, 1, 0)),
    "perspective": lambda a, b: perspective(a, b, 0.1, 50),
    "material_at": lambda a, b: material_at(a, b),
    "cycle_material": lambda a, b: ws.cycle_material(a),
    "frame_time": lambda a, b: ws.frame_time(a),
    "sky": lambda a, b: sky(a),
    "Sphere": lambda a, b: Sphere(center=a, radius=b if b is not None else 1.0),
    "Scene": lambda a, b: Scene(background=a),
    "Sky": lambda a, b: ws.Sky(sun=a, face_size=b if b is not None else 8),
    "Floor": lambda a, b: ws.Floor(reflection=a, tint=b if b is not None else (1, 1, 1)),
    "CameraRig": lambda a, b: ws.CameraRig(eye=a, fov=b if b is not None else 70),
    "RenderSettings": lambda a, b: RenderSettings(msaa=a, sphere_bands=b or 48),
    "parse_scene": lambda a, b: parse_scene(a),
    "make_plan": lambda a, b: ws.make_plan(a, b),
    "direction_to_texel": lambda a, b: ws.direction_to_texel(a, b),
    "face_directions": lambda a, b: ws.face_directions(a, b),
    # Added since: image skies, frame ranges, exports, the colour rule, scene settings.
    "Sky(image)": lambda a, b: ws.Sky(image=a, image_layout=b),
    "Sky(faces)": lambda a, b: ws.Sky(faces=a, tone_map=b),
    "render_frames": lambda a, b: ws.render_frames(a, size=b),
    "write_frames": lambda a, b: ws.write_frames(a, b),
    "export_sky": lambda a, b: _export_sky(a, b),
    "Scene(color)": lambda a, b: Scene(color=a),
    "Floor(lit)": lambda a, b: ws.Floor(lit=a),
    "Sphere(diffuse)": lambda a, b: Sphere(material="diffuse", albedo=a),
    "parse_scene(folder)": lambda a, b: parse_scene("", folder=a),
    "parse_settings": lambda a, b: _parse_settings(a),
}


def _export_sky(a, b):
    from wgpu_skybox.outputs.sky_export import export_sky

    return export_sky(a, b, scene=Scene(), settings="seed")


def _parse_settings(a):
    from wgpu_skybox.model.scene_file import parse_settings

    return parse_settings(a if not isinstance(a, str) else f"[settings]\nmsaa = {a!r}\n")


@pytest.mark.parametrize("name", ENTRY_POINTS)
@settings(max_examples=150, deadline=None)
@given(a=anything, b=anything)
def test_every_entry_point_returns_a_result_or_a_clear_error(name, a, b):
    try:
        result = ENTRY_POINTS[name](a, b)
    except (TypeError, ValueError) as exc:
        assert str(exc) and len(str(exc)) < 400  # a message, and a short one
        return
    if isinstance(result, np.ndarray) and result.dtype.kind == "f":
        assert np.all(np.isfinite(result))


@settings(
    max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(time=anything, size=anything, camera=st.one_of(st.none(), anything), material=anything)
def test_render_returns_an_image_or_a_clear_error(device, time, size, camera, material):
    try:
        image = render(time=time, size=size, camera=camera, material=material)
    except (TypeError, ValueError) as exc:
        assert str(exc) and len(str(exc)) < 400
        return
    assume(image is not None)
    assert image.dtype == np.uint8 and image.shape == (size[1], size[0], 4)


# -- threads ------------------------------------------------------------------------------

TIMES = [i * 0.37 for i in range(50)]


def _run_in_threads(work, count=4):
    results, errors = [None] * count, []

    def run(slot):
        try:
            results[slot] = work(slot)
        except BaseException as exc:  # noqa: BLE001 - reported below
            errors.append(exc)

    threads = [threading.Thread(target=run, args=(i,)) for i in range(count)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(timeout=300)
    assert not errors, errors
    return results


def test_the_module_render_is_safe_from_four_threads(device):
    expected = [render(time=t, size=(96, 64)) for t in TIMES]
    results = _run_in_threads(lambda slot: [render(time=t, size=(96, 64)) for t in TIMES])
    for images in results:
        for image, reference in zip(images, expected):
            np.testing.assert_array_equal(image, reference)


def test_one_offscreen_renderer_is_safe_from_four_threads(device):
    shared = OffscreenRenderer(device)
    sizes = [(96, 64), (64, 48)]
    expected = {(t, s): shared.render(t, s) for t in TIMES for s in sizes}

    def work(slot):
        size = sizes[slot % 2]
        return [(t, size, shared.render(t, size)) for t in TIMES]

    for images in _run_in_threads(work):
        for t, size, image in images:
            np.testing.assert_array_equal(image, expected[(t, size)])


# -- what cannot fit is refused before it is allocated ------------------------------------


def test_a_cube_map_larger_than_one_allocation_is_refused_before_the_bake(device):
    from wgpu_skybox.model.scene import SEED_SCENE

    scene = SEED_SCENE.with_sky(face_size=8192)
    with pytest.raises(MemoryBudgetError, match="sky cube map"):
        OffscreenRenderer(device, scene=scene, settings=RenderSettings(texel_format="rgba16float"))


def test_the_budget_refuses_many_large_probes(device, monkeypatch):
    spheres = tuple(
        Sphere(center=(i * 3.0, 1, 0), reflects="scene", probe_size=2048) for i in range(128)
    )
    with pytest.raises(MemoryBudgetError, match="budget"):
        OffscreenRenderer(device, scene=Scene(spheres=spheres))
    # The same scene at small probes fits; a tiny budget refuses even the seed.
    monkeypatch.setenv("WGPU_SKYBOX_MEMORY_BUDGET", "1")
    with pytest.raises(MemoryBudgetError, match="WGPU_SKYBOX_MEMORY_BUDGET"):
        OffscreenRenderer(device)
    monkeypatch.setenv("WGPU_SKYBOX_MEMORY_BUDGET", "lots")
    with pytest.raises(MemoryBudgetError, match="number of MiB"):
        OffscreenRenderer(device)


def test_a_frame_over_the_budget_is_refused_and_the_renderer_stays_usable(device):
    renderer = OffscreenRenderer(device, settings=RenderSettings(msaa=4))
    limit = device.limits["max-texture-dimension-2d"]
    with pytest.raises(MemoryBudgetError, match="frame"):
        renderer.render(0.0, (limit, limit))
    assert renderer.render(0.0, (16, 12)).shape == (12, 16, 4)


def test_geometry_is_capped_per_frame(device):
    spheres = tuple(Sphere(center=(i * 3.0, 1, 0)) for i in range(4096))
    settings_ = RenderSettings(sphere="mesh", sphere_bands=4096, sphere_segments=4096)
    with pytest.raises(MemoryBudgetError, match="triangles"):
        OffscreenRenderer(device, scene=Scene(spheres=spheres), settings=settings_)


def test_the_memory_estimate_adds_up_the_textures(device):
    from wgpu_skybox.plan.make import make_plan

    plan = make_plan()
    memory = plan.memory_bytes((640, 480))
    # The seed: a 256 rgba8 cube, the ray-cast sphere's 16-gon (16 corners, a fan of
    # 14 triangles); a 640x480 frame's depth, colour and 256-byte-aligned readback
    # rows (2560 bytes).
    polygon = 16 * 12 + 14 * 3 * 4
    assert memory["scene"] == 6 * 256 * 256 * 4 + polygon
    assert memory["frame"] == 640 * 480 * 4 * 2 + 2560 * 480
    assert plan.triangles_per_frame == 14 + 2 + 12
    # The seed's 48x64 mesh instead.
    mesh_plan = make_plan(settings=RenderSettings(sphere="mesh"))
    mesh = 49 * 65 * 12 + 2 * 48 * 64 * 3 * 4
    assert mesh_plan.memory_bytes((640, 480))["scene"] == 6 * 256 * 256 * 4 + mesh
    assert mesh_plan.triangles_per_frame == 2 * 48 * 64 + 2 + 12


# -- contradictions: two arguments that cannot both hold -----------------------------------

PHYSICAL = Scene(sky=ws.Sky(model="atmosphere"), spheres=(), floor=None)

CONTRADICTIONS = {
    "render: a sun for the physical sky": (
        lambda: render(scene=PHYSICAL, sun=(0, 1, 0), size=(8, 8)),
        ("sun (0, 1, 0)", 'model "atmosphere"'),
    ),
    "OffscreenRenderer: a sun for the physical sky": (
        lambda: OffscreenRenderer(ws.get_device(), PHYSICAL, sun=(0, 1, 0)),
        ("sun (0, 1, 0)", 'model "atmosphere"'),
    ),
    "Sky: a sun beside model atmosphere": (
        lambda: ws.Sky(model="atmosphere", sun=(0, 1, 0)),
        ("sun (0, 1, 0)", 'model "atmosphere"', "sun_elevation"),
    ),
    "Sky: the seed's sun given beside model atmosphere": (
        lambda: ws.Sky(model="atmosphere", sun=ws.SUN_DIRECTION),
        ("sun", 'model "atmosphere"'),
    ),
    "Sky: a sun that is not the atmosphere's": (
        lambda: ws.Sky(atmosphere=ws.Atmosphere(sun_elevation=5), sun=ws.Atmosphere().sun),
        ("sun", 'model "atmosphere"'),
    ),
    "render: a sun for a scene without a sky": (
        lambda: render(scene=Scene(sky=None), sun=(0, 1, 0), size=(8, 8)),
        ("sun=", "sky=None"),
    ),
    "OffscreenRenderer: a face size for a scene without a sky": (
        lambda: OffscreenRenderer(ws.get_device(), Scene(sky=None), face_size=64),
        ("face_size=", "sky=None"),
    ),
    "Sky: an atmosphere beside model procedural": (
        lambda: ws.Sky(model="procedural", atmosphere=ws.Atmosphere()),
        ('model "procedural"', "atmosphere"),
    ),
}


@pytest.mark.parametrize("call, words", CONTRADICTIONS.values(), ids=CONTRADICTIONS.keys())
def test_two_arguments_that_contradict_are_a_value_error_naming_both(device, call, words):
    with pytest.raises(ValueError) as raised:
        call()
    for word in words:
        assert word in str(raised.value), str(raised.value)


def test_the_suns_the_models_choose_are_no_contradiction():
    """Leaving the sun out (its default), or giving the atmosphere's own, is no conflict;
    nor is a sky rebuilt by ``replace``, which hands back the sun its model chose."""
    from dataclasses import replace

    atmosphere = ws.Atmosphere(sun_elevation=5.0, sun_azimuth=20.0)
    physical = ws.Sky(atmosphere=atmosphere)
    assert physical.model == "atmosphere" and physical.sun == atmosphere.sun
    assert ws.Sky(model="atmosphere", atmosphere=atmosphere, sun=atmosphere.sun) == physical
    assert ws.Sky(model="atmosphere", sun=list(ws.Atmosphere().sun)).sun == ws.Atmosphere().sun
    assert ws.Sky(model="atmosphere", sun=None) == ws.Sky(model="atmosphere")
    # replace() passes every field again: the old model's sun is not a sun asked for.
    moved = replace(physical, atmosphere=ws.Atmosphere(sun_elevation=60.0))
    assert moved.sun == ws.Atmosphere(sun_elevation=60.0).sun
    assert replace(ws.Sky(), model="atmosphere").sun == ws.Atmosphere().sun
    back = replace(physical, model="procedural", atmosphere=None, exposure=None, tone_map=None)
    assert back == ws.Sky()
    assert PHYSICAL.with_sky(face_size=64).sky.sun == ws.Atmosphere().sun
    assert ws.Sky().model == "procedural" and np.allclose(ws.Sky().sun, ws.SUN_DIRECTION)
    # A sun given to the procedural sky stays a given sun: moving to the atmosphere then
    # contradicts it.
    with pytest.raises(ValueError, match="sun"):
        replace(ws.Sky(sun=(0, 1, 0)), model="atmosphere")


def test_an_effect_that_is_not_a_name_is_a_type_error():
    with pytest.raises(
        TypeError, match=r"effects must be a list of names \(strings\), not \('mie', 5\)"
    ):
        ws.Atmosphere(effects=("mie", 5))
    with pytest.raises(TypeError, match="effects"):
        ws.Atmosphere(effects=[None])
    with pytest.raises(ValueError, match="unknown effect 'fog'"):  # a name, just not one of them
        ws.Atmosphere(effects=("mie", "fog"))


@pytest.mark.parametrize(
    "value, shown",
    [
        (np.zeros((3, 1)), "not an array of shape (3, 1): [0.0, 0.0, 0.0]"),
        (np.ones((1, 3)), "not an array of shape (1, 3): [1.0, 1.0, 1.0]"),
        (np.zeros(()), "not an array of shape (): [0.0]"),
        (np.zeros((500, 500)), "not an array of shape (500, 500): [0.0, 0.0, 0.0, 0.0, ...]"),
    ],
)
def test_an_array_of_the_wrong_shape_is_shown_as_given(value, shown):
    with pytest.raises(TypeError) as raised:
        ws.Atmosphere(rayleigh_scattering=value)
    message = str(raised.value)
    assert message == f"rayleigh_scattering must be 3 numbers, {shown}"
    assert "None" not in message and "\n" not in message
