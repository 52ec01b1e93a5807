"""The floor's filtered checker evaluated on the GPU, to compare with its exact integral."""

from __future__ import annotations

import numpy as np

from .direction_pass import map_directions


def light_shares(device, points, widths) -> np.ndarray:
    """WGSL ``light_share(u, width)``: the light cells' share of boxes (cell units)."""
    inputs = np.concatenate([np.asarray(points, np.float32), np.asarray(widths, np.float32)], -1)
    results = map_directions(
        device,
        "checker filter",
        (
            "srgb",
            "common",
            "environment_flat",
            "reflections_sharp",
            "dfg_none",
            "footprint",
            "irradiance_none",
            "sun_none",
            "shadows_none",
            "floor",
            "checks/checker_filter",
        ),
        "cs_light_share",
        [],
        inputs,
        first_binding=1,
    )
    return results[..., 0].copy()
