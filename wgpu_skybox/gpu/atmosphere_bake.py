"""Building the atmosphere's sky on the GPU: the plan's compute passes, run as they are.

Every pipeline, LUT and buffer is made once from the AtmospherePlan; ``run`` runs the
passes (or those named: a moved sun re-runs the cube's bake alone, the LUTs do not
depend on it); ``encode`` records them whole into one encoder (for a timing).

A pass of large settings takes minutes (a 1024 x 1024 multiple-scattering LUT of 1000
steps: 67 billion steps), and a signal cannot end the process while the GPU runs it:
the driver finishes the work first. So ``run`` splits each pass into tiles of at most
STEPS_PER_SUBMIT integration steps, submitted and waited for one at a time; a signal
then raises its exception between two tiles. Every texel is computed as it would be in
one dispatch (the shaders add the tile's origin to the invocation's id), so the texels
are the same bytes.
"""

from __future__ import annotations

import numpy as np
import wgpu

from ..model.atmosphere import LUT_FORMAT, SUN_OFFSET, TILE_OFFSET, parameter_block, sun_direction
from ..plan.irradiance_layout import SUN_LIGHT_BYTES
from .wgsl import joined_source

# The integration steps one submission may take, so that a signal is answered well
# within a second: on one core of lavapipe a tile of them takes 0.05 s in the
# transmittance LUT (measured 45 million steps a second), 0.03 s in the multiple-
# scattering LUT (73 million) and 0.1 s in the sky's bake (20 million; its steps do more).
# A tile is never smaller than one workgroup: in the multiple-scattering LUT at its most
# steps (1000) that is 4.1 million steps, about 0.06 s.
STEPS_PER_SUBMIT = 1 << 21
WORKGROUP = 8  # the passes' workgroups are 8 x 8 texels


def tiles(size, steps_per_texel: int, budget: int = STEPS_PER_SUBMIT) -> list:
    """The (x, y, width, height) tiles a pass over ``size`` texels runs in: whole rows,
    8 at a time, or parts of 8 rows when one row is already over ``budget`` steps; each
    of at most ``budget`` steps (or one workgroup's 64 texels); the whole size in one
    tile when it is within the budget."""
    width, height = size
    texels = max(WORKGROUP**2, budget // max(1, steps_per_texel))
    if texels >= width * height:
        return [(0, 0, width, height)]
    if texels >= WORKGROUP * width:
        rows = texels // width // WORKGROUP * WORKGROUP
        return [(0, y, width, min(rows, height - y)) for y in range(0, height, rows)]
    columns = max(WORKGROUP, texels // WORKGROUP // WORKGROUP * WORKGROUP)
    return [
        (x, y, min(columns, width - x), min(WORKGROUP, height - y))
        for y in range(0, height, WORKGROUP)
        for x in range(0, width, columns)
    ]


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
                usage=wgpu.TextureUsage.STORAGE_BINDING
                | wgpu.TextureUsage.TEXTURE_BINDING
                | wgpu.TextureUsage.COPY_SRC,  # read back by the tests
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
        """Set the sun's direction (unit, towards it) for the next ``run``."""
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

    def _encode_pass(self, encoder, index: int, texture, timestamp_writes=None, tile=None):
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
        width, height = planned.size if tile is None else tile[2:]
        compute.dispatch_workgroups(-(-width // WORKGROUP), -(-height // WORKGROUP), 1)
        compute.end()

    def _write_tile(self, x: int, y: int) -> None:
        """The first texel the next dispatch writes (the shaders' atmosphere.tile_origin)."""
        origin = np.array([x, y], np.uint32)
        self.device.queue.write_buffer(self.parameters, TILE_OFFSET * 4, origin)

    def take(self, plan) -> None:
        """Take a new AtmospherePlan of the same passes (a moved sun): its parameters
        are written for the next ``run``; the LUTs, pipelines and bind groups stay."""
        if plan.passes != self.plan.passes:
            raise ValueError("the atmosphere's passes changed: make a new baker")
        self.plan, self.model = plan, plan.model
        self.write_sun(self.model.sun)

    def run(self, texture, passes=None, budget: int = STEPS_PER_SUBMIT) -> None:
        """Run the plan's passes into ``texture`` (6 layers, storage usage), or only
        those whose names ``passes`` lists: each in its tiles (of ``budget`` steps), one
        submission at a time, waiting for each (see the module's documentation)."""
        queue = self.device.queue
        try:
            for index, planned in enumerate(self.plan.passes):
                if passes is not None and planned.name not in passes:
                    continue
                for tile in tiles(planned.size, planned.steps_per_texel, budget):
                    self._write_tile(*tile[:2])
                    encoder = self.device.create_command_encoder(
                        label=f"atmosphere {planned.name} encoder"
                    )
                    self._encode_pass(encoder, index, texture, tile=tile)
                    queue.submit([encoder.finish()])
                    queue.on_submitted_work_done_sync()
        finally:
            self._write_tile(0, 0)  # ``encode`` dispatches whole passes

    def encode(self, encoder, texture, timestamp_writes=None) -> None:
        """Record every pass of the plan: the LUTs, then the bake into ``texture``
        (6 layers, storage usage). ``timestamp_writes``: one per pass, or None."""
        for index in range(len(self.plan.passes)):
            writes = timestamp_writes[index] if timestamp_writes else None
            self._encode_pass(encoder, index, texture, writes)

    def write_grid(self, size: int) -> None:
        """The cube face size the bake runs over (cube_grid.wgsl's params)."""
        grid = np.zeros(8, np.float32)
        grid[4:5] = np.array([size], np.uint32).view(np.float32)
        self.device.queue.write_buffer(self.grid, 0, grid)
