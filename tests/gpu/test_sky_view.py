"""The sky in motion: the sky-view LUT held to the exact march it stands in for, the plan's
choice between them, and a sun that follows its path with the frame's time.

The LUT's coordinates and the sun path's formula are in docs/formulas.md, "The sky-view
LUT" and "A sun path".
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

import wgpu_skybox as ws
from wgpu_skybox.model.atmosphere import Atmosphere, sky_view_height, sun_on_path
from wgpu_skybox.model.scene import Scene, Sky
from wgpu_skybox.model.scene_file import SceneFileError, parse_scene
from wgpu_skybox.model.settings import RenderSettings
from wgpu_skybox.outputs.sky_export import export_plan, sky_layers
from wgpu_skybox.plan.make import make_plan
from wgpu_skybox.skies.cube_faces import cube_directions

from helpers import REPO

FACE = 64
EXACT = RenderSettings(texel_format="rgba32float", sky_march="exact")
LUT = replace(EXACT, sky_march="lut")


def _sky_scene(**keys) -> Scene:
    return Scene(sky=Sky(atmosphere=Atmosphere(**keys), face_size=FACE), spheres=(), floor=None)


def _relative_rms(made, exact, weights) -> float:
    w = weights[..., None]
    return float(np.sqrt((w * (made - exact) ** 2).sum() / (w * exact**2).sum()))


def _texel_solid_angles(n: int) -> np.ndarray:
    s = (np.arange(n) + 0.5) / n * 2 - 1
    ss, tt = np.meshgrid(s, s)
    return np.broadcast_to((1 + ss**2 + tt**2) ** -1.5, (6, n, n))


@pytest.mark.parametrize("elevation", [60.0, 10.0, 2.0, 0.0, -2.0, -6.0])
@pytest.mark.parametrize("altitude", [200.0, 8000.0])
def test_the_sky_view_lut_is_within_1_percent_of_the_exact_march_above_the_horizon(
    device, elevation, altitude
):
    """Relative RMS over the sphere of directions above the horizon, each texel weighed
    by its solid angle, at the sun elevations of a day's end (the issue's bound: 1 %).
    The same steps along each ray both ways: what is left is the LUT's interpolation."""
    scene = _sky_scene(sun_elevation=elevation, sun_azimuth=30.0, altitude=altitude)
    steps = replace(LUT, sky_view_steps=EXACT.atmosphere_steps)
    exact = sky_layers(scene, EXACT, device).astype(np.float64)
    made = sky_layers(scene, steps, device).astype(np.float64)
    above = cube_directions(FACE)[..., 1] > 0.0
    weights = _texel_solid_angles(FACE) * above
    assert _relative_rms(made, exact, weights) < 0.01


def test_the_lut_keeps_the_horizon_where_a_linear_one_blurs_it(device):
    """At the horizon the sky meets the ground: the LUT's rows crowd towards it from both
    sides, and no lookup blends the two. The texels of the ring just below the horizon
    (the ground, darker than the sky above) stay within 5 % of the exact march's."""
    scene = _sky_scene(sun_elevation=10.0, altitude=200.0)
    exact = sky_layers(scene, EXACT, device).astype(np.float64)
    made = sky_layers(scene, LUT, device).astype(np.float64)
    y = cube_directions(FACE)[..., 1]
    ring = (y < -0.009) & (y > -0.05)  # below the horizon's -0.0079 at 200 m
    assert ring.sum() > 100
    error = np.abs(made[ring] - exact[ring]).sum(-1) / exact[ring].sum(-1)
    assert np.median(error) < 0.05


def test_the_sky_view_lut_is_an_even_number_of_rows_half_its_width():
    for width, height in ((256, 128), (192, 96), (6, 2), (4, 2)):
        assert sky_view_height(width) == height
    lut = make_plan(_sky_scene(), replace(LUT, sky_view_size=192)).cubemap.atmosphere.passes
    assert next(p.size for p in lut if p.name == "sky-view LUT") == (192, 96)


# -- the plan's choice -----------------------------------------------------------------------


def _march(scene, settings=None, **options) -> str:
    return make_plan(scene, settings, **options).cubemap.atmosphere.march


def test_the_plan_takes_the_lut_where_the_sun_moves_and_the_exact_march_elsewhere():
    still = _sky_scene(sun_elevation=5.0)
    moving = _sky_scene(sun_elevation=5.0, sun_path_to=(20.0, 40.0), sun_path_seconds=10.0)
    assert _march(still) == "exact"
    assert _march(still, moving_sun=True) == "lut"
    assert _march(moving) == "lut"
    assert _march(moving, RenderSettings(sky_march="exact")) == "exact"
    assert _march(still, RenderSettings(sky_march="lut")) == "lut"
    # A disc baked into the cube is the exact march's: auto keeps it, lut is refused.
    assert _march(still, RenderSettings(sun_disc="baked"), moving_sun=True) == "exact"
    with pytest.raises(ValueError, match="sun_disc"):
        make_plan(still, RenderSettings(sky_march="lut", sun_disc="baked"))
    # An export is of one sun: marched exactly, on a path or not, unless asked.
    assert export_plan(moving, None).cubemap.atmosphere.march == "exact"
    assert export_plan(moving, RenderSettings(sky_march="lut")).cubemap.atmosphere.march == "lut"
    text = make_plan(moving).describe()
    assert "sky-view LUT marched" in text and "over 10 s" in text
    assert "every cube texel's ray marched (exact" in make_plan(still).describe()


def test_a_moved_sun_runs_the_lut_and_the_fill_again_and_nothing_else_of_the_atmosphere():
    plan = make_plan(_sky_scene(sun_elevation=5.0), moving_sun=True)
    again = {p.name for p in plan.cubemap.atmosphere.passes if p.sun}
    assert again == {"sky-view LUT", "sky fill"}


# -- a sun path ------------------------------------------------------------------------------


def test_a_sun_path_is_linear_in_each_angle_and_held_at_its_ends():
    path = ((-4.0, 10.0), (20.0, 40.0), 8.0)
    assert sun_on_path(path, 0.0) == (-4.0, 10.0)
    assert sun_on_path(path, 2.0) == (2.0, 17.5)
    assert sun_on_path(path, 8.0) == (20.0, 40.0)
    assert sun_on_path(path, -1.0) == (-4.0, 10.0) and sun_on_path(path, 99.0) == (20.0, 40.0)


def test_a_sun_path_keeps_its_start_when_the_sun_is_moved():
    model = Atmosphere(sun_elevation=-4.0, sun_path_to=(20.0, 40.0), sun_path_seconds=8.0)
    moved = replace(model, sun_elevation=12.0)
    assert moved.sun_path == model.sun_path == ((-4.0, 0.0), (20.0, 40.0), 8.0)


@pytest.mark.parametrize(
    "keys, message",
    [
        ({"sun_path_seconds": 5.0}, "sun_path_seconds needs sun_path_to"),
        ({"sun_path_from": (1.0, 2.0)}, "sun_path_from needs sun_path_to"),
        ({"sun_path_to": (20.0, 0.0)}, "sun_path_seconds"),
        ({"sun_path_to": (95.0, 0.0), "sun_path_seconds": 5.0}, "elevation"),
        ({"sun_path_to": (20.0, 0.0), "sun_path_seconds": -1.0}, "sun_path_seconds"),
        ({"sun_path_to": (20.0,), "sun_path_seconds": 5.0}, "sun_path_to"),
        ({"sun_path_to": (20.0, float("nan")), "sun_path_seconds": 5.0}, "sun_path_to"),
    ],
)
def test_a_bad_sun_path_is_refused_by_name(keys, message):
    with pytest.raises((ValueError, TypeError), match=message):
        Atmosphere(**keys)


def test_the_scene_file_s_sun_path_keys():
    text = """[sky]\nmodel = "atmosphere"\nsun_elevation = -2\nsun_path_to = [30, 45]
sun_path_seconds = 12\n"""
    model = parse_scene(text).sky.atmosphere
    assert model.sun_path == ((-2.0, 0.0), (30.0, 45.0), 12.0)
    with pytest.raises(SceneFileError, match="sun_path_to"):
        parse_scene(text.replace("[30, 45]", "[30]"))


def test_each_frame_draws_the_sun_where_its_path_has_it_at_that_time(device):
    """A frame at time t is the frame of the same scene with its sun put at the path's
    point for t, byte for byte, whatever the order the times come in."""
    path = {"sun_path_to": (25.0, 60.0), "sun_path_seconds": 4.0}
    base = Scene(sky=Sky(atmosphere=Atmosphere(sun_elevation=-3.0, **path), face_size=FACE))
    renderer = ws.OffscreenRenderer(device, scene=base)
    assert "sun" in renderer.plan.per_frame and not renderer.plan.static
    for time in (3.0, 1.0, 2.5):
        frame = renderer.render(time, size=(96, 72))
        elevation, azimuth = sun_on_path(base.sky.atmosphere.sun_path, time)
        still = base.with_sky(atmosphere=Atmosphere(sun_elevation=elevation, sun_azimuth=azimuth))
        settings = replace(renderer.settings, sky_march="lut")
        expected = ws.OffscreenRenderer(device, scene=still, settings=settings)
        np.testing.assert_array_equal(frame, expected.render(time, size=(96, 72)))


def _irradiance_basis(n: np.ndarray) -> np.ndarray:
    """shaders/irradiance.wgsl's nine real basis functions at unit normals (..., 3)."""
    x, y, z = n[..., 0], n[..., 1], n[..., 2]
    return np.stack(
        [
            np.full_like(x, 0.282095),
            0.488603 * y,
            0.488603 * z,
            0.488603 * x,
            1.092548 * x * y,
            1.092548 * y * z,
            0.315392 * (3 * z * z - 1),
            1.092548 * x * z,
            0.546274 * (x * x - y * y),
        ],
        -1,
    )


@pytest.mark.parametrize("elevation", [60.0, 2.0, -6.0])
def test_a_moving_sun_s_irradiance_from_the_32_texel_level_is_level_0_s(device, elevation):
    """Where the sun moves, the irradiance is projected from the radiance chain's 32 x 32
    level (1/64 of face 256's texels): order-2 harmonics do not see the texels' size.
    E(n) over 2,000 normals stays within 0.3 % of the brightest of the projection from
    level 0 (measured: 0.04-0.19 %)."""
    from wgpu_skybox.gpu.sky_cube import SkyCube
    from wgpu_skybox.model.atmosphere import parameter_block
    from wgpu_skybox.plan.compute import sky_build

    scene = ws.load_scene(REPO / "docs" / "scenes" / "sunrise.toml")
    scene = scene.with_({"sky.sun_elevation": elevation})
    moving = make_plan(scene, moving_sun=True).cubemap
    assert moving.irradiance_level == 3  # face 256: 256 / 2^3 = 32
    assert "from the radiance chain's 32x32 level" in make_plan(scene, moving_sun=True).describe()
    assert make_plan(scene).cubemap.irradiance_level == 0
    normals = np.random.default_rng(1).normal(size=(2000, 3))
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    irradiance = []
    for cube in (moving, replace(moving, irradiance_level=0)):
        words = tuple(float(v) for v in parameter_block(cube.atmosphere.model))
        cube = replace(cube, build=sky_build(cube, cube.atmosphere, words))
        buffer = SkyCube(device, cube).builder.resources["irradiance"]
        harmonics = np.frombuffer(device.queue.read_buffer(buffer), np.float32).reshape(11, 4)
        irradiance.append(_irradiance_basis(normals) @ harmonics[:9, :3].astype(np.float64))
    coarse, fine = irradiance
    assert np.max(np.abs(coarse - fine) / np.abs(fine).max(axis=0)) < 0.003


def test_the_sun_s_angles_set_as_a_file_sets_them_move_a_path_s_start():
    """scene.with_ and --sun-elevation set the angles as the file does (the path starts
    there); a frame moving the sun along its path keeps the start (dataclasses.replace)."""
    text = """[sky]\nmodel = "atmosphere"\nsun_elevation = -2\nsun_path_to = [30, 45]
sun_path_seconds = 12\n"""
    scene = parse_scene(text)
    assert scene.with_({"sky.sun_elevation": 5}).sky.atmosphere.sun_path[0] == (5.0, 0.0)
    moved = replace(scene.sky.atmosphere, sun_elevation=5.0)
    assert moved.sun_path[0] == (-2.0, 0.0)
