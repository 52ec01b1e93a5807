"""Meshes on the GPU: vertex and index buffers, and the vertex layouts the passes use."""

from __future__ import annotations

import numpy as np
import wgpu

from .uniforms import SPHERE_INSTANCE_DTYPE

_ATTRIBUTE_BYTES = {"float32": 4, "float32x2": 8, "float32x3": 12, "float32x4": 16}


def vertex_layout(stride: int, formats, step_mode="vertex", first_location=0) -> dict:
    """A vertex buffer layout of tightly packed attributes at consecutive locations."""
    attributes, offset = [], 0
    for i, fmt in enumerate(formats):
        attributes.append({"format": fmt, "offset": offset, "shader_location": first_location + i})
        offset += _ATTRIBUTE_BYTES[fmt]
    return {"array_stride": stride, "step_mode": step_mode, "attributes": attributes}


POSITION_LAYOUT = vertex_layout(12, ("float32x3",))
CORNER_LAYOUT = vertex_layout(8, ("float32x2",))
SPHERE_INSTANCE_LAYOUT = vertex_layout(
    SPHERE_INSTANCE_DTYPE.itemsize,
    ("float32x4", "float32x4", "float32"),
    "instance",
    first_location=1,
)


class Mesh:
    """A vertex buffer and a uint32 index buffer."""

    def __init__(self, device, name: str, vertices: np.ndarray, indices: np.ndarray):
        self.vertex_buffer = device.create_buffer_with_data(
            label=f"{name} vertex buffer", data=vertices, usage=wgpu.BufferUsage.VERTEX
        )
        self.index_buffer = device.create_buffer_with_data(
            label=f"{name} index buffer", data=indices, usage=wgpu.BufferUsage.INDEX
        )
        self.index_count = int(indices.size)

    def draw(self, render_pass, instances: int = 1, first_instance: int = 0) -> None:
        """Draw ``instances`` instances from ``first_instance`` (buffer slot 0)."""
        render_pass.set_vertex_buffer(0, self.vertex_buffer)
        render_pass.set_index_buffer(self.index_buffer, wgpu.IndexFormat.uint32)
        render_pass.draw_indexed(self.index_count, instances, 0, 0, first_instance)
