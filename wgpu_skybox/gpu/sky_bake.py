"""Baking the sky on the GPU: a compute pass writing all six layers at once."""

from __future__ import annotations

import numpy as np
import wgpu

from ..skies.images import texels_of
from ..skies.procedural import normalize_sun
from ..skies.texels import mip_size
from .cube_texture import SRGB_FORMAT, as_srgb, create_cube_texture, cube_view
from .wgsl import STORAGE_FORMATS, compute_source


class GPUBaker:
    """Compiled once per (format, quantisation, sun edge); ``bake`` then only dispatches.

    The format and quantisation come checked from RenderSettings.
    """

    def __init__(
        self,
        device,
        texel_format: str = "rgba8unorm",
        quantize: str = "truncate",
        sun_edge: str = "step",
    ):
        self.device = device
        self.texel_format = texel_format
        module = device.create_shader_module(
            label="sky bake shader", code=compute_source("bake", texel_format)
        )
        self.pipeline = device.create_compute_pipeline(
            label=f"sky bake pipeline ({texel_format}, {quantize})",
            layout="auto",
            compute={
                "module": module,
                "entry_point": "cs_bake",
                "constants": {
                    "truncate": int(quantize == "truncate"),
                    "sun_coverage": int(sun_edge == "coverage"),
                    "texel_kind": STORAGE_FORMATS.index(texel_format),
                },
            },
        )
        self.params = device.create_buffer(
            label="sky bake parameters",
            size=32,
            usage=wgpu.BufferUsage.UNIFORM | wgpu.BufferUsage.COPY_DST,
        )

    def encode(self, encoder, texture, sun, timestamp_writes=None) -> None:
        """Record the bake of the sky into ``texture`` (6 layers, storage usage)."""
        size = texture.size[0]
        params = np.zeros(8, np.float32)
        params[:3] = normalize_sun(sun)
        params[4:5] = np.array([size], np.uint32).view(np.float32)
        self.device.queue.write_buffer(self.params, 0, params)
        storage = texture.create_view(
            label="sky bake storage view", dimension="2d-array", array_layer_count=6
        )
        bind_group = self.device.create_bind_group(
            label="sky bake bind group",
            layout=self.pipeline.get_bind_group_layout(0),
            entries=[
                {"binding": 0, "resource": {"buffer": self.params}},
                {"binding": 9, "resource": storage},
            ],
        )
        compute = encoder.begin_compute_pass(
            label="sky bake pass", timestamp_writes=timestamp_writes
        )
        compute.set_pipeline(self.pipeline)
        compute.set_bind_group(0, bind_group)
        groups = (size + 7) // 8
        compute.dispatch_workgroups(groups, groups, 1)  # each invocation: six faces
        compute.end()

    def bake(self, size: int, sun, label: str = "sky cube texture"):
        """A new cube texture with the sky baked into it; returns (texture, view)."""
        texture = create_cube_texture(self.device, size, self.texel_format, label)
        encoder = self.device.create_command_encoder(label="sky bake encoder")
        self.encode(encoder, texture, sun)
        self.device.queue.submit([encoder.finish()])
        return texture, cube_view(texture, f"{label} cube view")


def _linear_sampler(device, label: str, around: str = "clamp-to-edge"):
    """Linear filtering, clamped to the edge except ``around`` (u's address mode)."""
    return device.create_sampler(
        label=label,
        mag_filter="linear",
        min_filter="linear",
        address_mode_u=around,
        address_mode_v="clamp-to-edge",
        address_mode_w="clamp-to-edge",
    )


def _compute_pipeline(device, label: str, shader: str, texel_format: str, srgb: bool = False):
    """The compute pipeline of ``shaders/<shader>.wgsl`` writing ``texel_format``
    (wgsl.compute_source), entry point ``cs_<shader>``; ``srgb``: stored encoded."""
    module = device.create_shader_module(
        label=f"{label} shader", code=compute_source(shader, texel_format)
    )
    return device.create_compute_pipeline(
        label=f"{label} pipeline ({texel_format})",
        layout="auto",
        compute={
            "module": module,
            "entry_point": f"cs_{shader}",
            "constants": {"store_srgb": int(srgb)},
        },
    )


class PanoramaConverter:
    """An equirectangular panorama to a cube map, by a compute pass: HxWx3 uint8 into
    rgba8unorm, or float32 (HDR) into rgba16float or rgba32float.

    ``srgb``: the 8-bit panorama holds display values, sampled through an sRGB view
    (decoded to linear light before filtering) and stored encoded again.
    """

    def __init__(self, device, texel_format: str = "rgba8unorm", srgb: bool = False):
        self.device, self.texel_format, self.srgb = device, texel_format, srgb
        self.pipeline = _compute_pipeline(
            device, "panorama conversion", "equirect", texel_format, srgb
        )
        # Around the horizon the panorama's seam is not an edge: it repeats in u.
        self.sampler = _linear_sampler(device, "panorama sampler", around="repeat")

    def convert(self, panorama: np.ndarray, size: int, label: str = "sky cube texture"):
        """A new cube texture of face ``size`` in the converter's format; returns
        (texture, view)."""
        height, width = panorama.shape[:2]
        source_format = SRGB_FORMAT if self.srgb else self.texel_format
        source = self.device.create_texture(
            label="panorama texture",
            size=(width, height, 1),
            format=source_format,
            usage=wgpu.TextureUsage.TEXTURE_BINDING | wgpu.TextureUsage.COPY_DST,
        )
        texels = texels_of(panorama, self.texel_format)
        self.device.queue.write_texture(
            {"texture": source, "origin": (0, 0, 0), "mip_level": 0},
            texels,
            {"offset": 0, "bytes_per_row": width * texels.itemsize * 4, "rows_per_image": height},
            (width, height, 1),
        )
        texture = create_cube_texture(self.device, size, self.texel_format, label)
        params = np.zeros(8, np.float32)
        params[4:5] = np.array([size], np.uint32).view(np.float32)
        uniform = self.device.create_buffer_with_data(
            label="panorama conversion parameters", data=params, usage=wgpu.BufferUsage.UNIFORM
        )
        layout = self.pipeline.get_bind_group_layout(0)
        bind_group = self.device.create_bind_group(
            label="panorama conversion bind group",
            layout=layout,
            entries=[
                {"binding": 0, "resource": {"buffer": uniform}},
                {
                    "binding": 9,
                    "resource": texture.create_view(dimension="2d-array", array_layer_count=6),
                },
                {"binding": 4, "resource": source.create_view()},
                {"binding": 5, "resource": self.sampler},
            ],
        )
        encoder = self.device.create_command_encoder(label="panorama conversion encoder")
        compute = encoder.begin_compute_pass(label="panorama conversion pass")
        compute.set_pipeline(self.pipeline)
        compute.set_bind_group(0, bind_group)
        groups = (size + 7) // 8
        compute.dispatch_workgroups(groups, groups, 1)
        compute.end()
        self.device.queue.submit([encoder.finish()])
        if self.srgb:  # stored encoded: sampled through the sRGB format from now on
            return as_srgb(self.device, texture, label)
        return texture, cube_view(texture, f"{label} cube view")


class Prefilter:
    """The GGX-prefiltered mip chain of a cube texture, level 0 its source, by compute
    passes (one a level): level k holds roughness k / (levels - 1).

    ``srgb``: an 8-bit cube of display values, read through an sRGB view so each lobe
    averages linear light, and stored encoded again.
    """

    def __init__(self, device, texel_format: str = "rgba8unorm", srgb: bool = False):
        self.device, self.texel_format, self.srgb = device, texel_format, srgb
        self.pipeline = _compute_pipeline(device, "sky prefilter", "prefilter", texel_format, srgb)
        self.sampler = _linear_sampler(device, "sky prefilter sampler")

    def encode(self, encoder, texture, samples: int, source_texture=None) -> None:
        """Record the prefilter of every level above 0 of ``texture`` (6 layers), from
        level 0 of ``source_texture`` (``texture`` itself when None; with ``srgb``, the
        same texels in the sRGB format, read as linear light)."""
        levels = texture.mip_level_count
        size = texture.size[0]
        source = (source_texture or texture).create_view(
            label="sky prefilter source",
            dimension="cube",
            base_mip_level=0,
            mip_level_count=1,
        )
        for level in range(1, levels):
            n = mip_size(size, level)
            params = np.zeros(8, np.float32)
            params[4:5] = np.array([n], np.uint32).view(np.float32)
            grid = self.device.create_buffer_with_data(
                label="sky prefilter grid", data=params, usage=wgpu.BufferUsage.UNIFORM
            )
            lobe = np.array([level / (levels - 1), 0, 0, 0], np.float32)
            lobe[1:2] = np.array([samples], np.uint32).view(np.float32)
            lobe_buffer = self.device.create_buffer_with_data(
                label="sky prefilter lobe", data=lobe, usage=wgpu.BufferUsage.UNIFORM
            )
            target = texture.create_view(
                label=f"sky prefilter level {level}",
                dimension="2d-array",
                base_mip_level=level,
                mip_level_count=1,
                array_layer_count=6,
            )
            bind_group = self.device.create_bind_group(
                label=f"sky prefilter level {level} bind group",
                layout=self.pipeline.get_bind_group_layout(0),
                entries=[
                    {"binding": 0, "resource": {"buffer": grid}},
                    {"binding": 9, "resource": target},
                    {"binding": 6, "resource": {"buffer": lobe_buffer}},
                    {"binding": 7, "resource": source},
                    {"binding": 8, "resource": self.sampler},
                ],
            )
            compute = encoder.begin_compute_pass(label=f"sky prefilter level {level}")
            compute.set_pipeline(self.pipeline)
            compute.set_bind_group(0, bind_group)
            groups = (n + 7) // 8
            compute.dispatch_workgroups(groups, groups, 6)  # z: the face
            compute.end()
