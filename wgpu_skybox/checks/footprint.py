"""The reflections' ray differentials (shaders/footprint.wgsl) evaluated on the GPU at
given points, to hold against finite differences between pixels in numpy."""

from __future__ import annotations

import numpy as np
import wgpu

from ..model.scene import SEED_SCENE
from ..plan.uniforms import frame_bytes
from .direction_pass import map_directions

# What cs_footprint writes (its override footprint_output).
OUTPUTS = {"reflected x": 0, "reflected y": 1, "normal x": 2, "roughness": 3}


def footprints(device, camera, size, points, curvatures, output: str) -> np.ndarray:
    """``output`` (OUTPUTS) of the surfaces at ``points`` (..., 3) of curvature
    ``curvatures`` (...; a sphere of radius 1 / k at the origin, or 0: the floor), seen by
    ``camera`` in a frame of ``size`` (width, height): float32 (..., 3)."""
    width, height = size
    frame = frame_bytes(camera, width / height, SEED_SCENE, height)
    buffer = device.create_buffer_with_data(
        label="check footprint frame", data=frame, usage=wgpu.BufferUsage.UNIFORM
    )
    inputs = np.concatenate(
        [np.asarray(points, np.float32), np.asarray(curvatures, np.float32)[..., None]], -1
    )
    out = map_directions(
        device,
        "footprint",
        ("srgb", "common", "footprint", "checks/footprint"),
        "cs_footprint",
        [{"buffer": buffer}],
        inputs,
        constants={"footprint_output": OUTPUTS[output], "reflection_footprint": 1},
    )
    return out[..., :3].copy()
