"""Baking the sky into six cube faces on the CPU, vectorised with numpy.

The six faces share one grid: every face direction is a signed permutation of
(1, s, t) / |(1, s, t)|, so the bake computes that normalisation once and, per
face, only the two quantities the sky depends on, the height d.y and dot(d, sun).
"""

from __future__ import annotations

import numpy as np

from .arguments import check_choice, check_integer
from .cube_faces import FACE_MATRICES, texel_coordinates
from .settings import QUANTIZE_MODES, TEXEL_DTYPES, TEXEL_FORMATS
from .sky import SUN_DIRECTION, normalize_sun, sky_from

DEFAULT_FACE_SIZE = 256
MAX_BAKE_SIZE = 16384  # 6 x 16384^2 texels: 6 GiB of rgba8 already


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


def _blocks(size: int, sun: np.ndarray):
    """Yield (face, first row, float32 colours of a block of rows) over all six faces."""
    c = texel_coordinates(size, np.float32)
    # Blocks of rows keep the temporaries in cache on large faces.
    rows = max(1, _BLOCK_TEXELS // size)
    for top in range(0, size, rows):
        s, t = c[None, :], c[top : top + rows, None]
        inv = 1.0 / np.sqrt(1.0 + s * s + t * t)  # shared by all six faces
        for face, table in enumerate(FACE_MATRICES):
            yield face, top, _sky_block(table, sun, s, t, inv)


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
) -> np.ndarray:
    """Evaluate the sky at every texel centre of the six faces.

    Returns texels of shape (6, size, size, 4) in layer order +X, -X, +Y, -Y, +Z,
    -Z, each face row 0 first, alpha 1: uint8 for rgba8unorm (floor(255 c), or
    rounded), float16 for rgba16float (rounded towards zero, or to nearest) and
    float32 for rgba32float (the float32 evaluation, whichever mode).
    """
    size = check_integer(size, "size", 1, MAX_BAKE_SIZE)
    check_choice(texel_format, "texel_format", TEXEL_FORMATS)
    check_choice(quantize_mode, "quantize_mode", QUANTIZE_MODES)
    texels = np.empty((6, size, size, 4), TEXEL_DTYPES[texel_format])
    texels[..., 3] = 255 if texel_format == "rgba8unorm" else 1.0
    for face, top, colours in _blocks(size, normalize_sun(sun)):
        rows = texels[face, top : top + colours.shape[0], :, :3]
        if texel_format == "rgba8unorm":
            rows[...] = quantize(colours, quantize_mode)
        elif texel_format == "rgba16float":
            rows[...] = to_half(colours, quantize_mode)
        else:
            rows[...] = colours
    return texels
