"""Baking the sky into six cube faces on the CPU, vectorised with numpy.

The six faces share one grid: every face direction is a signed permutation of
(1, s, t) / |(1, s, t)|, so the bake computes that normalisation once and, per
face, only the two quantities the sky depends on, the height d.y and dot(d, sun).
"""

from __future__ import annotations

import numpy as np

from ..runtime.arguments import check_choice, check_integer
from .cube_faces import FACE_MATRICES, texel_coordinates
from .procedural import SUN_DIRECTION, SUN_DISC_COS, normalize_sun, sky_from
from .texels import QUANTIZE_MODES, SUN_EDGE_MODES, TEXEL_DTYPES, TEXEL_FORMATS

DEFAULT_FACE_SIZE = 256
MAX_BAKE_SIZE = 16384  # 6 x 16384^2 texels: 6 GiB of rgba8 already
# The sun disc's share of a texel is counted on this many x this many points.
SUN_SUBSAMPLES = 16
_SUN_DISC_ANGLE = float(np.arccos(SUN_DISC_COS))


def quantize(colours: np.ndarray, mode: str = "truncate") -> np.ndarray:
    """Turn colours in [0, 1] into bytes: floor(255 c) as the seed does, or round."""
    scaled = np.clip(colours, 0.0, 1.0) * np.asarray(255.0, colours.dtype)
    if mode == "round":
        scaled += np.asarray(0.5, colours.dtype)
    return scaled.astype(np.uint8)  # the cast truncates towards zero


def to_half(colours: np.ndarray, mode: str = "truncate") -> np.ndarray:
    """float32 colours to float16, rounding to nearest or towards zero."""
    c = np.ascontiguousarray(colours, np.float32)
    if mode == "truncate":
        # Keep float32's top 10 mantissa bits: exact for normal halves, [2^-14, 1].
        c = (c.view(np.uint32) & np.uint32(0xFFFFE000)).view(np.float32)
    return c.astype(np.float16)


def _blocks(size: int, sun: np.ndarray, sun_edge: str = "step"):
    """Yield (face, first row, float32 colours of a block of rows) over all six faces."""
    c = texel_coordinates(size, np.float32)
    # Blocks of rows keep the temporaries in cache on large faces.
    rows = max(1, _BLOCK_TEXELS // size)
    for top in range(0, size, rows):
        s, t = c[None, :], c[top : top + rows, None]
        inv = 1.0 / np.sqrt(1.0 + s * s + t * t)  # shared by all six faces
        for face, table in enumerate(FACE_MATRICES):
            colours = _sky_block(table, sun, s, t, inv)
            if sun_edge == "coverage":
                _cover_sun_edge(colours, table, sun, s, t, inv, size)
            yield face, top, colours


def sun_coverage(table, sun, s, t, size: int) -> np.ndarray:
    """The sun disc's share of the texels centred at face coordinates (s, t).

    Counted on SUN_SUBSAMPLES^2 points spread evenly over each texel's square in face
    coordinates; shared by the GPU bake (shaders/bake.wgsl).
    """
    k = ((np.arange(SUN_SUBSAMPLES, dtype=np.float32) + 0.5) / SUN_SUBSAMPLES - 0.5) * (
        np.float32(2.0) / np.float32(size)
    )
    ss = np.asarray(s, np.float32)[..., None, None] + k[:, None]
    tt = np.asarray(t, np.float32)[..., None, None] + k[None, :]
    ks = (np.asarray(sun) @ table).astype(np.float32)
    cos_sun = (ks[0] + ks[1] * ss + ks[2] * tt) / np.sqrt(1.0 + ss * ss + tt * tt)
    return (cos_sun > np.float32(SUN_DISC_COS)).mean(axis=(-2, -1), dtype=np.float32)


def _cover_sun_edge(colours, table, sun, s, t, inv, size: int) -> None:
    """Replace, in place, the texels the disc's edge crosses by their covered mix."""
    ks = sun @ table
    centre = ((ks[0] + ks[1] * s + ks[2] * t) * inv).astype(np.float64)
    # A texel's points lie within its half-diagonal, sqrt(2) / N in face units, of its
    # centre, which is at most that angle away from the centre's direction.
    reach = 1.01 * np.sqrt(2.0) / size + 1e-6
    angle = np.arccos(np.clip(centre, -1.0, 1.0))
    rows, columns = np.nonzero(np.abs(angle - _SUN_DISC_ANGLE) <= reach)
    if rows.size == 0:
        return
    s_edge = np.broadcast_to(s, centre.shape)[rows, columns]
    t_edge = np.broadcast_to(t, centre.shape)[rows, columns]
    share = sun_coverage(table, sun, s_edge, t_edge, size)
    height = (table[1, 0] + table[1, 1] * s_edge + table[1, 2] * t_edge) * inv[rows, columns]
    cos_edge = centre[rows, columns].astype(np.float32)
    colours[rows, columns] = sky_from(height.astype(np.float32), cos_edge, share)


_BLOCK_TEXELS = 1 << 16


def _sky_block(table, sun, s, t, inv) -> np.ndarray:
    """The sky for one block of one face: d = table @ (1, s, t) * inv."""
    # Only the height d.y and the sun's cosine dot(d, sun) are needed.
    ky = table[1]
    ks = sun @ table
    height = ((ky[0] + ky[1] * s + ky[2] * t) * inv).astype(np.float32)
    cos_sun = ((ks[0] + ks[1] * s + ks[2] * t) * inv).astype(np.float32)
    return sky_from(height, cos_sun)


def bake_faces(
    size: int = DEFAULT_FACE_SIZE,
    sun=SUN_DIRECTION,
    quantize_mode: str = "truncate",
    texel_format: str = "rgba8unorm",
    sun_edge: str = "step",
) -> np.ndarray:
    """Evaluate the sky at every texel centre of the six faces.

    Returns texels of shape (6, size, size, 4) in layer order +X, -X, +Y, -Y, +Z,
    -Z, each face row 0 first, alpha 1: uint8 for rgba8unorm (floor(255 c), or
    rounded), float16 for rgba16float (rounded towards zero, or to nearest) and
    float32 for rgba32float (the float32 evaluation, whichever mode).
    ``sun_edge="coverage"`` gives the texels the disc's edge crosses its share of them.
    """
    size = check_integer(size, "size", 1, MAX_BAKE_SIZE)
    check_choice(texel_format, "texel_format", TEXEL_FORMATS)
    check_choice(quantize_mode, "quantize_mode", QUANTIZE_MODES)
    check_choice(sun_edge, "sun_edge", SUN_EDGE_MODES)
    texels = np.empty((6, size, size, 4), TEXEL_DTYPES[texel_format])
    texels[..., 3] = 255 if texel_format == "rgba8unorm" else 1.0
    for face, top, colours in _blocks(size, normalize_sun(sun), sun_edge):
        rows = texels[face, top : top + colours.shape[0], :, :3]
        if texel_format == "rgba8unorm":
            rows[...] = quantize(colours, quantize_mode)
        elif texel_format == "rgba16float":
            rows[...] = to_half(colours, quantize_mode)
        else:
            rows[...] = colours
    return texels
