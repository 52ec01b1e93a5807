"""ws.sky_cube: the sky handed to other renderers, in three.js's and pygfx's cube
orientation (outputs/sky_cube.py), checked against the sky's own formula texel by texel,
and drawn by pygfx as a background against our frame."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

import wgpu_skybox as ws
from wgpu_skybox.model.settings import resolve_settings
from wgpu_skybox.skies.colour import srgb_to_linear
from wgpu_skybox.skies.cube_faces import cube_directions
from wgpu_skybox.skies.procedural import SUN_DISC_COS

from helpers import REPO

SIZE = 32


def test_each_texel_holds_the_sky_seen_along_its_direction_in_three_js_s_world(device):
    """A cube texture is sampled at its texel's direction c by the cube map convention
    (left-handed); three.js and pygfx sample it at their world direction with x negated,
    so texel c must hold the sky along (-c.x, c.y, c.z): the seed's formula (ws.sky,
    numpy) there, decoded to linear light, within the 8-bit bake's half level; but
    within a texel (2.8 degrees at 32 texels a face) of the sun's disc edge, where the
    bake's sample and the formula's may fall either side."""
    cube = ws.sky_cube(size=SIZE)
    assert cube.shape == (6, SIZE, SIZE, 4) and cube.dtype == np.float32
    assert np.all(cube[..., 3] == 1.0)
    world = cube_directions(SIZE) * np.array([-1.0, 1.0, 1.0])
    shape = cube[..., :3].shape
    expected = srgb_to_linear(np.clip(ws.sky(world.reshape(-1, 3)), 0, 1)).reshape(shape)
    from_sun = np.degrees(np.arccos(np.clip(world @ ws.SUN_DIRECTION, -1.0, 1.0)))
    edge = np.abs(from_sun - np.degrees(np.arccos(SUN_DISC_COS))) < 90.0 / SIZE
    # Half an 8-bit level of the display value, in linear light at its steepest (x 1.0 at 1).
    step = 0.5 / 255 * 2.4 / 1.055 * 1.0001
    assert np.abs(cube[..., :3] - expected).max(axis=-1)[~edge].max() <= step
    assert edge.sum() < 0.01 * edge.size
    # Not mirror-symmetric: the same test of the cube as our renderer samples it fails.
    ours = srgb_to_linear(np.clip(ws.sky(cube_directions(SIZE).reshape(-1, 3)), 0, 1))
    assert np.abs(cube[..., :3] - ours.reshape(cube[..., :3].shape)).max() > 0.05


def test_srgb_encoding_is_the_curve_extended_above_one(device):
    linear = ws.sky_cube(size=8, encoding="linear", exposure=4.0)[..., :3]
    encoded = ws.sky_cube(size=8, encoding="srgb", exposure=4.0)[..., :3]
    assert linear.max() > 1.0  # exposed past white: the encoding must keep it
    decoded = np.where(
        encoded <= 0.04045, encoded / 12.92, ((encoded.astype(np.float64) + 0.055) / 1.055) ** 2.4
    )
    np.testing.assert_allclose(decoded, linear, rtol=1e-5, atol=1e-7)
    with pytest.raises(ValueError, match="encoding"):
        ws.sky_cube(size=8, encoding="gamma")
    with pytest.raises(TypeError):
        ws.sky_cube(scene="sunrise")
    with pytest.raises(ValueError, match="no sky"):
        ws.sky_cube(ws.Scene(sky=None))


def _pygfx_background(cube: np.ndarray, camera: ws.Camera, size) -> np.ndarray:
    """pygfx drawing ``cube`` (encoded: pygfx decodes a background's texels itself) as
    the background, seen from ``camera``, at pixel scale 1 and no post antialiasing."""
    import pygfx as gfx  # the test extra's (pyproject.toml)
    from rendercanvas.offscreen import RenderCanvas

    n = cube.shape[1]
    texture = gfx.Texture(cube, dim=2, size=(n, n, 6))
    world = gfx.Scene()
    world.add(gfx.Background(None, gfx.BackgroundSkyboxMaterial(map=texture)))
    canvas = RenderCanvas(size=size, pixel_ratio=1)
    renderer = gfx.renderers.WgpuRenderer(canvas, pixel_scale=1, ppaa="none")
    aspect = size[0] / size[1]
    # pygfx's fov spans the mean of the width and height; ours is vertical.
    fov = 2 * math.degrees(math.atan(math.tan(math.radians(camera.fov / 2)) * (1 + aspect) / 2))
    view = gfx.PerspectiveCamera(fov, aspect)
    view.local.position = camera.eye
    view.look_at(camera.target)
    canvas.request_draw(lambda: renderer.render(world, view))
    return np.asarray(canvas.draw())[..., :3]


SUNRISE = ws.load_scene(REPO / "docs" / "scenes" / "sunrise.toml")
# The sky alone, mapped "linear" (clamped, as pygfx's output clamps) at a fixed exposure,
# undithered; its sun baked into the cube, which is what pygfx gets.
SKY_ONLY = replace(SUNRISE, spheres=(), floor=None).with_(
    {"sky.tone_map": "linear", "sky.exposure": 8.0, "output.dither": False}
)


@pytest.mark.parametrize(
    "target",
    [(1.5, 1.6, 0.0), (-3.0, 1.0, 0.5), (0.0, 1.2, -3.0), (0.3, 5.0, 3.9)],
    ids=["towards-the-sun", "away", "along-minus-z", "up"],
)
def test_pygfx_draws_the_physical_sky_as_we_do(device, target):
    """The sunrise sky (its disc baked in both) as pygfx's background and as our frame:
    the same to a level or two (bilinear filtering of one cube, rounded twice), but
    where the sky steps within a pixel (the sun's disc, the horizon), whose edge pixels
    move with the two renderers' view directions (pygfx unprojects each pixel): there
    no more than the frame's own range over the pixel's neighbours. A mirrored or turned
    face would break both bounds."""
    size = (160, 90)
    camera = ws.Camera(eye=(0.0, 1.2, 4.0), target=target, fov=60.0)
    settings = replace(resolve_settings(None, SKY_ONLY), sun_disc="baked")
    ours = np.asarray(ws.render(scene=SKY_ONLY, settings=settings, camera=camera, size=size))
    cube = ws.sky_cube(SKY_ONLY, exposure=8.0, with_sun=True, encoding="srgb")
    theirs = _pygfx_background(cube, camera, size)
    ours = ours[..., :3].astype(int)
    difference = np.abs(ours - theirs).max(axis=-1)
    assert difference.mean() < 0.5, difference.mean()
    padded = np.pad(ours, ((1, 1), (1, 1), (0, 0)), mode="edge")
    h, w = difference.shape
    around = np.stack([padded[y : y + h, x : x + w] for y in range(3) for x in range(3)])
    local_range = (around.max(axis=0) - around.min(axis=0)).max(axis=-1)
    assert np.all(difference <= local_range + 2), (difference - local_range).max()


def test_the_pygfx_example_runs_as_written(device, tmp_path):
    """docs/examples/pygfx_sky.py, run from the repository's folder: pygfx's frame of the
    sunrise sky, its sun (baked in) the brightest there is, a gold sphere left of it."""
    import subprocess
    import sys

    from helpers.images import read_png

    out = tmp_path / "pygfx-sky.png"
    result = subprocess.run(
        [sys.executable, "docs/examples/pygfx_sky.py", str(out)],
        capture_output=True,
        text=True,
        cwd=REPO,
        timeout=300,
    )
    assert result.returncode == 0, result.stderr
    frame = read_png(out)
    assert frame.shape[:2] == (360, 640)
    y, x = np.unravel_index(np.argmax(frame[..., :3].astype(int).sum(-1)), frame.shape[:2])
    assert frame[y, x, :3].min() >= 240 and x > 300  # the sun, right of the sphere
    gold = frame[200, 200, :3].astype(int)
    assert gold[0] > gold[2] + 40  # the sphere reflects the sky in gold
