"""The sky's irradiance for diffuse surfaces: order-2 spherical harmonics of the cube,
projected on the GPU (shaders/irradiance.wgsl) into a storage buffer the floor and
sphere shaders read (shaders/irradiance_sh.wgsl). Built only when a surface is diffuse.
The atmosphere's sun is kept out of the harmonics and beside them as a light of its own.
"""

from __future__ import annotations

import numpy as np

from ..plan.irradiance_layout import IRRADIANCE_GROUP as _GROUP
from ..plan.irradiance_layout import PARTIAL_BYTES, SUN_LIGHT_BYTES
from .wgsl import shader_source


class IrradianceProjection:
    """Compiled once; ``encode`` records the projection of a cube into a buffer."""

    def __init__(self, device):
        import wgpu  # here, not at the top: the sizes below are read without a device

        self.device = device
        module = device.create_shader_module(
            label="sky irradiance shader", code=shader_source("cube_grid", "irradiance")
        )
        self.partials_pipeline, self.total_pipeline = (
            device.create_compute_pipeline(
                label=f"sky irradiance {name} pipeline",
                layout="auto",
                compute={"module": module, "entry_point": f"cs_irradiance_{name}"},
            )
            for name in ("partials", "total")
        )
        # The sun light of a sky without one (every sky but the atmosphere): nothing.
        self.no_sun = device.create_buffer(
            label="sky irradiance no sun", size=SUN_LIGHT_BYTES, usage=wgpu.BufferUsage.STORAGE
        )

    def encode(self, encoder, faces_view, size: int, harmonics_buffer, sun_light=None) -> None:
        """Record the projection of ``faces_view`` (a 2d-array view of the six layers'
        level 0, sampled as linear light) into ``harmonics_buffer``; ``sun_light``: the
        atmosphere bake's buffer of its sun, taken out of the harmonics (None: no sun)."""
        import wgpu

        groups = -(-size // _GROUP)
        params = np.zeros(8, np.float32)
        params[4:5] = np.array([size], np.uint32).view(np.float32)
        grid = self.device.create_buffer_with_data(
            label="sky irradiance grid", data=params, usage=wgpu.BufferUsage.UNIFORM
        )
        partials = self.device.create_buffer(
            label="sky irradiance partial sums",
            size=groups * groups * PARTIAL_BYTES,
            usage=wgpu.BufferUsage.STORAGE,
        )
        first = self.device.create_bind_group(
            label="sky irradiance partials bind group",
            layout=self.partials_pipeline.get_bind_group_layout(0),
            entries=[
                {"binding": 0, "resource": {"buffer": grid}},
                {"binding": 4, "resource": faces_view},
                {"binding": 5, "resource": {"buffer": partials}},
            ],
        )
        second = self.device.create_bind_group(
            label="sky irradiance total bind group",
            layout=self.total_pipeline.get_bind_group_layout(0),
            entries=[
                {"binding": 5, "resource": {"buffer": partials}},
                {"binding": 6, "resource": {"buffer": harmonics_buffer}},
                {"binding": 7, "resource": {"buffer": sun_light or self.no_sun}},
            ],
        )
        compute = encoder.begin_compute_pass(label="sky irradiance pass")
        compute.set_pipeline(self.partials_pipeline)
        compute.set_bind_group(0, first)
        compute.dispatch_workgroups(groups, groups, 1)
        compute.set_pipeline(self.total_pipeline)
        compute.set_bind_group(0, second)
        compute.dispatch_workgroups(1, 1, 1)
        compute.end()
