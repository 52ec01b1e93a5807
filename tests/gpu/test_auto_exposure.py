"""exposure = "auto": the frame exposed by EV100 of the sky's mean luminance (the camera's
average metering), read on the GPU from the sky's irradiance harmonics
(shaders/tonemap.wgsl, skies/exposure.py, docs/formulas.md, section 15)."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from wgpu_skybox import OffscreenRenderer
from wgpu_skybox.model.atmosphere import Atmosphere
from wgpu_skybox.model.camera import Camera
from wgpu_skybox.model.scene import Floor, Scene, Sky, Sphere
from wgpu_skybox.skies import exposure as rule
from wgpu_skybox.skies.hdr_image import encode_radiance, read_radiance
from wgpu_skybox.skies.images import FACE_NAMES

from helpers import colour_reference

SHADERS = Path(__file__).resolve().parents[2] / "shaders"
# Looking along the horizon towards the sun's azimuth: the sky, the floor and a sphere.
CAMERA = Camera(eye=(0.0, 1.6, 5.0), target=(0.0, 1.4, 0.0), fov=70)
SIZE = (96, 64)


def _physical(elevation: float, exposure="auto", **scene) -> Scene:
    """The physical sky with its sun ahead of CAMERA, on a small cube (quick)."""
    atmosphere = Atmosphere(sun_elevation=elevation, sun_azimuth=0.0)
    return Scene(sky=Sky(atmosphere=atmosphere, face_size=64, exposure=exposure), **scene)


def _frame_and_harmonics(device, scene):
    renderer = OffscreenRenderer(device, scene=scene)
    image = renderer.render(size=SIZE, camera=CAMERA)[..., :3].astype(int)
    buffer = renderer.scene_renderer.resources.irradiance_buffer
    harmonics = np.frombuffer(device.queue.read_buffer(buffer), np.float32).reshape(11, 4)
    return image, harmonics


def test_the_shader_states_the_rule_s_constants():
    """tonemap.wgsl and skies/exposure.py hold one rule: the same constants."""
    text = (SHADERS / "tonemap.wgsl").read_text()

    def constant(name):
        return float(re.search(rf"const {name}: f32 = ([-0-9.e]+);", text)[1])

    assert constant("LUMINANCE_UNIT") == rule.LUMINANCE_UNIT == 128000.0
    assert constant("ISO") == rule.ISO == 100.0
    assert constant("REFLECTED_CALIBRATION") == rule.REFLECTED_CALIBRATION == 12.5
    mean = (SHADERS / "irradiance_sh.wgsl").read_text()
    factor = float(re.search(r"sky_light\[0\]\.rgb \* ([0-9.]+);", mean)[1])
    assert factor == pytest.approx(0.282095 / np.pi, rel=1e-8)
    assert constant("SATURATION_FACTOR") == rule.SATURATION_FACTOR == 1.2
    assert constant("EV100_MIN") == rule.EV100_MIN
    assert constant("EV100_MAX") == rule.EV100_MAX
    luma = re.search(r"const LUMA: vec3f = vec3f\(([^)]*)\);", text)[1]
    assert tuple(float(v) for v in luma.split(",")) == rule.LUMA


def test_the_rule_for_a_sky_of_mean_luminance_one_twentieth():
    """A sky whose mean radiance is 0.05 of the sun's irradiance (6,400 cd/m2, about the
    model's noon): EV100 = log2(6400 x 100 / 12.5) = 15.64, exposure = 128000 / (1.2 x
    2^15.64) = 12.5 / (120 x 0.05) = 2.08. The sun's own light, kept beside the
    harmonics, is not metered: a camera's average metering leaves out a disc that small."""
    harmonics = np.zeros((11, 4))
    harmonics[0, :3] = 0.05 * np.pi / 0.282095  # band 0 with its lobe factor pi
    harmonics[9, :3] = (0.0, 1.0, 0.0)
    harmonics[10, :3] = 1.0
    assert rule.ev100(harmonics) == pytest.approx(np.log2(6400 * 100 / 12.5))
    assert rule.auto_exposure(harmonics) == pytest.approx(12.5 / (120 * 0.05))
    harmonics[10, :3] = 1000.0  # a thousand suns beside it change nothing
    assert rule.auto_exposure(harmonics) == pytest.approx(12.5 / (120 * 0.05))
    # Clamped at both ends: no light at all, and a sky a thousand times brighter.
    harmonics[0, :3] = 0.0
    assert rule.ev100(harmonics) == rule.EV100_MIN
    harmonics[0, :3] = 50.0 * np.pi / 0.282095
    assert rule.ev100(harmonics) == rule.EV100_MAX


@pytest.mark.parametrize("elevation", [60.0, 10.0, -6.0])
def test_the_gpu_s_exposure_is_the_rule_of_the_harmonics_it_computed(device, elevation):
    """The frame under "auto" is the frame under the number the rule gives in float64
    from the harmonics read back from the GPU: the exposure the tone map used is it."""
    auto, harmonics = _frame_and_harmonics(device, _physical(elevation))
    expected = rule.auto_exposure(harmonics)
    fixed = OffscreenRenderer(device, scene=_physical(elevation, exposure=expected))
    frame = fixed.render(size=SIZE, camera=CAMERA)[..., :3].astype(int)
    assert np.abs(auto - frame).max() <= 1
    # ... and not the frame of a neighbouring exposure (2 % off): the test can tell.
    off = OffscreenRenderer(device, scene=_physical(elevation, exposure=expected * 1.02))
    assert np.abs(auto - off.render(size=SIZE, camera=CAMERA)[..., :3].astype(int)).max() > 1


def _uniform_sky(folder, value):
    folder.mkdir()
    for name in FACE_NAMES:
        (folder / f"{name}.hdr").write_bytes(encode_radiance(np.full((16, 16, 3), value)))
    return folder


@pytest.mark.parametrize("level", [1e-3, 1e-7])
def test_a_uniform_sky_is_exposed_by_its_luminance(device, tmp_path, level):
    """A sky of radiance L on every side has the mean luminance Y(L): the frame is ACES
    of L x 128000 / (1.2 x 2^EV100), EV100 = log2(Y(L) 128000 x 100 / 12.5) (a sky of
    1e-7 below the range: clamped at EV100_MIN)."""
    value = np.array([3.0, 1.5, 0.25]) * level
    faces = _uniform_sky(tmp_path / "sky", value)
    stored = read_radiance((faces / "px.hdr").read_bytes())[0, 0].astype(np.float16)
    # Undithered: the frame is held to the formula (test_dither.py holds the dither).
    scene = Scene(sky=Sky(faces=faces, exposure="auto"), spheres=(), floor=None, dither=False)
    image, harmonics = _frame_and_harmonics(device, scene)
    luminance = float(np.dot(stored.astype(np.float64), rule.LUMA)) * 128000
    ev = np.clip(np.log2(luminance * 100 / 12.5), rule.EV100_MIN, rule.EV100_MAX)
    exposure = 128000 / (1.2 * 2.0**ev)
    # The projection of a uniform cube gives L back within its texel sums' rounding.
    assert rule.auto_exposure(harmonics) == pytest.approx(exposure, rel=2e-3)
    mapped = colour_reference.tone_map("aces", stored, exposure)
    expected = 255.0 * colour_reference.srgb_encode(mapped)
    assert np.abs(image - expected).max() <= 1.0
    assert (ev == rule.EV100_MIN) == (level == 1e-7)


def test_civil_twilight_shows_and_nautical_twilight_is_dark_blue_not_black(device):
    """The issue's figures: at -6 degrees a fixed exposure left a largest value of 14
    levels; under "auto" the frame's mean is at least 20. At -12 every pixel was 0: now
    the sky is dark, not black (a mean above 3 levels), and blue before red."""
    scene = {"spheres": (Sphere(),), "floor": Floor()}
    civil, _ = _frame_and_harmonics(device, _physical(-6.0, **scene))
    assert civil.mean() >= 20
    nautical, _ = _frame_and_harmonics(device, _physical(-12.0, **scene))
    assert nautical.mean() > 3
    sky = nautical[: SIZE[1] // 2]  # above the horizon
    assert sky[..., 2].mean() > sky[..., 0].mean()
    # A fixed exposure is the number: 10 leaves -12 black, as it did.
    black, _ = _frame_and_harmonics(device, _physical(-12.0, exposure=10, **scene))
    assert black.max() == 0


def test_a_moved_sun_is_exposed_anew_on_the_gpu(device):
    """move_sun runs the irradiance steps again (they read the cube the sun changes);
    the tone map reads their output, so the frame at the new sun is the frame a new
    renderer draws there."""
    renderer = OffscreenRenderer(device, scene=_physical(30.0))
    renderer.render(size=SIZE, camera=CAMERA)
    renderer.scene_renderer.move_sun(-6.0, 0.0)
    moved = renderer.render(size=SIZE, camera=CAMERA)
    fresh = OffscreenRenderer(device, scene=_physical(-6.0)).render(size=SIZE, camera=CAMERA)
    assert np.array_equal(moved, fresh)
    assert moved[..., :3].mean() >= 20  # not the noon exposure left on a dusk sky
