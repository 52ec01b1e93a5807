"""The face table: centres, corners, and inversion by major axis."""

import numpy as np
import pytest

from wgpu_skybox import direction_to_texel, face_directions
from wgpu_skybox.skies.cube_faces import texel_direction

from helpers import reference as ref

# In `make test-quick` (the representative subset), as well as in `make test`.
pytestmark = pytest.mark.quick

AXES = [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)]


@pytest.mark.parametrize("face", range(6))
def test_face_centre_points_along_its_axis(face):
    d = face_directions(face, 2)
    centre = d.reshape(-1, 3).sum(axis=0)
    np.testing.assert_allclose(centre / np.linalg.norm(centre), AXES[face], atol=1e-12)


@pytest.mark.parametrize("face", range(6))
def test_face_matches_the_spec_table_everywhere(face):
    n = 7
    d = face_directions(face, n)
    for y in range(n):
        for x in range(n):
            np.testing.assert_allclose(d[y, x], ref.face_direction(face, x, y, n), atol=1e-14)


# The corner texel (x, y) = (0, 0) of each face, in the limit of a fine face, points
# at this cube corner (straight from the table with s = t = -1).
TOP_LEFT_CORNERS = [(1, 1, 1), (-1, 1, -1), (-1, 1, -1), (-1, -1, 1), (-1, 1, 1), (1, 1, -1)]


@pytest.mark.parametrize("face", range(6))
def test_top_left_texel_points_at_the_expected_corner(face):
    d = texel_direction(face, 0, 0, 4096)  # one texel of a fine face, computed directly
    corner = np.array(TOP_LEFT_CORNERS[face]) / np.sqrt(3)
    assert np.dot(d, corner) > 0.99999
    np.testing.assert_allclose(texel_direction(face, 3, 5, 8), face_directions(face, 8)[5, 3])


def test_the_bake_shaders_face_table_is_the_python_table(device):
    from wgpu_skybox.checks.face_table import wgsl_face_directions
    from wgpu_skybox.skies.cube_faces import FACE_AXES

    rng = np.random.default_rng(9)
    faces = np.repeat(np.arange(6), 200)
    s, t = rng.uniform(-1, 1, (2, faces.size))
    expected = (
        FACE_AXES[faces, 0] + s[:, None] * FACE_AXES[faces, 1] + t[:, None] * FACE_AXES[faces, 2]
    )
    np.testing.assert_allclose(wgsl_face_directions(device, faces, s, t), expected, atol=1e-6)


@pytest.mark.parametrize("n", [1, 2, 3, 16, 255])
def test_major_axis_inversion_gives_every_texel_back(n):
    for face in range(6):
        d = face_directions(face, n)
        f, x, y = direction_to_texel(d, n)
        assert np.all(f == face)
        assert np.array_equal(x, np.broadcast_to(np.arange(n)[None, :], (n, n)))
        assert np.array_equal(y, np.broadcast_to(np.arange(n)[:, None], (n, n)))


def test_random_directions_round_trip_through_their_texel():
    rng = np.random.default_rng(7)
    n = 64
    d = rng.normal(size=(5000, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    f, x, y = direction_to_texel(d, n)
    # The texel's own centre direction must be within half a texel's diagonal.
    centres = np.array([ref.face_direction(*args, n) for args in zip(f, x, y)])
    assert np.all(np.sum(centres * d, axis=1) > np.cos(2.0 / n))
    # And the face is the major axis of d.
    major = np.argmax(np.abs(d), axis=1)
    assert np.array_equal(f // 2, major)
