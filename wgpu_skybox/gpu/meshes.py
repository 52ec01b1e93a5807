"""Meshes on the GPU: a vertex and an index buffer each (their layouts are data:
pipeline_state.py)."""

from __future__ import annotations

import numpy as np
import wgpu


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
