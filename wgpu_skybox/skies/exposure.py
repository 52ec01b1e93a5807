"""Exposure that follows the light: the rule ``exposure = "auto"`` sets, on the host.

The frame computes it on the GPU (shaders/tonemap.wgsl, ``auto_exposure``) from the
sky's irradiance harmonics where the sky is built; this is the same rule in float64,
for an export and for the tests (docs/formulas.md, section 15).
"""

from __future__ import annotations

import numpy as np

# The model's light in photometric units: sun_irradiance = 1 is the sun's illuminance at
# the top of the atmosphere, taken as 128,000 lux, so a radiance of 1 is 128,000 cd/m2
# (Lagarde and de Rousiers 2014, "Moving Frostbite to PBR", section 5.1).
LUMINANCE_UNIT = 128000.0  # cd/m2 per unit of the model's radiance
# Luminance of linear sRGB (Rec. 709 primaries): the Y row of its XYZ matrix.
LUMA = (0.2126, 0.7152, 0.0722)
ISO = 100.0  # S: the film speed EV100 is stated at
# K: ISO 2720's constant for reflected-light meters, the camera's average metering (the
# scene's mean luminance to the camera's middle grey), as Filament's and Bevy's cameras.
REFLECTED_CALIBRATION = 12.5
# Saturation-based exposure (Filament's camera): 78 / (S q) with q = 0.65 at S = 100.
SATURATION_FACTOR = 1.2
# The range a camera opens and stops down over, as an eye adapts. Noon (the model's
# EV100 15.8 at 60 degrees) and civil twilight (-6 degrees: EV100 4.5) lie inside it and
# are metered to the same grey; below EV100 -2 it opens no further, so deeper twilight
# shows darker, as it is: at -12 degrees a dark blue sky, not black. Up to 17 a sky
# brighter than the model's noon is metered; the bounds keep the exposure (0.81..4.3e5)
# inside the range a number may take.
EV100_MIN = -2.0
EV100_MAX = 17.0


def mean_radiance(harmonics) -> np.ndarray:
    """The sky's mean radiance over every direction (rgb), the lit ground below the
    horizon in and the drawn sun's disc out: band 0 of the irradiance buffer's harmonics
    (shaders/irradiance_sh.wgsl, stored with its lobe factor pi) times Y00 / pi."""
    c = np.asarray(harmonics, np.float64).reshape(11, 4)
    return c[0, :3] * 0.282095 / np.pi


def ev100(harmonics) -> float:
    """EV100 of the camera's average metering: log2(L S / K) of the sky's mean luminance
    L in cd/m2, clamped to EV100_MIN..EV100_MAX."""
    luminance = float(np.dot(mean_radiance(harmonics), LUMA)) * LUMINANCE_UNIT
    ev = np.log2(max(luminance, 1e-30) * ISO / REFLECTED_CALIBRATION)
    return float(np.clip(ev, EV100_MIN, EV100_MAX))


def auto_exposure(harmonics) -> float:
    """The exposure "auto" gives under the sky of these harmonics (the irradiance
    buffer's 11 vec4 words): L_unit / (1.2 x 2^EV100)."""
    return LUMINANCE_UNIT / (SATURATION_FACTOR * 2.0 ** ev100(harmonics))
