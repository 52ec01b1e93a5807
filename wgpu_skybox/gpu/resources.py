"""What every pass draws with: the device, the formats, bind group layouts, meshes and
pipelines, all made from the render plan's data (never from the scene or the settings).

One ``SharedResources`` belongs to one SceneRenderer. The executor and the probes get it
(not the renderer), so drawing code never calls back into the renderer.
"""

from __future__ import annotations

import numpy as np
import wgpu

from ..model.geometry import mesh_data
from ..plan.irradiance_layout import IRRADIANCE_BYTES
from ..plan.uniforms import FRAME_DTYPE, SPHERE_INSTANCE_DTYPE
from .cube_texture import create_sky_sampler
from .meshes import Mesh
from .render_stats import RenderStats
from .wgsl import shader_source


def create_environment_layout(device, filterable: bool = True, beside=()):
    """Group 1: a cube texture and its sampler (the sky, or a sphere's probe), and the
    textures ``beside`` it (plan.environment_beside: (binding, resource, dimension))."""
    sample_type = "float" if filterable else "unfilterable-float"
    entries = [
        {
            "binding": 0,
            "visibility": wgpu.ShaderStage.FRAGMENT,
            "texture": {"sample_type": sample_type, "view_dimension": "cube"},
        },
        {
            "binding": 1,
            "visibility": wgpu.ShaderStage.FRAGMENT,
            "sampler": {"type": "filtering" if filterable else "non-filtering"},
        },
    ]
    for binding, _, dimension in beside:
        entries.append(
            {
                "binding": binding,
                "visibility": wgpu.ShaderStage.FRAGMENT,
                "texture": {"sample_type": sample_type, "view_dimension": dimension},
            }
        )
    return device.create_bind_group_layout(label="environment bind group layout", entries=entries)


class SharedResources:
    """The device-side objects all passes share, each created once."""

    def __init__(self, device, color_format: str, plan, stats: RenderStats):
        self.device = device
        self.plan = plan
        self.target_format = color_format  # what the frame is finally drawn into
        # What the scene's passes draw in: the target's format, or float for a tone map.
        self.color_format = plan.scene_format or color_format
        self.stats = stats
        self._pipelines: dict[tuple, object] = {}
        frame_entries = [
            {
                "binding": 0,
                "visibility": wgpu.ShaderStage.VERTEX | wgpu.ShaderStage.FRAGMENT,
                "buffer": {"type": "uniform"},
            }
        ]
        # The sky's irradiance (nine harmonics), only for a scene with diffuse surfaces.
        self.irradiance_buffer = None
        if plan.cubemap is not None and plan.cubemap.irradiance:
            self.irradiance_buffer = device.create_buffer(
                label="sky irradiance harmonics",
                size=IRRADIANCE_BYTES,
                # read back by the tests, written by the accuracy study's reference
                usage=wgpu.BufferUsage.STORAGE
                | wgpu.BufferUsage.COPY_SRC
                | wgpu.BufferUsage.COPY_DST,
            )
            frame_entries.append(
                {
                    "binding": 1,
                    # the sun pass places its triangle by the sun these words hold
                    "visibility": wgpu.ShaderStage.VERTEX | wgpu.ShaderStage.FRAGMENT,
                    "buffer": {"type": "read-only-storage"},
                }
            )
        # The spheres' centres and radii, for their shadows where the plan has them.
        self.shadow_buffer = None
        if plan.shadows:
            spheres = np.array([(*s.center, s.radius) for s in plan.spheres], np.float32)
            self.shadow_buffer = device.create_buffer_with_data(
                label="sphere shadow buffer", data=spheres, usage=wgpu.BufferUsage.STORAGE
            )
            frame_entries.append(
                {
                    "binding": 2,
                    "visibility": wgpu.ShaderStage.FRAGMENT,
                    "buffer": {"type": "read-only-storage"},
                }
            )
        self.frame_layout = device.create_bind_group_layout(
            label="frame bind group layout", entries=frame_entries
        )
        self.environment_layout = self.sampler = None
        self.beside_views: dict = {}
        if any(p.environment == "cube" for p in plan.passes):
            fmt = plan.cubemap.format if plan.cubemap else "rgba8unorm"
            filterable = fmt != "rgba32float" or "float32-filterable" in device.features
            self.environment_layout = create_environment_layout(
                device, filterable, plan.environment_beside
            )
            self.sampler = create_sky_sampler(device, linear=filterable)
        self.instance_buffer = None
        if plan.spheres:
            self.instance_buffer = device.create_buffer(
                label="sphere instance buffer",
                size=SPHERE_INSTANCE_DTYPE.itemsize * len(plan.spheres),
                usage=wgpu.BufferUsage.VERTEX | wgpu.BufferUsage.COPY_DST,
            )
        # The meshes the plan's draws name, each made once.
        named = {draw.mesh for p in plan.passes for draw in p.draws} - {"fullscreen"}
        self.meshes = {name: Mesh(device, name, *mesh_data(name, plan)) for name in sorted(named)}

    def frame_binding(self, label: str):
        """A uniform buffer for FRAME_DTYPE and its group-0 bind group."""
        buffer = self.device.create_buffer(
            label=f"{label} uniform buffer",
            size=FRAME_DTYPE.itemsize,
            usage=wgpu.BufferUsage.UNIFORM | wgpu.BufferUsage.COPY_DST,
        )
        entries = [{"binding": 0, "resource": {"buffer": buffer}}]
        if self.irradiance_buffer is not None:
            entries.append({"binding": 1, "resource": {"buffer": self.irradiance_buffer}})
        if self.shadow_buffer is not None:
            entries.append({"binding": 2, "resource": {"buffer": self.shadow_buffer}})
        bind_group = self.device.create_bind_group(
            label=f"{label} bind group", layout=self.frame_layout, entries=entries
        )
        return buffer, bind_group

    def take_sky_build(self, builder) -> None:
        """Views of what group 1 binds beside the sampled cube, from the sky's build."""
        for _, name, dimension in self.plan.environment_beside:
            texture = builder.texture(name)
            if dimension == "cube":
                view = texture.create_view(label=name, dimension="cube", array_layer_count=6)
            else:
                view = texture.create_view(label=name)
            self.beside_views[name] = view

    def environment_binding(self, cube_view, label: str, own: bool = False):
        """A group-1 bind group sampling ``cube_view``, and the views beside it
        (take_sky_build); a probe's cube (``own``), whose shaders read no radiance chain,
        binds itself in the chain's place."""
        entries = [
            {"binding": 0, "resource": cube_view},
            {"binding": 1, "resource": self.sampler},
        ]
        for binding, resource, dimension in self.plan.environment_beside:
            view = cube_view if own and dimension == "cube" else self.beside_views[resource]
            entries.append({"binding": binding, "resource": view})
        return self.device.create_bind_group(
            label=f"{label} bind group", layout=self.environment_layout, entries=entries
        )

    def pipeline(self, plan, cull: str | None = None):
        """The render pipeline of a planned pass, as its state says; identical shaders
        and states share one pipeline.

        ``cull`` (for a pass whose state may cull; None: its usual one): "front" drops
        the sphere mesh's far side (it is wound so that its outside faces are the back
        faces of the "ccw" convention).
        """
        spec = plan.state
        cull = (spec.cull if cull is None else cull) if spec.can_cull else "none"
        key = (plan.shader, spec.vertex, spec.fragment, spec.overlay, cull, spec.constants)
        if key in self._pipelines:
            return self._pipelines[key]
        layouts = [self.frame_layout]
        if plan.environment == "cube":
            layouts.append(self.environment_layout)
        module = self.device.create_shader_module(
            label=f"{plan.pipeline} shader", code=shader_source(*plan.shader)
        )
        self.stats.pipelines_created += 1
        pipeline = self.device.create_render_pipeline(
            label=f"{plan.pipeline} pipeline",
            layout=self.device.create_pipeline_layout(
                label=f"{plan.pipeline} pipeline layout", bind_group_layouts=layouts
            ),
            vertex={"module": module, "entry_point": spec.vertex, "buffers": list(spec.buffers)},
            primitive={"topology": "triangle-list", "cull_mode": cull},
            depth_stencil=spec.depth_stencil,
            multisample={"count": self.plan.msaa},
            fragment={
                "module": module,
                "entry_point": spec.fragment,
                "constants": dict(spec.constants),
                "targets": [
                    {
                        "format": self.color_format,
                        **({"blend": spec.blend_state} if spec.blend else {}),
                    }
                ],
            },
        )
        self._pipelines[key] = pipeline
        return pipeline

    def attachments(self, width: int, height: int, label: str):
        """(depth view, multisample colour view or None) of one size."""
        samples = self.plan.msaa
        depth = self.device.create_texture(
            label=f"{label} depth texture",
            size=(width, height, 1),
            format=self.plan.depth_format,
            usage=wgpu.TextureUsage.RENDER_ATTACHMENT,
            sample_count=samples,
        )
        msaa = None
        if samples > 1:
            colour = self.device.create_texture(
                label=f"{label} multisample colour texture",
                size=(width, height, 1),
                format=self.color_format,
                usage=wgpu.TextureUsage.RENDER_ATTACHMENT,
                sample_count=samples,
            )
            msaa = colour.create_view(label=f"{label} multisample colour view")
        return depth.create_view(label=f"{label} depth view"), msaa

    def begin_pass(self, encoder, view, depth_view, msaa_view, label, timestamp_writes=None):
        """A render pass clearing to the scene's background and depth 1.0."""
        colour = {
            "view": view,
            "clear_value": (*self.plan.clear_colour, 1.0),
            "load_op": "clear",
            "store_op": "store",
        }
        if msaa_view is not None:
            colour.update(view=msaa_view, resolve_target=view, store_op="discard")
        return encoder.begin_render_pass(
            label=label,
            color_attachments=[colour],
            depth_stencil_attachment={
                "view": depth_view,
                "depth_clear_value": 1.0,
                "depth_load_op": "clear",
                "depth_store_op": "discard",
            },
            timestamp_writes=timestamp_writes,
        )
