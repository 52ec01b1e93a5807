"""Sampling a cube texture on the GPU along arbitrary directions (a compute pass)."""

from __future__ import annotations

import numpy as np

from ..gpu.cube_texture import create_sky_sampler
from .direction_pass import map_directions


def sample_cube(device, cube_view, directions, filter: str = "nearest") -> np.ndarray:
    """Sample ``cube_view`` along directions (..., 3); returns float32 (..., 4).

    ``filter`` is "nearest" or "linear"; addressing is clamp-to-edge, as in the renderer.
    """
    if filter not in ("nearest", "linear"):
        raise ValueError(f'filter must be "nearest" or "linear", not {filter!r}')
    sampler = create_sky_sampler(device, linear=filter == "linear")
    return map_directions(
        device,
        "cube lookup",
        ("checks/cube_lookup",),
        "cs_lookup",
        [cube_view, sampler],
        directions,
    )
