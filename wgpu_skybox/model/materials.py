"""The sphere's metals and the seed's four-metal cycle."""

from __future__ import annotations

import math

import numpy as np

from ..runtime.arguments import Material, check_number, check_vector, excerpt
from .choices import CYCLE_ORDER, MATERIAL_CHOICES

# (tint r, g, b, reflectivity)
PRESETS = {
    "chrome": (0.95, 0.96, 0.98, 1.00),
    "gold": (1.00, 0.78, 0.34, 0.95),
    "copper": (0.95, 0.55, 0.38, 0.92),
    "steel": (0.70, 0.72, 0.76, 0.78),
}
SECONDS_PER_METAL = 3.0
CYCLE_PERIOD = SECONDS_PER_METAL * len(CYCLE_ORDER)


def cycle_material(time: float) -> np.ndarray:
    """The cycling metal at ``time`` seconds: each preset for 3 s, blending into the next."""
    # Reduce modulo the 12 s period in float64 first: long run times keep the
    # same phase as short ones.
    u = math.fmod(check_number(time, "time"), CYCLE_PERIOD) / SECONDS_PER_METAL
    if u < 0.0:
        u += len(CYCLE_ORDER)
    base = math.floor(u)
    f = u - base
    a = np.array(PRESETS[CYCLE_ORDER[base % 4]])
    b = np.array(PRESETS[CYCLE_ORDER[(base + 1) % 4]])
    return a + (b - a) * f


def material_at(material: Material, time: float) -> np.ndarray:
    """Resolve a material name ("cycle" or a preset) or an RGBA-like 4-tuple."""
    if isinstance(material, str):
        if material == "cycle":
            return cycle_material(time)
        if material in PRESETS:
            return np.array(PRESETS[material])
        raise ValueError(
            f"unknown material {excerpt(material)}; choose one of {', '.join(MATERIAL_CHOICES)}"
            " or give 4 numbers (r, g, b, reflectivity)"
        )
    value = np.array(check_vector(material, "a custom material (r, g, b, reflectivity)", 4))
    if np.any(value < 0.0) or np.any(value > 1.0):
        raise ValueError("material components must lie in [0, 1]")
    return value


def sphere_materials(spheres, time: float, material: Material | None = None) -> list:
    """Every sphere's (r, g, b, reflectivity) at ``time``, in the order given; ``material``
    (a name or "cycle") in place of each metal. A diffuse sphere holds its albedo and a
    reflectivity of -1, which the shader reads as "diffuse" (shaders/sphere.wgsl); no
    metal overrides it."""
    return [
        (*s.albedo, -1.0) if s.diffuse else tuple(material_at(material or s.material, time))
        for s in spheres
    ]
