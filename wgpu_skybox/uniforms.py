"""The per-frame uniform block, laid out once as a numpy dtype beside its WGSL struct.

Must match ``struct Frame`` in ``shaders/common.wgsl`` (tests check size and offsets).
Matrices are stored column-major, as WGSL reads them.
"""

from __future__ import annotations

import numpy as np

FRAME_DTYPE = np.dtype(
    {
        "names": ["view_proj", "sky_view_proj", "eye", "material", "sun"],
        "formats": [("<f4", (4, 4)), ("<f4", (4, 4)), "<4f4", "<4f4", "<4f4"],
        "offsets": [0, 64, 128, 144, 160],
        "itemsize": 176,
    }
)


def frame_uniforms(view_proj, sky_view_proj, eye, material, sun) -> np.ndarray:
    """Pack one frame's values (float64 on the host) into a FRAME_DTYPE record."""
    frame = np.zeros((), FRAME_DTYPE)
    # numpy matrices are row-major; WGSL mat4x4f is column-major: store transposed.
    frame["view_proj"] = np.asarray(view_proj).T
    frame["sky_view_proj"] = np.asarray(sky_view_proj).T
    frame["eye"][:3] = eye
    frame["eye"][3] = 1.0
    frame["material"] = material
    frame["sun"][:3] = sun
    return frame
