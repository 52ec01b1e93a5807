"""Independent numpy transcriptions of the colour rule (docs/formulas.md, sections 8 and
10): the sRGB curve both ways and three.js's tone mappings, from three.js's shader chunk
``tonemapping_pars_fragment`` (r187), for the tests to compare the GPU with.
"""

from __future__ import annotations

import numpy as np


def srgb_encode(c):
    """Linear light in [0, 1] to a display value (IEC 61966-2-1)."""
    c = np.clip(np.asarray(c, np.float64), 0, 1)
    return np.where(c <= 0.0031308, 12.92 * c, 1.055 * c ** (1 / 2.4) - 0.055)


def srgb_decode(c):
    """A display value in [0, 1] to linear light."""
    c = np.asarray(c, np.float64)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


# Row-major (mathematical) forms of three.js's column-major matrices.
ACES_IN = np.array(
    [[0.59719, 0.35458, 0.04823], [0.07600, 0.90834, 0.01566], [0.02840, 0.13383, 0.83777]]
)
ACES_OUT = np.array(
    [[1.60475, -0.53108, -0.07367], [-0.10208, 1.10813, -0.00605], [-0.00327, -0.07276, 1.07602]]
)
SRGB_TO_2020 = np.array(
    [[0.6274, 0.3293, 0.0433], [0.0691, 0.9195, 0.0113], [0.0164, 0.0880, 0.8956]]
)
REC2020_TO_SRGB = np.array(
    [[1.6605, -0.5876, -0.0728], [-0.1246, 1.1329, -0.0083], [-0.0182, -0.1006, 1.1187]]
)
AGX_INSET = np.array(
    [
        [0.856627153315983, 0.0951212405381588, 0.0482516061458583],
        [0.137318972929847, 0.761241990602591, 0.101439036467562],
        [0.11189821299995, 0.0767994186031903, 0.811302368396859],
    ]
)
AGX_OUTSET = np.array(
    [
        [1.1271005818144368, -0.11060664309660323, -0.016493938717834573],
        [-0.1413297634984383, 1.157823702216272, -0.016493938717834257],
        [-0.14132976349843826, -0.11060664309660294, 1.2519364065950405],
    ]
)


def _apply(matrix, c):
    return np.einsum("ij,...j->...i", matrix, c)


def tone_map(name, c, exposure=1.0):
    """three.js's tone mapping ``name`` of linear colours ``c`` (..., 3)."""
    c = np.asarray(c, np.float64)
    if name == "none":
        return np.clip(c, 0, 1)
    x = c * exposure
    if name == "linear":
        return np.clip(x, 0, 1)
    if name == "reinhard":
        return np.clip(x / (1 + x), 0, 1)
    if name == "aces":
        v = _apply(ACES_IN, x / 0.6)
        a = v * (v + 0.0245786) - 0.000090537
        b = v * (0.983729 * v + 0.4329510) + 0.238081
        return np.clip(_apply(ACES_OUT, a / b), 0, 1)
    if name == "agx":
        v = _apply(AGX_INSET, _apply(SRGB_TO_2020, x))
        v = np.clip((np.log2(np.maximum(v, 1e-10)) + 12.47393) / (4.026069 + 12.47393), 0, 1)
        v2 = v * v
        v4 = v2 * v2
        v = (
            15.5 * v4 * v2
            - 40.14 * v4 * v
            + 31.96 * v4
            - 6.868 * v2 * v
            + 0.4298 * v2
            + (0.1191 * v - 0.00232)
        )
        v = np.maximum(_apply(AGX_OUTSET, v), 0) ** 2.2
        return np.clip(_apply(REC2020_TO_SRGB, v), 0, 1)
    if name == "neutral":
        low = np.min(x, axis=-1, keepdims=True)
        offset = np.where(low < 0.08, low - 6.25 * low * low, 0.04)
        x = x - offset
        peak = np.max(x, axis=-1, keepdims=True)
        start, desaturation = 0.8 - 0.04, 0.15
        d = 1 - start
        new_peak = 1 - d * d / (peak + d - start)
        g = 1 - 1 / (desaturation * (peak - new_peak) + 1)
        compressed = x * (new_peak / peak) * (1 - g) + new_peak * g
        return np.where(peak < start, x, compressed)
    raise ValueError(name)
