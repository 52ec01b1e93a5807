"""The numpy uniform dtype mirrors the WGSL struct (WGSL's alignment rules)."""

import math
import re

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from wgpu_skybox import Camera
from wgpu_skybox.gpu.wgsl import shader_folder
from wgpu_skybox.model.scene_file import load_scene
from wgpu_skybox.plan.uniforms import (
    FRAME_DTYPE,
    SPHERE_INSTANCE_DTYPE,
    frame_bytes,
    frame_uniforms,
)

from helpers import REPO

# In `make test-quick` (the representative subset), as well as in `make test`.
pytestmark = pytest.mark.quick

# (align, size) from the WGSL specification's memory layout table.
WGSL_LAYOUT = {
    "f32": (4, 4),
    "vec2f": (8, 8),
    "vec3f": (16, 12),
    "vec4f": (16, 16),
    "mat4x4f": (16, 64),
}


def wgsl_struct_layout(source: str, name: str):
    body = re.search(r"struct\s+" + name + r"\s*\{(.*?)\};", source, re.S)[1]
    fields = re.findall(r"(\w+)\s*:\s*(\w+)\s*,", re.sub(r"//.*", "", body))
    offset, struct_align, layout = 0, 0, {}
    for field, kind in fields:
        align, size = WGSL_LAYOUT[kind]
        offset = (offset + align - 1) // align * align
        layout[field] = offset
        offset += size
        struct_align = max(struct_align, align)
    size = (offset + struct_align - 1) // struct_align * struct_align
    return layout, size


def test_frame_dtype_matches_the_wgsl_struct():
    source = (shader_folder() / "common.wgsl").read_text()
    layout, size = wgsl_struct_layout(source, "Frame")
    assert list(layout) == list(FRAME_DTYPE.names)
    assert {n: FRAME_DTYPE.fields[n][1] for n in FRAME_DTYPE.names} == layout
    assert FRAME_DTYPE.itemsize == size


def test_sphere_instance_dtype_matches_the_vertex_attributes():
    source = (shader_folder() / "sphere.wgsl").read_text()
    body = re.search(r"struct\s+SphereInstance\s*\{(.*?)\};", source, re.S)[1]
    attributes = re.findall(r"@location\((\d+)\)\s+(\w+)\s*:\s*(\w+)", body)
    assert [name for _, name, _ in attributes] == list(SPHERE_INSTANCE_DTYPE.names)
    offset = 0
    for _, name, kind in attributes:
        assert SPHERE_INSTANCE_DTYPE.fields[name][1] == offset
        offset += WGSL_LAYOUT[kind][1]
    assert SPHERE_INSTANCE_DTYPE.itemsize == offset


def test_matrices_are_stored_column_major():
    m = np.arange(16.0).reshape(4, 4)
    frame = frame_uniforms(m, m, (1, 2, 3), (0, 1, 0))
    flat = np.frombuffer(frame.tobytes(), np.float32)
    # WGSL reads column 0 first: m[0,0], m[1,0], m[2,0], m[3,0].
    np.testing.assert_array_equal(flat[:4], m[:, 0])
    np.testing.assert_array_equal(flat[32:36], [1, 2, 3, 1])


@settings(max_examples=150, deadline=None)
@given(
    eye=st.tuples(*[st.floats(-9.9e5, 9.9e5)] * 3),
    offset=st.tuples(*[st.floats(-1e3, 1e3)] * 3),
    fov=st.floats(0.01, 179.99),
    aspect=st.floats(1e-3, 1e3),
    height=st.integers(1, 16384),
    scene_name=st.sampled_from(["seed", "night", "still-life", "mirror"]),
)
def test_frame_bytes_are_the_numpy_record(eye, offset, fov, aspect, height, scene_name):
    # frame_bytes packs the record by hand (a frame calls it); it must be the
    # FRAME_DTYPE record that frame_uniforms fills, byte for byte.
    target = tuple(e + o for e, o in zip(eye, offset))
    assume(math.dist(eye, target) > 1e-6 * (1 + max(map(abs, eye))))
    camera = Camera(eye=eye, target=target, fov=fov)
    scene = load_scene(REPO / "docs" / "scenes" / f"{scene_name}.toml")
    projection = camera.projection(aspect)
    expected = frame_uniforms(
        view_proj=projection @ camera.view(),
        sky_view_proj=projection @ camera.sky_view(),
        eye=camera.eye,
        sun=scene.sun,
        background=scene.background,
        floor=scene.floor,
        pixel_angle=2.0 / (projection[1, 1] * height),
        near=camera.near,
        far=camera.far,
    ).tobytes()
    assert frame_bytes(camera, aspect, scene, height) == expected
