"""The cube-map face table: texel (face, x, y) <-> direction (docs/formulas.md, section 2).

Face order is the array-layer order +X, -X, +Y, -Y, +Z, -Z. Within a face, x runs
to the right and y downwards, row 0 first in memory. This is the major-axis table
that Vulkan, D3D, GL and WebGPU sample cube textures with.
"""

from __future__ import annotations

import numpy as np

from .arguments import check_directions, check_integer

FACE_NAMES = ("+X", "-X", "+Y", "-Y", "+Z", "-Z")
MAX_FACE_SIZE = 65536
MAX_DIRECTION_GRID = 4096  # a (4096, 4096, 3) float64 grid is already 400 MB


def face_vectors(face: int, s, t):
    """Return the unnormalised direction (x, y, z) for face coordinates s, t in [-1, 1]."""
    one = np.ones_like(s)
    if face == 0:
        return one, -t, -s
    if face == 1:
        return -one, -t, s
    if face == 2:
        return s, one, t
    if face == 3:
        return s, -one, -t
    if face == 4:
        return s, -t, one
    if face == 5:
        return -s, -t, -one
    raise ValueError(f"face must be 0..5, not {face}")


def texel_coordinates(size: int, dtype=np.float64) -> np.ndarray:
    """Face coordinates of the texel centres of one axis: (i + 0.5) / N * 2 - 1."""
    return ((np.arange(size, dtype=dtype) + 0.5) * (2.0 / size) - 1.0).astype(dtype)


def face_directions(face: int, size: int, dtype=np.float64) -> np.ndarray:
    """Unit directions of every texel centre of one face, shape (size, size, 3) as [y, x]."""
    face = check_integer(face, "face", 0, 5)
    size = check_integer(size, "size", 1, MAX_DIRECTION_GRID)
    c = texel_coordinates(size, dtype)
    s = np.broadcast_to(c[None, :], (size, size))
    t = np.broadcast_to(c[:, None], (size, size))
    d = np.stack(face_vectors(face, s, t), axis=-1).astype(dtype)
    d /= np.linalg.norm(d, axis=-1, keepdims=True)
    return d


def cube_directions(size: int, dtype=np.float64) -> np.ndarray:
    """Unit directions of every texel centre of all six faces, shape (6, size, size, 3)."""
    return np.stack([face_directions(f, size, dtype) for f in range(6)])


def direction_to_texel(directions, size: int):
    """Choose the face by the major axis and invert the table.

    Returns integer arrays (face, x, y) for directions of shape (..., 3). Ties
    between axes go to X before Y before Z, as in the Vulkan specification.
    """
    d = check_directions(directions).astype(np.float64)
    size = check_integer(size, "size", 1, MAX_FACE_SIZE)
    x, y, z = d[..., 0], d[..., 1], d[..., 2]
    ax, ay, az = np.abs(x), np.abs(y), np.abs(z)
    use_x = (ax >= ay) & (ax >= az)
    use_y = ~use_x & (ay >= az)
    face = np.where(use_x, np.where(x >= 0, 0, 1), np.where(use_y, np.where(y >= 0, 2, 3), 0))
    face = np.where(~use_x & ~use_y, np.where(z >= 0, 4, 5), face)
    # (sc, tc, ma) per face, from the table: s = sc / ma, t = tc / ma.
    sc = np.select([face == 0, face == 1, face == 2, face == 3, face == 4], [-z, z, x, x, x], -x)
    tc = np.select([face == 0, face == 1, face == 2, face == 3, face == 4], [-y, -y, z, -z, -y], -y)
    ma = np.select([face < 2, face < 4], [ax, ay], az)
    s = sc / ma
    t = tc / ma
    xi = np.clip(np.floor((s + 1.0) * 0.5 * size), 0, size - 1).astype(np.int64)
    yi = np.clip(np.floor((t + 1.0) * 0.5 * size), 0, size - 1).astype(np.int64)
    return face.astype(np.int64), xi, yi
