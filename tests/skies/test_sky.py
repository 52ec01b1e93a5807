"""The sky function and the CPU bake, against docs/formulas.md."""

import math

import numpy as np
import pytest

from wgpu_skybox import SUN_DIRECTION, bake_faces, sky
from wgpu_skybox.skies.bake import quantize

from helpers import reference as ref

# In `make test-quick` (the representative subset), as well as in `make test`.
pytestmark = pytest.mark.quick


def test_straight_down_is_the_ground_colour():
    np.testing.assert_allclose(sky(np.array([0.0, -1.0, 0.0])), ref.GROUND, atol=1e-12)


def test_straight_up_is_the_zenith_plus_a_faint_glow():
    s = ref.SUN[1]
    expected = [z + g * 0.9 * s**32 for z, g in zip(ref.ZENITH, (1.0, 0.85, 0.65))]
    np.testing.assert_allclose(sky(np.array([0.0, 1.0, 0.0])), expected, atol=1e-12)


def test_horizon_away_from_the_sun_is_the_gradient_midpoint():
    expected = [(h + z) / 2 for h, z in zip(ref.HORIZON, ref.ZENITH)]
    np.testing.assert_allclose(sky(np.array([-1.0, 0.0, 0.0])), expected, atol=1e-12)


def test_the_sun_disc_and_its_edge():
    np.testing.assert_allclose(sky(SUN_DIRECTION), (1.0, 0.95, 0.85))
    # Just outside the disc (cos = 0.997) the glow is strong but it is not the disc.
    axis = np.cross(SUN_DIRECTION, [0.0, 1.0, 0.0])
    axis /= np.linalg.norm(axis)
    angle = math.acos(0.997)
    outside = SUN_DIRECTION * math.cos(angle) + np.cross(axis, SUN_DIRECTION) * math.sin(angle)
    np.testing.assert_allclose(sky(outside), ref.sky(tuple(outside)), atol=1e-12)
    assert not np.allclose(sky(outside), (1.0, 0.95, 0.85))


def test_random_directions_match_the_scalar_reference():
    rng = np.random.default_rng(1)
    d = rng.normal(size=(2000, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    expected = np.array([ref.sky(tuple(v)) for v in d])
    np.testing.assert_allclose(sky(d), expected, atol=1e-12)
    # float32 input (the bake's path) stays within float32 rounding.
    np.testing.assert_allclose(sky(d.astype(np.float32)), expected, atol=2e-6)


def test_a_moved_sun_moves_the_disc():
    sun = np.array([0.0, 0.0, -1.0])
    np.testing.assert_allclose(sky(sun, sun=sun), (1.0, 0.95, 0.85))
    assert sky(SUN_DIRECTION, sun=sun)[2] < 0.9


@pytest.mark.parametrize("size", [1, 2, 5, 16])
def test_bake_is_floor_255_sky_at_every_texel_centre(size):
    texels = bake_faces(size)
    assert texels.shape == (6, size, size, 4) and texels.dtype == np.uint8
    assert np.all(texels[..., 3] == 255)
    for face in range(6):
        for y in range(size):
            for x in range(size):
                colour = ref.sky(ref.face_direction(face, x, y, size))
                expected = [math.floor(255 * c) for c in colour]
                # float32 evaluation may fall one level below exactly at a boundary.
                got = texels[face, y, x, :3].astype(int)
                assert np.all((expected - got >= 0) & (expected - got <= 1)), (face, x, y)


def test_quantize_truncates_or_rounds():
    c = np.array([0.0, 0.5, 0.999, 1.0, 1.5, -0.2])
    assert quantize(c, "truncate").tolist() == [0, 127, 254, 255, 255, 0]
    assert quantize(c, "round").tolist() == [0, 128, 255, 255, 255, 0]
    with pytest.raises(ValueError):
        bake_faces(4, quantize_mode="nearest")  # checked where it enters, once
