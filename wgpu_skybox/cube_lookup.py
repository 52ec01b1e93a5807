"""Sampling a cube texture on the GPU along arbitrary directions (a compute pass)."""

from __future__ import annotations

import numpy as np
import wgpu

from .cube_texture import create_sky_sampler
from .shaders import shader_source

_WORKGROUP = 64
# One dispatch dimension holds at most 65535 workgroups.
_MAX_BATCH = 65535 * _WORKGROUP


def sample_cube(device, cube_view, directions, filter: str = "nearest") -> np.ndarray:
    """Sample ``cube_view`` along directions (..., 3); returns float32 (..., 4).

    ``filter`` is "nearest" or "linear"; addressing is clamp-to-edge, as in the renderer.
    """
    d = np.asarray(directions, np.float32)
    shape = d.shape[:-1]
    flat = d.reshape(-1, 3)
    out = np.empty((flat.shape[0], 4), np.float32)
    if filter not in ("nearest", "linear"):
        raise ValueError(f'filter must be "nearest" or "linear", not {filter!r}')
    sampler = create_sky_sampler(device, linear=filter == "linear")
    module = device.create_shader_module(
        label="cube lookup shader", code=shader_source("cube_lookup")
    )
    pipeline = device.create_compute_pipeline(
        label="cube lookup pipeline",
        layout="auto",
        compute={"module": module, "entry_point": "cs_lookup"},
    )
    for start in range(0, flat.shape[0], _MAX_BATCH):
        batch = flat[start : start + _MAX_BATCH]
        padded = np.zeros((batch.shape[0], 4), np.float32)
        padded[:, :3] = batch
        source = device.create_buffer_with_data(
            label="cube lookup directions", data=padded, usage=wgpu.BufferUsage.STORAGE
        )
        result = device.create_buffer(
            label="cube lookup samples",
            size=padded.nbytes,
            usage=wgpu.BufferUsage.STORAGE | wgpu.BufferUsage.COPY_SRC,
        )
        bind_group = device.create_bind_group(
            layout=pipeline.get_bind_group_layout(0),
            entries=[
                {"binding": 0, "resource": cube_view},
                {"binding": 1, "resource": sampler},
                {"binding": 2, "resource": {"buffer": source}},
                {"binding": 3, "resource": {"buffer": result}},
            ],
        )
        encoder = device.create_command_encoder(label="cube lookup encoder")
        compute = encoder.begin_compute_pass(label="cube lookup pass")
        compute.set_pipeline(pipeline)
        compute.set_bind_group(0, bind_group)
        compute.dispatch_workgroups((batch.shape[0] + _WORKGROUP - 1) // _WORKGROUP)
        compute.end()
        device.queue.submit([encoder.finish()])
        data = device.queue.read_buffer(result)
        out[start : start + batch.shape[0]] = np.frombuffer(data, np.float32).reshape(-1, 4)
    return out.reshape(*shape, 4)
