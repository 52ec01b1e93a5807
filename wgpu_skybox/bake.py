"""Baking the sky into six cube faces on the CPU, vectorised with numpy.

The six faces share one grid: every face direction is a signed permutation of
(1, s, t) / |(1, s, t)|, so the bake computes that normalisation once and, per
face, only the two quantities the sky depends on, the height d.y and dot(d, sun).
"""

from __future__ import annotations

import numpy as np

from .cube_faces import texel_coordinates
from .settings import QUANTIZE_MODES, TEXEL_FORMATS
from .sky import (
    GLOW_COLOUR,
    GLOW_STRENGTH,
    GROUND,
    GROUND_FALLOFF,
    HORIZON,
    SUN_DIRECTION,
    SUN_DISC_COLOUR,
    SUN_DISC_COS,
    ZENITH,
    normalize_sun,
)

DEFAULT_FACE_SIZE = 256

# Face direction = FACE_TABLE[f] @ (1, s, t), from the table in cube_faces.py.
FACE_TABLE = np.array(
    [
        [[1, 0, 0], [0, 0, -1], [0, -1, 0]],  # +X: ( 1, -t, -s)
        [[-1, 0, 0], [0, 0, -1], [0, 1, 0]],  # -X: (-1, -t,  s)
        [[0, 1, 0], [1, 0, 0], [0, 0, 1]],  # +Y: ( s,  1,  t)
        [[0, 1, 0], [-1, 0, 0], [0, 0, -1]],  # -Y: ( s, -1, -t)
        [[0, 1, 0], [0, 0, -1], [1, 0, 0]],  # +Z: ( s, -t,  1)
        [[0, -1, 0], [0, 0, -1], [-1, 0, 0]],  # -Z: (-s, -t, -1)
    ],
    np.float64,
)
TEXEL_DTYPES = {"rgba8unorm": np.uint8, "rgba16float": np.float16, "rgba32float": np.float32}
TEXEL_BYTES = {"rgba8unorm": 4, "rgba16float": 8, "rgba32float": 16}


def quantize(colours: np.ndarray, mode: str = "truncate") -> np.ndarray:
    """Turn colours in [0, 1] into bytes: floor(255 c) as the seed does, or round."""
    if mode not in QUANTIZE_MODES:
        raise ValueError(f"quantize must be one of {', '.join(QUANTIZE_MODES)}")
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


def _face_colours(size: int, sun: np.ndarray) -> np.ndarray:
    """float32 sky colours at every texel centre, shape (6, size, size, 3)."""
    c = texel_coordinates(size, np.float32)
    s, t = c[None, :], c[:, None]
    inv = 1.0 / np.sqrt(1.0 + s * s + t * t)  # (N, N), shared by all six faces
    out = np.empty((6, size, size, 3), np.float32)
    horizon, zenith, ground = (np.asarray(v, np.float32) for v in (HORIZON, ZENITH, GROUND))
    glow_colour = (GLOW_STRENGTH * GLOW_COLOUR).astype(np.float32)
    for face, table in enumerate(FACE_TABLE):
        # d = table @ (1, s, t) * inv; only d.y and dot(d, sun) are needed.
        ky = table[1]
        ks = sun @ table
        y = np.clip((ky[0] + ky[1] * s + ky[2] * t) * inv, -1.0, 1.0).astype(np.float32)
        cos_sun = ((ks[0] + ks[1] * s + ks[2] * t) * inv).astype(np.float32)
        e = y * np.float32(0.5) + np.float32(0.5)
        g = np.clip(y * np.float32(-GROUND_FALLOFF), 0.0, 1.0)
        sun_s = np.clip(cos_sun, 0.0, 1.0)
        glow = sun_s * sun_s
        for _ in range(4):  # s^32 by five squarings
            np.multiply(glow, glow, out=glow)
        disc = sun_s > SUN_DISC_COS
        for ch in range(3):
            col = e * (zenith[ch] - horizon[ch])
            col += horizon[ch]
            col += (ground[ch] - col) * g
            col += glow_colour[ch] * glow
            col[disc] = SUN_DISC_COLOUR[ch]
            out[face, :, :, ch] = col
    return np.clip(out, 0.0, 1.0, out=out)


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
    if isinstance(size, bool) or not isinstance(size, (int, np.integer)) or size < 1:
        raise ValueError(f"the face size must be a positive integer, not {size!r}")
    if texel_format not in TEXEL_FORMATS:
        raise ValueError(f"texel_format must be one of {', '.join(TEXEL_FORMATS)}")
    if quantize_mode not in QUANTIZE_MODES:
        raise ValueError(f"quantize must be one of {', '.join(QUANTIZE_MODES)}")
    colours = _face_colours(int(size), normalize_sun(sun))
    texels = np.empty((6, size, size, 4), TEXEL_DTYPES[texel_format])
    if texel_format == "rgba8unorm":
        texels[..., :3] = quantize(colours, quantize_mode)
        texels[..., 3] = 255
    elif texel_format == "rgba16float":
        texels[..., :3] = to_half(colours, quantize_mode)
        texels[..., 3] = 1.0
    else:
        texels[..., :3] = colours
        texels[..., 3] = 1.0
    return texels
