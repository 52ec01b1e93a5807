"""The procedural sky: a continuous function of direction (SPEC section 1)."""

from __future__ import annotations

import numpy as np

HORIZON = np.array([0.88, 0.62, 0.45])
ZENITH = np.array([0.18, 0.32, 0.70])
GROUND = np.array([0.10, 0.07, 0.05])
GLOW_COLOUR = np.array([1.0, 0.85, 0.65])
GLOW_STRENGTH = 0.9
GLOW_POWER = 32
SUN_DISC_COS = 0.998
SUN_DISC_COLOUR = np.array([1.0, 0.95, 0.85])
# The ground darkens 1.6 times faster than the sky brightens towards the zenith.
GROUND_FALLOFF = 1.6

SUN_DIRECTION = np.array([0.45, 0.55, 0.85]) / np.linalg.norm([0.45, 0.55, 0.85])


def normalize_sun(sun) -> np.ndarray:
    """Return the sun direction as a float64 unit 3-vector, or raise ValueError."""
    sun = np.asarray(sun, dtype=np.float64)
    if sun.shape != (3,) or not np.all(np.isfinite(sun)):
        raise ValueError(f"the sun direction must be 3 finite numbers, not {sun!r}")
    length = float(np.linalg.norm(sun))
    if not (1e-12 < length < 1e150):
        raise ValueError("the sun direction must be a non-zero vector of sane length")
    return sun / length


def sky(directions, sun=SUN_DIRECTION) -> np.ndarray:
    """Evaluate the sky colour for unit directions of shape (..., 3).

    Returns colours in [0, 1] with the same leading shape. The arithmetic runs in
    the dtype of ``directions`` (float32 input stays float32, which is what the
    bake uses for speed).
    """
    d = np.asarray(directions)
    if not np.issubdtype(d.dtype, np.floating):
        d = d.astype(np.float64)
    dtype = d.dtype
    sun = normalize_sun(sun).astype(dtype)

    a = np.clip(d[..., 1], -1.0, 1.0)
    e = np.clip(0.5 * a + 0.5, 0.0, 1.0)[..., None]
    horizon, zenith, ground = (c.astype(dtype) for c in (HORIZON, ZENITH, GROUND))
    col = horizon + (zenith - horizon) * e

    g = np.clip(-GROUND_FALLOFF * a, 0.0, 1.0)[..., None]  # zero where a >= 0
    col += (ground - col) * g

    s = np.clip(d @ sun, 0.0, 1.0)
    glow = s * s  # s^32 by five squarings: exact powers, no pow()
    for _ in range(4):
        glow *= glow
    col += (GLOW_STRENGTH * GLOW_COLOUR).astype(dtype) * glow[..., None]

    col = np.where((s > SUN_DISC_COS)[..., None], SUN_DISC_COLOUR.astype(dtype), col)
    return np.clip(col, 0.0, 1.0, out=col)
