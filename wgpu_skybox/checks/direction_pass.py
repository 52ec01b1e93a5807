"""A compute pass that maps directions to colours, for checking the GPU against numpy.

Its shaders read ``array<vec4f>`` inputs (directions, or any 3 numbers) at binding k and
write one vec4f each at binding k + 1 of group 0, with a workgroup size of 64; k is the
number of the shader's own resources unless given.
"""

from __future__ import annotations

import numpy as np
import wgpu

from ..gpu.wgsl import joined_source

WORKGROUP = 64
_MAX_BATCH = 65535 * WORKGROUP  # one dispatch dimension holds 65535 workgroups


def map_directions(
    device,
    label: str,
    shaders,
    entry: str,
    resources,
    directions,
    first_binding=None,
    constants=None,
    texel_format="rgba16float",
):
    """Run ``entry`` over directions (..., 3) (or any 4 numbers); returns float32 (..., 4).

    ``shaders`` names the WGSL files to join; ``resources`` are the resources of the
    shader's first bindings (0, 1, ...), in order, or a dict of them by binding; the
    inputs and results take the two bindings from ``first_binding`` (default: right
    after the resources); ``constants``: the pipeline's override constants;
    ``texel_format``: what storage_out.wgsl's TEXEL_FORMAT becomes, if it is joined.
    """
    first = len(resources) if first_binding is None else first_binding
    d = np.asarray(directions, np.float32)
    shape, width = d.shape[:-1], d.shape[-1]
    flat = d.reshape(-1, width)
    code = joined_source(tuple(shaders), texel_format)
    module = device.create_shader_module(label=f"{label} shader", code=code)
    pipeline = device.create_compute_pipeline(
        label=f"{label} pipeline",
        layout="auto",
        compute={"module": module, "entry_point": entry, "constants": constants or {}},
    )
    out = np.empty((flat.shape[0], 4), np.float32)
    for start in range(0, flat.shape[0], _MAX_BATCH):
        batch = np.zeros((min(_MAX_BATCH, flat.shape[0] - start), 4), np.float32)
        batch[:, :width] = flat[start : start + len(batch)]
        source = device.create_buffer_with_data(
            label=f"{label} directions", data=batch, usage=wgpu.BufferUsage.STORAGE
        )
        result = device.create_buffer(
            label=f"{label} results",
            size=batch.nbytes,
            usage=wgpu.BufferUsage.STORAGE | wgpu.BufferUsage.COPY_SRC,
        )
        given = resources.items() if isinstance(resources, dict) else enumerate(resources)
        entries = [{"binding": i, "resource": r} for i, r in given]
        entries += [
            {"binding": first, "resource": {"buffer": source}},
            {"binding": first + 1, "resource": {"buffer": result}},
        ]
        bind_group = device.create_bind_group(
            label=f"{label} bind group", layout=pipeline.get_bind_group_layout(0), entries=entries
        )
        encoder = device.create_command_encoder(label=f"{label} encoder")
        compute = encoder.begin_compute_pass(label=f"{label} pass")
        compute.set_pipeline(pipeline)
        compute.set_bind_group(0, bind_group)
        compute.dispatch_workgroups((len(batch) + WORKGROUP - 1) // WORKGROUP)
        compute.end()
        device.queue.submit([encoder.finish()])
        data = device.queue.read_buffer(result)
        out[start : start + len(batch)] = np.frombuffer(data, np.float32).reshape(-1, 4)
    return out.reshape(*shape, 4)
