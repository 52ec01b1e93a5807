"""The sky's build, run as the plan lists it: one executor for every compute step.

``SkyBuilder`` makes each resource of a SkyBuild once (plan/compute.py), compiles each
pass's pipeline once, and runs the steps in order: uploads of the host's texels,
compute passes, copies. ``run`` takes the names of the steps to run (all, or those a
new plan runs again: plan/changes.py), into the same textures, so every bind group of
them stays valid.

A pass of large settings takes minutes (a 1024 x 1024 multiple-scattering LUT of 1000
steps: 67 billion steps), and a signal cannot end the process while the GPU runs it:
the driver finishes the work first. So a pass with a ``tile_origin`` runs in tiles of
at most STEPS_PER_SUBMIT integration steps, submitted and waited for one at a time; a
signal then raises its exception between two tiles. Every texel is computed as it
would be in one dispatch (the shaders add the tile's origin to the invocation's id),
so the texels are the same bytes.
"""

from __future__ import annotations

import numpy as np
import wgpu

from ..model.atmosphere import TILE_OFFSET
from ..plan.compute import WORKGROUP
from ..skies.texels import mip_size
from .wgsl import joined_source

# The integration steps one submission may take, so that a signal is answered well
# within a second: on one core of lavapipe a tile of them takes 0.05 s in the
# transmittance LUT (measured 45 million steps a second), 0.03 s in the multiple-
# scattering LUT (73 million) and 0.1 s in the sky's bake (20 million; its steps do more).
# A tile is never smaller than one workgroup: in the multiple-scattering LUT at its most
# steps (1000) that is 4.1 million steps, about 0.06 s.
STEPS_PER_SUBMIT = 1 << 21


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


def uniform_words(resource) -> np.ndarray:
    """A uniform's float32 words, its u32 words put in."""
    words = np.array(resource.floats, np.float32)
    for index, value in resource.uints:
        words[index : index + 1] = np.array([value], np.uint32).view(np.float32)
    return words


class SkyBuilder:
    """The resources, pipelines and bind groups of one SkyBuild, and what runs it.

    ``given``: resources the renderer owns (name -> buffer: the frame's irradiance).
    """

    def __init__(self, device, build, given=None):
        self.device, self.build = device, build
        self.resources = dict(given or {})
        stored = {
            b.resource
            for s in build.steps
            if s.step == "compute"
            for b in s.bindings
            if b.view == "storage"
        }
        for resource in build.resources:  # a given one not given: made here, as the rest
            if resource.name not in self.resources:
                self.resources[resource.name] = self._make(resource, resource.name in stored)
        self._modules: dict = {}
        self._pipelines = {s.name: self._pipeline(s) for s in build.steps if s.step == "compute"}
        self._bind_groups = {
            s.name: self._bind_group(s) for s in build.steps if s.step == "compute"
        }

    def _make(self, resource, stored: bool):
        device, label = self.device, resource.name
        if resource.kind in ("cube", "texture"):
            usage = wgpu.TextureUsage.TEXTURE_BINDING | wgpu.TextureUsage.COPY_DST
            usage |= wgpu.TextureUsage.COPY_SRC  # read back by the tests and the export
            if stored:
                usage |= wgpu.TextureUsage.STORAGE_BINDING
            cube = resource.kind == "cube"
            size = (resource.size[0], resource.size[0], 6) if cube else (*resource.size, 1)
            return device.create_texture(
                label=label,
                size=size,
                format=resource.format,
                usage=usage,
                mip_level_count=resource.mip_levels,
            )
        if resource.kind == "uniform":
            buffer = device.create_buffer(
                label=label,
                size=4 * len(resource.floats),
                usage=wgpu.BufferUsage.UNIFORM | wgpu.BufferUsage.COPY_DST,
            )
            device.queue.write_buffer(buffer, 0, uniform_words(resource))
            return buffer
        if resource.kind == "buffer":
            return device.create_buffer(
                label=label,
                size=resource.bytes,
                usage=wgpu.BufferUsage.STORAGE | wgpu.BufferUsage.COPY_SRC,
            )
        return device.create_sampler(
            label=label,
            mag_filter="linear",
            min_filter="linear",
            address_mode_u=resource.around,
            address_mode_v="clamp-to-edge",
            address_mode_w="clamp-to-edge",
        )

    def _pipeline(self, step):
        key = (step.shader, step.storage_format)
        module = self._modules.get(key)
        if module is None:
            module = self._modules[key] = self.device.create_shader_module(
                label=f"{step.name} shader", code=joined_source(*key)
            )
        return self.device.create_compute_pipeline(
            label=f"{step.name} pipeline",
            layout="auto",
            compute={
                "module": module,
                "entry_point": step.entry,
                "constants": dict(step.constants),
            },
        )

    def _view(self, binding):
        resource = self.build.resource(binding.resource)
        value = self.resources[binding.resource]
        view = binding.view
        if view in ("uniform", "buffer in", "buffer out"):
            return {"buffer": value}
        if view == "sampler" or resource.kind == "texture":
            return value if view == "sampler" else value.create_view()
        if view == "cube mips":
            return value.create_view(dimension="cube", array_layer_count=6)
        one_level = {"base_mip_level": binding.level, "mip_level_count": 1}
        if view == "cube":
            return value.create_view(dimension="cube", array_layer_count=6, **one_level)
        # "storage" and "layers": the six faces of one level
        return value.create_view(dimension="2d-array", array_layer_count=6, **one_level)

    def _bind_group(self, step):
        return self.device.create_bind_group(
            label=f"{step.name} bind group",
            layout=self._pipelines[step.name].get_bind_group_layout(0),
            entries=[{"binding": b.binding, "resource": self._view(b)} for b in step.bindings],
        )

    def texture(self, name: str | None = None):
        """A texture of the build (the sampled cube when ``name`` is None)."""
        return self.resources[name or self.build.sampled]

    def take(self, build) -> None:
        """Take a new build of the same steps (plan/changes.py): the uniforms whose words
        changed are written again for the next ``run``."""
        for old, new in zip(self.build.resources, build.resources):
            if old != new and new.kind == "uniform":
                self.device.queue.write_buffer(self.resources[new.name], 0, uniform_words(new))
        self.build = build

    def run(self, names=None, texels=None, budget: int = STEPS_PER_SUBMIT) -> None:
        """Run the steps (or those ``names`` lists), in order: ``texels`` gives each
        upload's host data (its ``source`` -> array); tiled passes each in tiles of
        ``budget`` steps, one submission at a time."""
        encoder = None
        for step in self.build.steps:
            if names is not None and step.name not in names:
                continue
            if step.step == "upload":
                encoder = self._submit(encoder)
                self._upload(step, (texels or {})[step.source])
            elif step.step == "compute" and step.tile_origin:
                encoder = self._submit(encoder)
                self._run_tiled(step, budget)
            else:
                encoder = encoder or self.device.create_command_encoder(label="sky build")
                self._encode(encoder, step)
        self._submit(encoder)

    def encode(self, encoder, names=None, timestamp_writes=None) -> None:
        """Record the compute and copy steps (or those ``names`` lists) whole into
        ``encoder`` (for a timing); ``timestamp_writes``: one a recorded step, or None."""
        recorded = 0
        for step in self.build.steps:
            if step.step == "upload" or (names is not None and step.name not in names):
                continue
            writes = timestamp_writes[recorded] if timestamp_writes else None
            self._encode(encoder, step, writes)
            recorded += 1

    def _submit(self, encoder):
        if encoder is not None:
            self.device.queue.submit([encoder.finish()])
        return None

    def _encode(self, encoder, step, timestamp_writes=None, groups=None) -> None:
        if step.step == "copy":
            source, target = self.resources[step.source], self.resources[step.target]
            size = source.size[0]
            for level in step.levels:
                n = mip_size(size, level)
                encoder.copy_texture_to_texture(
                    {"texture": source, "mip_level": level, "origin": (0, 0, 0)},
                    {"texture": target, "mip_level": level, "origin": (0, 0, 0)},
                    (n, n, 6),
                )
            return
        compute = encoder.begin_compute_pass(label=step.name, timestamp_writes=timestamp_writes)
        compute.set_pipeline(self._pipelines[step.name])
        compute.set_bind_group(0, self._bind_groups[step.name])
        compute.dispatch_workgroups(*(groups or step.workgroups))
        compute.end()

    def _run_tiled(self, step, budget: int) -> None:
        queue, origin = self.device.queue, self.resources[step.tile_origin]
        try:
            for x, y, width, height in tiles(step.size, step.steps_per_texel, budget):
                queue.write_buffer(origin, TILE_OFFSET * 4, np.array([x, y], np.uint32))
                encoder = self.device.create_command_encoder(label=f"{step.name} tile")
                groups = (-(-width // WORKGROUP), -(-height // WORKGROUP), step.layers)
                self._encode(encoder, step, groups=groups)
                queue.submit([encoder.finish()])
                queue.on_submitted_work_done_sync()
        finally:  # ``encode`` dispatches whole passes
            queue.write_buffer(origin, TILE_OFFSET * 4, np.zeros(2, np.uint32))

    def _upload(self, step, texels: np.ndarray) -> None:
        texture = self.resources[step.target]
        texels = np.ascontiguousarray(texels)
        texel = texels.itemsize * 4
        if texture.dimension == "2d" and texture.size[2] == 6:  # a cube's six faces
            size = texture.size[0]
            layout, extent = (size * texel, size), (size, size, 6)
        else:
            width, height = texture.size[:2]
            layout, extent = (width * texel, height), (width, height, 1)
        self.device.queue.write_texture(
            {"texture": texture, "origin": (0, 0, 0), "mip_level": 0},
            texels,
            {"offset": 0, "bytes_per_row": layout[0], "rows_per_image": layout[1]},
            extent,
        )
