"""The compute passes' WGSL face table evaluated on the GPU, to compare with FACE_AXES."""

from __future__ import annotations

import numpy as np

from .direction_pass import map_directions

# cube_grid.wgsl declares binding 0 of group 0; the check's input and output follow.
_FIRST_FREE_BINDING = 4


def wgsl_face_directions(device, faces, s, t) -> np.ndarray:
    """``face_direction(face, s, t)`` of shaders/cube_grid.wgsl, arrays of one shape: (..., 3)."""
    inputs = np.stack(np.broadcast_arrays(s, t, faces), axis=-1).astype(np.float32)
    out = map_directions(
        device,
        "face table check",
        ("cube_grid", "checks/face_table"),
        "cs_face_direction",
        [],
        inputs,
        first_binding=_FIRST_FREE_BINDING,
    )
    return out[..., :3].copy()
