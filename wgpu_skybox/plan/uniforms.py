"""GPU data layouts, written once as numpy dtypes beside their WGSL structs.

``FRAME_DTYPE`` must match ``struct Frame`` in ``shaders/common.wgsl`` and
``SPHERE_INSTANCE_DTYPE`` the instance attributes of ``shaders/sphere.wgsl``
(tests check sizes and offsets). Matrices are stored column-major, as WGSL reads them.
"""

from __future__ import annotations

import functools
import struct

import numpy as np

_VEC4 = "<4f4"
_MAT4 = ("<f4", (4, 4))

FRAME_DTYPE = np.dtype(
    {
        "names": [
            "view_proj",
            "sky_view_proj",
            "eye",
            "sun",
            "background",
            "floor_tint",
            "floor_half_size",
            "floor_light",
            "floor_dark",
            "floor_cell_size",
            "floor_reflection",
            "pixel_angle",
            "near",
            "far",
        ],
        "formats": [_MAT4, _MAT4, _VEC4, _VEC4, _VEC4, "<3f4"] + ["<f4"] * 8,
        "offsets": [0, 64, 128, 144, 160, 176, 188, 192, 196, 200, 204, 208, 212, 216],
        "itemsize": 224,
    }
)

SPHERE_INSTANCE_DTYPE = np.dtype(
    {
        "names": ["center_radius", "material", "roughness"],
        "formats": [_VEC4, _VEC4, "<f4"],
        "offsets": [0, 16, 32],
    }
)


def frame_uniforms(
    view_proj,
    sky_view_proj,
    eye,
    sun,
    background=(0, 0, 0),
    floor=None,
    pixel_angle=0.0,
    near=0.0,
    far=0.0,
):
    """Pack one frame's values (float64 on the host) into a FRAME_DTYPE record."""
    frame = np.zeros((), FRAME_DTYPE)
    # numpy matrices are row-major; WGSL mat4x4f is column-major: store transposed.
    frame["view_proj"] = np.asarray(view_proj).T
    frame["sky_view_proj"] = np.asarray(sky_view_proj).T
    frame["eye"][:3] = eye
    frame["eye"][3] = 1.0
    frame["sun"][:3] = sun
    frame["background"][:3] = background
    frame["background"][3] = 1.0
    frame["pixel_angle"] = pixel_angle
    frame["near"], frame["far"] = near, far
    if floor is not None:
        frame["floor_tint"] = floor.tint
        frame["floor_half_size"] = floor.half_size
        frame["floor_light"] = floor.light
        frame["floor_dark"] = floor.dark
        frame["floor_cell_size"] = floor.cell_size
        frame["floor_reflection"] = floor.reflection
    return frame


# A frame's record in three parts: what the camera changes (the two matrices, the eye;
# the pixel angle and the near and far planes), what only the scene decides between
# them (cached per scene), and the padding.
_CAMERA_PART = struct.Struct("<36f")  # bytes 0..144
_LENS_PART = struct.Struct("<3f")  # bytes 208..220
_SCENE_SPANS = ((144, 208), (220, FRAME_DTYPE.itemsize))


@functools.lru_cache(maxsize=16)
def _scene_parts(scene) -> tuple[bytes, bytes]:
    record = frame_uniforms(
        np.eye(4), np.eye(4), (0, 0, 0), scene.sun, scene.background, scene.floor
    )
    data = record.tobytes()
    return tuple(data[start:end] for start, end in _SCENE_SPANS)


def _column_major(rows) -> list:
    return [rows[r][c] for c in range(4) for r in range(4)]


def frame_bytes(camera, aspect: float, scene, height: int = 1) -> bytes:
    """The FRAME_DTYPE bytes of ``scene`` seen by ``camera`` at ``aspect`` (width / height),
    in a frame ``height`` pixels high.

    The same bytes as ``frame_uniforms(...).tobytes()`` (tested), packed without numpy
    records: a frame calls this, and the window's frame time is mostly Python.
    """
    projection = camera.projection(aspect)
    view_proj = (projection @ camera.view()).tolist()
    sky_view_proj = (projection @ camera.sky_view()).tolist()
    middle, tail = _scene_parts(scene)
    pixel_angle = 2.0 / (float(projection[1, 1]) * max(height, 1))
    return b"".join(
        (
            _CAMERA_PART.pack(
                *_column_major(view_proj), *_column_major(sky_view_proj), *camera.eye, 1.0
            ),
            middle,
            _LENS_PART.pack(pixel_angle, camera.near, camera.far),
            tail,
        )
    )


def sphere_instances(spheres, materials) -> np.ndarray:
    """One SPHERE_INSTANCE_DTYPE record per sphere, with the given (N, 4) materials."""
    instances = np.zeros(len(spheres), SPHERE_INSTANCE_DTYPE)
    instances["center_radius"] = [(*s.center, s.radius) for s in spheres]
    instances["material"] = materials
    instances["roughness"] = [s.roughness for s in spheres]
    return instances


TONE_MAP_FRAME_BYTES = 16  # the tone map's vec4u (shaders/tonemap.wgsl tone_frame)


def tone_map_bytes(time: float, still: bool = False) -> bytes:
    """The tone map's uniform for the frame at ``time``: its key, the bits of the time as
    float32, which the dither's noise hashes with each pixel (the same frame, the same
    noise; ``still``, a plan drawn on demand: 0, one noise whatever the time), then three
    zero words."""
    key = 0 if still else struct.unpack("<I", struct.pack("<f", time))[0]
    return struct.pack("<4I", key, 0, 0, 0)
