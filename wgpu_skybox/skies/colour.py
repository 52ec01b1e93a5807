"""Colour transfer functions: the sRGB curve both ways (IEC 61966-2-1).

The shaders hold the same formulas (shaders/common.wgsl, shaders/tonemap.wgsl); these
serve the CPU side: a clear colour taken to linear light, an export tone mapped.
"""

from __future__ import annotations

import numpy as np


def srgb_to_linear(c):
    """A display (sRGB-encoded) value in [0, 1] as linear light; scalars or arrays."""
    c = np.asarray(c, np.float64)
    out = np.where(c <= 0.04045, c / 12.92, ((np.maximum(c, 0) + 0.055) / 1.055) ** 2.4)
    return float(out) if out.ndim == 0 else out


def linear_to_srgb(c):
    """Linear light, clamped to [0, 1], as a display (sRGB-encoded) value."""
    c = np.clip(np.asarray(c, np.float64), 0.0, 1.0)
    out = np.where(c <= 0.0031308, c * 12.92, 1.055 * c ** (1 / 2.4) - 0.055)
    return float(out) if out.ndim == 0 else out


# three.js's tone mappings for the CPU side (an 8-bit export of an HDR sky); the frame's
# own are in shaders/tonemap.wgsl. Matrices are given by their columns, as three.js and
# WGSL write them, so ``colours @ COLUMNS`` is the shader's ``matrix * colour``.
_ACES_IN = np.array(
    [[0.59719, 0.07600, 0.02840], [0.35458, 0.90834, 0.13383], [0.04823, 0.01566, 0.83777]]
)
_ACES_OUT = np.array(
    [[1.60475, -0.10208, -0.00327], [-0.53108, 1.10813, -0.07276], [-0.07367, -0.00605, 1.07602]]
)
_TO_REC2020 = np.array(
    [[0.6274, 0.0691, 0.0164], [0.3293, 0.9195, 0.0880], [0.0433, 0.0113, 0.8956]]
)
_FROM_REC2020 = np.array(
    [[1.6605, -0.1246, -0.0182], [-0.5876, 1.1329, -0.1006], [-0.0728, -0.0083, 1.1187]]
)
_AGX_INSET = np.array(
    [
        [0.856627153315983, 0.137318972929847, 0.11189821299995],
        [0.0951212405381588, 0.761241990602591, 0.0767994186031903],
        [0.0482516061458583, 0.101439036467562, 0.811302368396859],
    ]
)
_AGX_OUTSET = np.array(
    [
        [1.1271005818144368, -0.1413297634984383, -0.14132976349843826],
        [-0.11060664309660323, 1.157823702216272, -0.11060664309660294],
        [-0.016493938717834573, -0.016493938717834257, 1.2519364065950405],
    ]
)


def _aces(x):
    v = (x / 0.6) @ _ACES_IN
    return (
        (v * (v + 0.0245786) - 0.000090537) / (v * (0.983729 * v + 0.4329510) + 0.238081)
    ) @ _ACES_OUT


def _agx(x):
    v = (x @ _TO_REC2020) @ _AGX_INSET
    v = np.clip((np.log2(np.maximum(v, 1e-10)) + 12.47393) / 16.499999, 0.0, 1.0)
    v = np.polynomial.polynomial.polyval(v, (-0.00232, 0.1191, 0.4298, -6.868, 31.96, -40.14, 15.5))
    return (np.maximum(v @ _AGX_OUTSET, 0.0) ** 2.2) @ _FROM_REC2020


def _neutral(x):
    low = x.min(axis=-1, keepdims=True)
    x = x - np.where(low < 0.08, low - 6.25 * low * low, 0.04)
    peak = x.max(axis=-1, keepdims=True)
    start = 0.76
    d = 1.0 - start
    safe = np.maximum(peak, start)  # the compression only applies from there on
    new_peak = 1.0 - d * d / (safe + d - start)
    g = 1.0 - 1.0 / (0.15 * (safe - new_peak) + 1.0)
    compressed = (x * (new_peak / safe)) * (1.0 - g) + new_peak * g
    return np.where(peak < start, x, compressed)


_OPERATORS = {
    "aces": _aces,
    "reinhard": lambda x: x / (1.0 + x),
    "agx": _agx,
    "neutral": _neutral,
    "linear": lambda x: x,
}


def tone_mapped(name: str, colours, exposure: float = 1.0) -> np.ndarray:
    """Linear colours (..., 3) through three.js's tone mapping ``name`` (scene.TONE_MAPS)
    at ``exposure``, in [0, 1]; "none" ignores the exposure, as three.js does."""
    c = np.asarray(colours, np.float64)
    if name == "none":
        return np.clip(c, 0.0, 1.0)
    return np.clip(_OPERATORS[name](c * exposure), 0.0, 1.0)
