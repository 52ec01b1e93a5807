"""Baking the sky into six cube faces on the CPU, vectorised with numpy."""

from __future__ import annotations

import numpy as np

from .cube_faces import cube_directions
from .sky import SUN_DIRECTION, sky

DEFAULT_FACE_SIZE = 256
QUANTIZE_MODES = ("truncate", "round")


def quantize(colours: np.ndarray, mode: str = "truncate") -> np.ndarray:
    """Turn colours in [0, 1] into bytes: floor(255 c) as the seed does, or round."""
    if mode not in QUANTIZE_MODES:
        raise ValueError(f"quantize must be one of {', '.join(QUANTIZE_MODES)}")
    scaled = np.clip(colours, 0.0, 1.0) * np.asarray(255.0, colours.dtype)
    if mode == "round":
        scaled += np.asarray(0.5, colours.dtype)
    return scaled.astype(np.uint8)  # the cast truncates towards zero


def bake_faces(
    size: int = DEFAULT_FACE_SIZE, sun=SUN_DIRECTION, quantize_mode: str = "truncate"
) -> np.ndarray:
    """Evaluate the sky at every texel centre of the six faces.

    Returns RGBA8 texels of shape (6, size, size, 4), alpha 255, in layer order
    +X, -X, +Y, -Y, +Z, -Z, each face row 0 first.
    """
    if not isinstance(size, (int, np.integer)) or size < 1:
        raise ValueError(f"the face size must be a positive integer, not {size!r}")
    colours = sky(cube_directions(int(size), np.float32), sun)
    texels = np.empty((6, size, size, 4), np.uint8)
    texels[..., :3] = quantize(colours, quantize_mode)
    texels[..., 3] = 255
    return texels
