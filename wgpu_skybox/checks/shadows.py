"""The spheres' shadows (shaders/shadows.wgsl) evaluated on the GPU at points of the
floor, to hold against Monte-Carlo integrals in numpy."""

from __future__ import annotations

import numpy as np
import wgpu

from .direction_pass import map_directions


def shadow_shares(device, points, spheres, sun, radius) -> np.ndarray:
    """(sun visibility, sky visibility on a floor facing up) at ``points`` (..., 3), for
    ``spheres`` ((centre, radius), ...) and a sun towards ``sun`` of angular ``radius``."""
    light = np.zeros((11, 4), np.float32)
    light[9, :3] = np.asarray(sun, np.float32) / np.linalg.norm(sun)
    light[10, :3] = 1.0
    balls = np.array([(*c, r) for c, r in spheres], np.float32)
    usage = wgpu.BufferUsage.STORAGE
    buffers = {
        1: device.create_buffer_with_data(label="check sky light", data=light, usage=usage),
        2: device.create_buffer_with_data(label="check spheres", data=balls, usage=usage),
    }
    resources = {k: {"buffer": b} for k, b in buffers.items()}
    out = map_directions(
        device,
        "shadows",
        ("srgb", "common", "sky_light", "sun", "shadows", "checks/shadows"),
        "cs_shadows",
        resources,
        points,
        first_binding=3,
        constants={"sun_angular_radius": float(radius)},
    )
    return out[..., :2].copy()
