"""The atmosphere's WGSL functions evaluated on the GPU, to hold them to closed forms."""

from __future__ import annotations

import numpy as np
import wgpu

from ..atmosphere import parameter_block
from .direction_pass import map_directions

FUNCTIONS = {"distances": 0, "lut": 1, "phases": 2, "altitude": 3, "optical depth": 4}
_FIRST_FREE_BINDING = 6  # atmosphere.wgsl declares bindings 1 to 4 of group 0


def atmosphere_function(device, model, name: str, inputs, effects_on: bool = True) -> np.ndarray:
    """``name`` (FUNCTIONS) of shaders/atmosphere.wgsl for ``model`` at inputs (..., k):
    float32 results (..., 4), as shaders/checks/atmosphere_functions.wgsl lays them out."""
    block = parameter_block(model)
    uniform = device.create_buffer_with_data(
        label="atmosphere check parameters", data=block, usage=wgpu.BufferUsage.UNIFORM
    )
    constants = {
        "function": FUNCTIONS[name],
        "use_rayleigh": int(model.has("rayleigh")),
        "use_mie": int(model.has("mie")),
        "use_ozone": int(model.has("ozone")),
    }
    return map_directions(
        device,
        f"atmosphere {name} check",
        ("atmosphere", "atmosphere_transmittance", "checks/atmosphere_functions"),
        "cs_atmosphere_function",
        {1: {"buffer": uniform}},
        inputs,
        first_binding=_FIRST_FREE_BINDING,
        constants=constants,
    )
