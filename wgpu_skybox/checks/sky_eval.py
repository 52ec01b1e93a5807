"""The WGSL sky evaluated on the GPU along arbitrary directions, to compare with numpy."""

from __future__ import annotations

import numpy as np
import wgpu

from ..skies.procedural import normalize_sun
from .direction_pass import map_directions


def evaluate_sky(device, directions, sun) -> np.ndarray:
    """The WGSL ``sky()`` at unit directions (..., 3), computed on the GPU: float32 (..., 3)."""
    params = np.zeros(4, np.float32)
    params[:3] = normalize_sun(sun)
    uniform = device.create_buffer_with_data(
        label="sky evaluation parameters", data=params, usage=wgpu.BufferUsage.UNIFORM
    )
    colours = map_directions(
        device,
        "sky evaluation",
        ("sky", "checks/sky_eval"),
        "cs_sky",
        [{"buffer": uniform}],
        directions,
    )
    return colours[..., :3].copy()
