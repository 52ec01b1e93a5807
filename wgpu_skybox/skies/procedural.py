"""The procedural sky: a continuous function of direction (docs/formulas.md, section 1)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ..runtime.arguments import Vector3, check_directions, check_vector

HORIZON = np.array([0.88, 0.62, 0.45])
ZENITH = np.array([0.18, 0.32, 0.70])
GROUND = np.array([0.10, 0.07, 0.05])
GLOW_COLOUR = np.array([1.0, 0.85, 0.65])
GLOW_STRENGTH = 0.9
SUN_DISC_COS = 0.998
SUN_DISC_COLOUR = np.array([1.0, 0.95, 0.85])
# The ground darkens 1.6 times faster than the sky brightens towards the zenith.
GROUND_FALLOFF = 1.6

SUN_DIRECTION = np.array([0.45, 0.55, 0.85]) / np.linalg.norm([0.45, 0.55, 0.85])


def normalize_sun(sun) -> np.ndarray:
    """Return the sun direction as a float64 unit 3-vector, or raise ValueError."""
    sun = np.array(check_vector(sun, "the sun direction"))
    length = float(np.linalg.norm(sun))
    if not (1e-12 < length < 1e150):
        raise ValueError("the sun direction must be a non-zero vector of sane length")
    return sun / length


def sky(directions: ArrayLike, sun: Vector3 = SUN_DIRECTION) -> np.ndarray:
    """Evaluate the sky colour for directions of shape (..., 3), each normalised first
    (a zero direction is a ValueError: it looks nowhere).

    Returns colours in [0, 1] with the same leading shape. The arithmetic runs in
    the dtype of ``directions`` (float32 input stays float32, as in the bake).
    """
    d = _unit_directions(check_directions(directions))
    return sky_from(d[..., 1], d @ normalize_sun(sun).astype(d.dtype))


def _unit_directions(d: np.ndarray) -> np.ndarray:
    """``d`` normalised, scaled by its largest component first so that huge ones
    (1e308) neither overflow nor lose their direction."""
    wide = d.astype(np.float64)
    scale = np.max(np.abs(wide), axis=-1, keepdims=True)
    if np.any(scale == 0.0):
        raise ValueError("directions must be non-zero vectors (a zero one looks nowhere)")
    scaled = wide / scale
    unit = scaled / np.sqrt(np.sum(scaled * scaled, axis=-1, keepdims=True))
    return unit.astype(d.dtype)


def sky_from(height, cos_sun, disc_coverage=None) -> np.ndarray:
    """The sky from the only two things it depends on: d.y and dot(d, sun).

    Both are arrays of one shape; returns colours of that shape plus (3,), in
    their dtype, clamped to [0, 1]. docs/formulas.md, section 1, steps 1 to 7.
    ``disc_coverage`` (the same shape, in [0, 1]) replaces the disc's step by its
    share of each texel (section 9.2): the sky without the disc, mixed with the disc.
    """
    dtype = np.result_type(height, cos_sun)
    shape = np.shape(height)
    a = np.clip(np.atleast_1d(height), -1.0, 1.0).astype(dtype)
    e = a * dtype.type(0.5) + dtype.type(0.5)
    g = np.clip(a * dtype.type(-GROUND_FALLOFF), 0.0, 1.0)  # zero where a >= 0
    s = np.clip(np.atleast_1d(cos_sun), 0.0, 1.0).astype(dtype)
    glow = s * s  # s^32 by five squarings: exact powers, no pow()
    for _ in range(4):
        np.multiply(glow, glow, out=glow)
    disc = s > SUN_DISC_COS
    colours = np.empty((*a.shape, 3), dtype)
    for ch in range(3):
        col = e * dtype.type(ZENITH[ch] - HORIZON[ch])
        col += dtype.type(HORIZON[ch])
        col += (dtype.type(GROUND[ch]) - col) * g
        col += dtype.type(GLOW_STRENGTH * GLOW_COLOUR[ch]) * glow
        if disc_coverage is None:
            col[disc] = SUN_DISC_COLOUR[ch]
        colours[..., ch] = col
    np.clip(colours, 0.0, 1.0, out=colours)
    if disc_coverage is not None:
        share = np.atleast_1d(disc_coverage).astype(dtype)[..., None]
        colours += (SUN_DISC_COLOUR.astype(dtype) - colours) * share
    return colours.reshape(*shape, 3)
