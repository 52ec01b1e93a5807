"""The atmosphere's WGSL functions evaluated on the GPU, to hold them to closed forms."""

from __future__ import annotations

import numpy as np
import wgpu

from ..model.atmosphere import parameter_block
from .direction_pass import map_directions

FUNCTIONS = {"distances": 0, "lut": 1, "phases": 2, "altitude": 3, "optical depth": 4}
_FIRST_FREE_BINDING = 6  # atmosphere.wgsl declares bindings 1 to 4 of group 0


def atmosphere_function(device, model, name: str, inputs) -> np.ndarray:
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


def atmosphere_view(device, scene, settings, directions) -> np.ndarray:
    """The view ray of shaders/atmosphere_sky.wgsl along unit ``directions`` (..., 3) for
    the atmosphere of ``scene`` (its LUTs built by the plan's passes): radiance per unit
    sun irradiance in xyz, 1 in w where the ray ends on the ground."""
    from ..gpu.compute import SkyBuilder
    from ..plan.make import make_plan

    cube = make_plan(scene, settings).cubemap
    builder = SkyBuilder(device, cube.build)
    luts = tuple(p.name for p in cube.atmosphere.passes if p.target != "cube")
    builder.run(luts)
    sky = cube.atmosphere.passes[-1]
    made = builder.resources
    resources = {1: {"buffer": made["atmosphere parameters"]}, 4: made["LUT sampler"]}
    resources[3] = made["transmittance LUT"].create_view()
    if "multiple-scattering LUT" in made:
        resources[5] = made["multiple-scattering LUT"].create_view()
    if "ground irradiance LUT" in made:
        resources[6] = made["ground irradiance LUT"].create_view()
    shaders = (*sky.shader, "checks/atmosphere_view")
    constants = {k: v for k, v in sky.constants}
    return map_directions(
        device,
        "atmosphere view check",
        shaders,
        "cs_atmosphere_view",
        resources,
        directions,
        first_binding=10,
        constants=constants,
        texel_format=cube.format,
    )
