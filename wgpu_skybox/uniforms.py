"""GPU data layouts, written once as numpy dtypes beside their WGSL structs.

``FRAME_DTYPE`` must match ``struct Frame`` in ``shaders/common.wgsl`` and
``SPHERE_INSTANCE_DTYPE`` the instance attributes of ``shaders/sphere.wgsl``
(tests check sizes and offsets). Matrices are stored column-major, as WGSL reads them.
"""

from __future__ import annotations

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
        ],
        "formats": [_MAT4, _MAT4, _VEC4, _VEC4, _VEC4, "<3f4"] + ["<f4"] * 6,
        "offsets": [0, 64, 128, 144, 160, 176, 188, 192, 196, 200, 204, 208],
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
    view_proj, sky_view_proj, eye, sun, background=(0, 0, 0), floor=None, pixel_angle=0.0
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
    if floor is not None:
        frame["floor_tint"] = floor.tint
        frame["floor_half_size"] = floor.half_size
        frame["floor_light"] = floor.light
        frame["floor_dark"] = floor.dark
        frame["floor_cell_size"] = floor.cell_size
        frame["floor_reflection"] = floor.reflection
    return frame


def frame_bytes(camera, aspect: float, scene, height: int = 1) -> bytes:
    """The FRAME_DTYPE bytes of ``scene`` seen by ``camera`` at ``aspect`` (width / height),
    in a frame ``height`` pixels high."""
    projection = camera.projection(aspect)
    return frame_uniforms(
        view_proj=projection @ camera.view(),
        sky_view_proj=projection @ camera.sky_view(),
        eye=camera.eye,
        sun=scene.sun,
        background=scene.background,
        floor=scene.floor,
        pixel_angle=2.0 / (projection[1, 1] * max(height, 1)),
    ).tobytes()


def sphere_instances(spheres, materials) -> np.ndarray:
    """One SPHERE_INSTANCE_DTYPE record per sphere, with the given (N, 4) materials."""
    instances = np.zeros(len(spheres), SPHERE_INSTANCE_DTYPE)
    instances["center_radius"] = [(*s.center, s.radius) for s in spheres]
    instances["material"] = materials
    instances["roughness"] = [s.roughness for s in spheres]
    return instances
