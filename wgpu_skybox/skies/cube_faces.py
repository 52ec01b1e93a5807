"""The cube-map face table: texel (face, x, y) <-> direction (docs/formulas.md, section 2).

Face order is the array-layer order +X, -X, +Y, -Y, +Z, -Z. Within a face, x runs
to the right and y downwards, row 0 first in memory. This is the major-axis table
that Vulkan, D3D, GL and WebGPU sample cube textures with.

``FACE_AXES`` is the one statement of the table; everything else is derived from it:
the directions of texels, the inverse (direction to texel), the matrices the bake
multiplies by, and the camera bases of a probe's six face renders.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ..runtime.arguments import check_directions, check_integer

# Per face: (major axis, d(direction)/ds, d(direction)/dt); direction = major + s S + t T.
FACE_AXES = np.array(
    [
        [(1, 0, 0), (0, 0, -1), (0, -1, 0)],  # +X: ( 1, -t, -s)
        [(-1, 0, 0), (0, 0, 1), (0, -1, 0)],  # -X: (-1, -t,  s)
        [(0, 1, 0), (1, 0, 0), (0, 0, 1)],  # +Y: ( s,  1,  t)
        [(0, -1, 0), (1, 0, 0), (0, 0, -1)],  # -Y: ( s, -1, -t)
        [(0, 0, 1), (1, 0, 0), (0, -1, 0)],  # +Z: ( s, -t,  1)
        [(0, 0, -1), (-1, 0, 0), (0, -1, 0)],  # -Z: (-s, -t, -1)
    ],
    np.float64,
)
# direction = FACE_MATRICES[f] @ (1, s, t): the three axes as columns.
FACE_MATRICES = FACE_AXES.transpose(0, 2, 1).copy()
MAX_FACE_SIZE = 65536
MAX_DIRECTION_GRID = 4096  # a (4096, 4096, 3) float64 grid is already 400 MB


def face_basis(face: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(view axis, image right, image up) in world space, for rendering one face.

    Right is d(direction)/ds and up is -d(direction)/dt, since texture rows run
    downwards. Seen from inside the cube each basis is mirrored, which is harmless
    with culling off.
    """
    major, along_s, along_t = FACE_AXES[check_integer(face, "face", 0, 5)]
    return major, along_s, -along_t


def texel_coordinates(size: int, dtype=np.float64) -> np.ndarray:
    """Face coordinates of the texel centres of one axis: (i + 0.5) / N * 2 - 1."""
    return ((np.arange(size, dtype=dtype) + 0.5) * (2.0 / size) - 1.0).astype(dtype)


def texel_direction(face: int, x: int, y: int, size: int) -> np.ndarray:
    """The unit direction of one texel centre, computed directly (float64)."""
    size = check_integer(size, "size", 1, MAX_FACE_SIZE)
    s = (check_integer(x, "x", 0, size - 1) + 0.5) / size * 2 - 1
    t = (check_integer(y, "y", 0, size - 1) + 0.5) / size * 2 - 1
    d = FACE_MATRICES[check_integer(face, "face", 0, 5)] @ (1.0, s, t)
    return d / np.linalg.norm(d)


def face_directions(face: int, size: int, dtype=np.float64) -> np.ndarray:
    """Unit directions of every texel centre of one face, shape (size, size, 3) as [y, x]."""
    face = check_integer(face, "face", 0, 5)
    size = check_integer(size, "size", 1, MAX_DIRECTION_GRID)
    c = texel_coordinates(size, np.float64)
    major, along_s, along_t = FACE_AXES[face]
    d = major + c[None, :, None] * along_s + c[:, None, None] * along_t
    d /= np.linalg.norm(d, axis=-1, keepdims=True)
    return d.astype(dtype)


def cube_directions(size: int, dtype=np.float64) -> np.ndarray:
    """Unit directions of every texel centre of all six faces, shape (6, size, size, 3)."""
    return np.stack([face_directions(f, size, dtype) for f in range(6)])


def face_coordinates(directions: ArrayLike) -> tuple[np.ndarray, ...]:
    """Choose the face by the major axis and invert the table: (face, s, t) for
    directions of shape (..., 3), s and t in [-1, 1]. Ties between axes go to X
    before Y before Z, as in the Vulkan specification."""
    d = check_directions(directions).astype(np.float64)
    x, y, z = d[..., 0], d[..., 1], d[..., 2]
    ax, ay, az = np.abs(x), np.abs(y), np.abs(z)
    use_x = (ax >= ay) & (ax >= az)
    use_y = ~use_x & (ay >= az)
    axis = np.where(use_x, 0, np.where(use_y, 1, 2))
    positive = np.take_along_axis(d, axis[..., None], -1)[..., 0] >= 0
    face = 2 * axis + np.where(positive, 0, 1)
    # d = ma (major + s S + t T) with orthonormal axes, so s = d.S / ma, t = d.T / ma.
    ma = np.where(use_x, ax, np.where(use_y, ay, az))
    s = np.einsum("...i,...i->...", d, FACE_AXES[face, 1]) / ma
    t = np.einsum("...i,...i->...", d, FACE_AXES[face, 2]) / ma
    return face.astype(np.int64), s, t


def direction_to_texel(directions: ArrayLike, size: int) -> tuple[np.ndarray, ...]:
    """The texel (face, x, y) each direction of shape (..., 3) falls in (integer arrays)."""
    size = check_integer(size, "size", 1, MAX_FACE_SIZE)
    face, s, t = face_coordinates(directions)
    xi = np.clip(np.floor((s + 1.0) * 0.5 * size), 0, size - 1).astype(np.int64)
    yi = np.clip(np.floor((t + 1.0) * 0.5 * size), 0, size - 1).astype(np.int64)
    return face, xi, yi
