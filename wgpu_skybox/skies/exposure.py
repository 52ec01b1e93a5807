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
SUN_LUX = 128000.0
LUMINANCE_UNIT = 128000.0  # cd/m2 per unit of the model's radiance
# Luminance of linear sRGB (Rec. 709 primaries): the Y row of its XYZ matrix.
LUMA = (0.2126, 0.7152, 0.0722)
ISO = 100.0  # S: the film speed EV100 is stated at
INCIDENT_CALIBRATION = 250.0  # C: ISO 2720's constant for flat incident-light meters
# Saturation-based exposure (Filament's camera): 78 / (S q) with q = 0.65 at S = 100.
SATURATION_FACTOR = 1.2
# The range a camera opens and stops down over, as an eye adapts. Noon (the model's
# EV100 15.6) and civil twilight (-6 degrees: 8 lux, EV100 1.7) lie inside it and are
# metered to the same grey; below EV100 -2 it opens no further, so deeper twilight
# shows darker, as it is: at -12 degrees (0.02 lux, EV100 -6.8) 4.8 stops under that
# grey, a dark blue sky and not black. Up to 17 a sun 2.6 times the model's is metered; the
# bounds keep the exposure (0.81..4.3e5) inside the range a number may take.
EV100_MIN = -2.0
EV100_MAX = 17.0
UP = (0.0, 1.0, 0.0)  # the meter faces the world's up (the floor's normal)


def irradiance_at(harmonics, normal=UP) -> np.ndarray:
    """The sky's irradiance (rgb) at ``normal`` from the 11 vec4 words of the irradiance
    buffer (shaders/irradiance_sh.wgsl ``irradiance``): nine order-2 harmonics with
    their lobe factors, clamped at 0, plus the sun's light times its cosine."""
    c = np.asarray(harmonics, np.float64).reshape(11, 4)
    x, y, z = np.asarray(normal, np.float64)
    e = c[0, :3] * 0.282095
    e = e + (c[1, :3] * y + c[2, :3] * z + c[3, :3] * x) * 0.488603
    e = e + (c[4, :3] * (x * y) + c[5, :3] * (y * z) + c[7, :3] * (x * z)) * 1.092548
    e = e + c[6, :3] * (0.315392 * (3.0 * z * z - 1.0))
    e = e + c[8, :3] * (0.546274 * (x * x - y * y))
    sun = max(float(np.dot([x, y, z], c[9, :3])), 0.0)
    return np.maximum(e, 0.0) + c[10, :3] * sun


def ev100(harmonics) -> float:
    """EV100 of a flat white incident-light meter facing up under the sky: log2(E S / C)
    of its illuminance E in lux, clamped to EV100_MIN..EV100_MAX."""
    e = float(np.dot(irradiance_at(harmonics), LUMA)) * SUN_LUX
    ev = np.log2(max(e, 1e-30) * ISO / INCIDENT_CALIBRATION)
    return float(np.clip(ev, EV100_MIN, EV100_MAX))


def auto_exposure(harmonics) -> float:
    """The exposure "auto" gives under the sky of these harmonics (the irradiance
    buffer's 11 vec4 words): L_unit / (1.2 x 2^EV100)."""
    return LUMINANCE_UNIT / (SATURATION_FACTOR * 2.0 ** ev100(harmonics))
