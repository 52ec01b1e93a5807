"""Building the atmosphere's sky on the GPU: the plan's compute passes, run as they are.

Every pipeline, LUT and buffer is made once from the AtmospherePlan; ``encode`` records
the passes, ``encode_sky`` only the sun's (the cube's bake), which is all a moving sun
re-runs: the LUTs do not depend on it.
"""

from __future__ import annotations

import numpy as np
import wgpu

from .atmosphere import LUT_FORMAT, SUN_OFFSET, parameter_block, sun_direction
from .irradiance import SUN_LIGHT_BYTES
from .wgsl import joined_source


class AtmosphereBaker:
    """The atmosphere's passes for one plan (``cube.atmosphere``) and cube format."""

    def __init__(self, device, cube):
        self.device, self.cube = device, cube
        self.plan = cube.atmosphere
        self.model = self.plan.model
        self.parameters = device.create_buffer(
            label="atmosphere parameters",
            size=parameter_block(self.model).nbytes,
            usage=wgpu.BufferUsage.UNIFORM | wgpu.BufferUsage.COPY_DST,
        )
        self.grid = device.create_buffer(
            label="atmosphere cube grid",
            size=32,
            usage=wgpu.BufferUsage.UNIFORM | wgpu.BufferUsage.COPY_DST,
        )
        # The sun as a light (direction, then its light through the air), which the bake
        # writes and the irradiance projection reads: SUN_LIGHT_BYTES.
        self.sun_light = device.create_buffer(
            label="atmosphere sun light", size=SUN_LIGHT_BYTES, usage=wgpu.BufferUsage.STORAGE
        )
        self.sampler = device.create_sampler(
            label="atmosphere LUT sampler", mag_filter="linear", min_filter="linear"
        )
        self.luts = {
            p.target: device.create_texture(
                label=f"atmosphere {p.name}",
                size=(*p.size, 1),
                format=LUT_FORMAT,
                usage=wgpu.TextureUsage.STORAGE_BINDING | wgpu.TextureUsage.TEXTURE_BINDING,
            )
            for p in self.plan.luts
        }
        self.pipelines = [self._pipeline(p) for p in self.plan.passes]
        self._bind_groups = {}
        self.write_sun(self.model.sun)
        self.write_grid(cube.size)

    def _pipeline(self, planned):
        module = self.device.create_shader_module(
            label=f"atmosphere {planned.name} shader",
            code=joined_source(planned.shader, self.cube.format),
        )
        return self.device.create_compute_pipeline(
            label=f"atmosphere {planned.name} pipeline",
            layout="auto",
            compute={
                "module": module,
                "entry_point": planned.entry,
                "constants": dict(planned.constants),
            },
        )

    def write_sun(self, sun) -> None:
        """Set the sun's direction (unit, towards it) for the next ``encode_sky``."""
        block = parameter_block(self.model)
        block[SUN_OFFSET : SUN_OFFSET + 3] = sun
        self.device.queue.write_buffer(self.parameters, 0, block)

    def write_sun_angles(self, elevation: float, azimuth: float) -> None:
        """Set the sun by its elevation and azimuth in degrees (atmosphere.sun_direction)."""
        self.write_sun(sun_direction(elevation, azimuth))

    def _entries(self, planned, texture):
        """The bind group the plan names for ``planned``, writing ``texture``'s level 0."""
        resources = {
            "parameters": lambda: {"buffer": self.parameters},
            "grid": lambda: {"buffer": self.grid},
            "sun light": lambda: {"buffer": self.sun_light},
            "sampler": lambda: self.sampler,
            "lut out": lambda: self.luts[planned.target].create_view(),
            "transmittance": lambda: self.luts["transmittance"].create_view(),
            "multiscatter": lambda: self.luts["multiscatter"].create_view(),
            "faces": lambda: texture.create_view(
                label="atmosphere cube storage view",
                dimension="2d-array",
                base_mip_level=0,
                mip_level_count=1,
                array_layer_count=6,
            ),
        }
        return [{"binding": b, "resource": resources[name]()} for b, name in planned.bindings]

    def _encode_pass(self, encoder, index: int, texture, timestamp_writes=None) -> None:
        planned, pipeline = self.plan.passes[index], self.pipelines[index]
        key = (index, texture)  # made once for each texture it writes
        bind_group = self._bind_groups.get(key)
        if bind_group is None:
            bind_group = self._bind_groups[key] = self.device.create_bind_group(
                label=f"atmosphere {planned.name} bind group",
                layout=pipeline.get_bind_group_layout(0),
                entries=self._entries(planned, texture),
            )
        compute = encoder.begin_compute_pass(
            label=f"atmosphere {planned.name}", timestamp_writes=timestamp_writes
        )
        compute.set_pipeline(pipeline)
        compute.set_bind_group(0, bind_group)
        width, height = planned.size
        compute.dispatch_workgroups((width + 7) // 8, (height + 7) // 8, 1)
        compute.end()

    def encode(self, encoder, texture, timestamp_writes=None) -> None:
        """Record every pass of the plan: the LUTs, then the bake into ``texture``
        (6 layers, storage usage). ``timestamp_writes``: one per pass, or None."""
        for index in range(len(self.plan.passes)):
            writes = timestamp_writes[index] if timestamp_writes else None
            self._encode_pass(encoder, index, texture, writes)

    def encode_sky(self, encoder, texture) -> None:
        """Record only the passes that depend on the sun (the cube's bake)."""
        for index, planned in enumerate(self.plan.passes):
            if planned.sun:
                self._encode_pass(encoder, index, texture)

    def write_grid(self, size: int) -> None:
        """The cube face size the bake runs over (cube_grid.wgsl's params)."""
        grid = np.zeros(8, np.float32)
        grid[4:5] = np.array([size], np.uint32).view(np.float32)
        self.device.queue.write_buffer(self.grid, 0, grid)
