"""Camera maths: the [0, 1] projection, the look-at basis, the orbit."""

import math

import numpy as np
import pytest

from wgpu_skybox import Camera, look_at, perspective

# In `make test-quick` (the representative subset), as well as in `make test`.
pytestmark = pytest.mark.quick


@pytest.mark.parametrize("near,far", [(0.1, 50.0), (1e-4, 1e6), (2.0, 3.0)])
def test_projection_maps_near_to_0_and_far_to_1(near, far):
    p = perspective(70.0, 4 / 3, near, far)
    for z, depth in ((-near, 0.0), (-far, 1.0)):
        clip = p @ np.array([0.0, 0.0, z, 1.0])
        assert clip[3] == pytest.approx(-z)
        assert clip[2] / clip[3] == pytest.approx(depth, abs=1e-9)


def test_projection_field_of_view_and_aspect():
    p = perspective(90.0, 2.0, 0.1, 10.0)
    top = p @ np.array([0.0, 1.0, -1.0, 1.0])  # 45 degrees up
    right = p @ np.array([2.0, 0.0, -1.0, 1.0])  # the right edge at aspect 2
    assert top[1] / top[3] == pytest.approx(1.0)
    assert right[0] / right[3] == pytest.approx(1.0)


def test_look_at_is_right_handed_and_puts_the_target_ahead():
    eye, target = np.array([4.5, 2.2, 0.0]), np.array([0.0, 0.9, 0.0])
    view = look_at(eye, target)
    rotation = view[:3, :3]
    np.testing.assert_allclose(rotation @ rotation.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(rotation) == pytest.approx(1.0)
    np.testing.assert_allclose(view @ np.append(eye, 1.0), [0, 0, 0, 1], atol=1e-12)
    ahead = view @ np.append(target, 1.0)
    assert ahead[2] == pytest.approx(-np.linalg.norm(target - eye))
    assert abs(ahead[0]) < 1e-12 and abs(ahead[1]) < 1e-12


def test_orbit_follows_the_seed():
    for t in (0.0, 1.0, 7.3):
        a = 0.4 * t
        cam = Camera.orbit(t)
        expected = (4.5 * math.cos(a), 2.2 + 0.6 * math.sin(2 * a), 4.5 * math.sin(a))
        np.testing.assert_allclose(cam.eye, expected, atol=1e-12)
        assert cam.target == (0.0, 0.9, 0.0) and cam.fov == 70.0


def test_sky_view_is_the_rotation_only_view():
    cam = Camera(eye=(3.0, 2.0, 1.0), target=(0.0, 0.9, 0.0))
    np.testing.assert_allclose(cam.sky_view()[:3, :3], cam.view()[:3, :3], atol=1e-12)
    np.testing.assert_allclose(cam.sky_view()[:3, 3], 0.0, atol=1e-12)


@pytest.mark.parametrize(
    "settings",
    [
        {"eye": (0, 0.9, 0)},  # eye at the target
        {"fov": 0.0},
        {"fov": 180.0},
        {"near": 0.0},
        {"near": 5.0, "far": 5.0},
        {"eye": (float("nan"), 0, 0)},
        {"target": (0, float("inf"), 0)},
    ],
)
def test_bad_camera_settings_raise_value_error(settings):
    with pytest.raises(ValueError):
        Camera(**settings)
