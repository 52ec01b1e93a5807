"""The scene renderer: GPU objects created once, a frame writes uniforms and encodes passes.

``SceneRenderer.render(view)`` is the single render path: the window, the snapshot
command and the tests all call it, only the target view differs. What it builds
comes from the render plan (``plan.py``): nothing the plan leaves out is created.
"""

from __future__ import annotations

import time as wallclock

import numpy as np
import wgpu

from .arguments import check_choice, check_instance, check_integer
from .bake import bake_faces
from .camera import Camera
from .cube_texture import create_sky_sampler, texture_bytes, upload_cube
from .geometry import floor_quad, skybox_cube, unit_sphere
from .gpu_bake import GPUBaker
from .materials import material_at
from .memory import check_allocations, check_triangles, frame_allocations, scene_allocations
from .plan import RenderPlan, make_plan
from .probe import SceneProbe
from .scene import SEED_SCENE, Scene
from .settings import SEED_SETTINGS, TEXEL_DTYPES, RenderSettings
from .sky_cache import load_faces, store_faces
from .uniforms import FRAME_DTYPE, SPHERE_INSTANCE_DTYPE, frame_uniforms, sphere_instances
from .wgsl import shader_source

# Colour formats a frame may be drawn into (offscreen, or a window's surface).
COLOR_FORMATS = ("rgba8unorm", "bgra8unorm", "rgba8unorm-srgb", "bgra8unorm-srgb", "rgba16float")


def _vertex_layout(stride: int, formats, step_mode="vertex", first_location=0):
    attributes, offset = [], 0
    for i, fmt in enumerate(formats):
        attributes.append({"format": fmt, "offset": offset, "shader_location": first_location + i})
        offset += {"float32x2": 8, "float32x3": 12, "float32x4": 16}[fmt]
    return {"array_stride": stride, "step_mode": step_mode, "attributes": attributes}


_SPHERE_INSTANCE_LAYOUT = _vertex_layout(
    SPHERE_INSTANCE_DTYPE.itemsize, ("float32x4", "float32x4"), "instance", first_location=1
)
_POSITION_LAYOUT = _vertex_layout(12, ("float32x3",))
_CORNER_LAYOUT = _vertex_layout(8, ("float32x2",))


class _Mesh:
    """A vertex buffer and a uint32 index buffer."""

    def __init__(self, device, name: str, vertices: np.ndarray, indices: np.ndarray):
        self.vertex_buffer = device.create_buffer_with_data(
            label=f"{name} vertex buffer", data=vertices, usage=wgpu.BufferUsage.VERTEX
        )
        self.index_buffer = device.create_buffer_with_data(
            label=f"{name} index buffer", data=indices, usage=wgpu.BufferUsage.INDEX
        )
        self.index_count = int(indices.size)

    def draw(self, pass_encoder, instances: int = 1, first_instance: int = 0) -> None:
        pass_encoder.set_vertex_buffer(0, self.vertex_buffer)
        pass_encoder.set_index_buffer(self.index_buffer, wgpu.IndexFormat.uint32)
        pass_encoder.draw_indexed(self.index_count, instances, 0, 0, first_instance)


def create_environment_layout(device, filterable: bool = True):
    """Group 1: a cube texture and its sampler (the sky, or a sphere's probe)."""
    return device.create_bind_group_layout(
        label="environment bind group layout",
        entries=[
            {
                "binding": 0,
                "visibility": wgpu.ShaderStage.FRAGMENT,
                "texture": {
                    "sample_type": "float" if filterable else "unfilterable-float",
                    "view_dimension": "cube",
                },
            },
            {
                "binding": 1,
                "visibility": wgpu.ShaderStage.FRAGMENT,
                "sampler": {"type": "filtering" if filterable else "non-filtering"},
            },
        ],
    )


class SceneRenderer:
    """Draws a scene into any view of ``color_format``, as its render plan says."""

    def __init__(
        self,
        device,
        color_format: str = "rgba8unorm",
        scene: Scene = SEED_SCENE,
        settings: RenderSettings = SEED_SETTINGS,
        *,
        faces: np.ndarray | None = None,
        use_cache: bool = True,
    ):
        self.device = device
        self.color_format = check_choice(color_format, "color_format", COLOR_FORMATS)
        self.scene = scene
        self.settings = settings
        self.plan: RenderPlan = make_plan(scene, settings)
        limit = device.limits["max-texture-dimension-2d"]
        if self.plan.cubemap is not None and self.plan.cubemap.size > limit:
            raise ValueError(f"the cube map face size must be at most {limit} on this device")
        if faces is not None:
            faces = self._check_faces(faces)
        # Refuse what cannot fit before anything is baked or allocated.
        check_allocations(scene_allocations(self.plan), device)
        check_triangles(self.plan)
        self.draw_skybox = True
        self.pipelines_created = 0
        self.bake_seconds = 0.0
        self.cube_source = None  # "cpu", "gpu", "cache" or "given"
        self.probe_renders = 0
        self.uniform_writes = 0  # buffer writes so far (static scenes write once)
        self._depth_view = None
        self._msaa_view = None
        self._size = (0, 0)
        self._last_frame = None  # the uniform bytes last written
        self._last_materials = None
        self._probes_stale = True
        self._pipelines: dict[tuple, object] = {}

        self.frame_layout = device.create_bind_group_layout(
            label="frame bind group layout",
            entries=[
                {
                    "binding": 0,
                    "visibility": wgpu.ShaderStage.VERTEX | wgpu.ShaderStage.FRAGMENT,
                    "buffer": {"type": "uniform"},
                }
            ],
        )
        self.uniform_buffer, self.frame_bind_group = self.create_frame_binding("frame")
        self.cube_texture = None
        self.environment_bind_group = None
        self.environment_layout = None
        if any(p.environment == "cube" for p in self.plan.passes):
            fmt = self.plan.cubemap.format if self.plan.cubemap else "rgba8unorm"
            filterable = fmt != "rgba32float" or "float32-filterable" in device.features
            self.environment_layout = create_environment_layout(device, filterable)
            self.sampler = create_sky_sampler(device, linear=filterable)
        if self.plan.cubemap is not None:
            self._create_cubemap(faces, use_cache)

        # Spheres in instance order: those reflecting the sky first (one instanced
        # draw), then those with their own probe (one draw each, own cube bound).
        spheres = scene.spheres
        self.sphere_order = [i for i, s in enumerate(spheres) if s.reflects == "sky"]
        self.sphere_order += [i for i, s in enumerate(spheres) if s.reflects == "scene"]
        self._draws = {}
        for plan in self.plan.passes:
            self._create_pass(plan)
        self.probes = [
            SceneProbe(self, instance, spheres[index])
            for instance, index in enumerate(self.sphere_order)
            if spheres[index].reflects == "scene"
        ]

    # -- creation -------------------------------------------------------------------

    def _check_faces(self, faces) -> np.ndarray:
        """Given texels must be exactly what the plan's cube map holds."""
        cube = self.plan.cubemap
        if cube is None:
            raise ValueError("faces were given, but this scene and settings use no cube map")
        check_instance(faces, "faces", np.ndarray)
        shape, dtype = (6, cube.size, cube.size, 4), np.dtype(TEXEL_DTYPES[cube.format])
        if faces.shape != shape or faces.dtype != dtype:
            raise ValueError(
                f"faces must be a {dtype} array of shape {shape} (the scene's face size "
                f"and the settings' {cube.format}), not {faces.dtype} {faces.shape}"
            )
        if dtype.kind == "f" and not np.all(np.isfinite(faces)):
            raise ValueError("faces must hold finite texels (no NaN or infinity)")
        return faces

    def create_frame_binding(self, label: str):
        """A uniform buffer for FRAME_DTYPE and its group-0 bind group."""
        buffer = self.device.create_buffer(
            label=f"{label} uniform buffer",
            size=FRAME_DTYPE.itemsize,
            usage=wgpu.BufferUsage.UNIFORM | wgpu.BufferUsage.COPY_DST,
        )
        bind_group = self.device.create_bind_group(
            label=f"{label} bind group",
            layout=self.frame_layout,
            entries=[{"binding": 0, "resource": {"buffer": buffer}}],
        )
        return buffer, bind_group

    def environment_binding(self, cube_view, label: str):
        """A group-1 bind group sampling ``cube_view``."""
        return self.device.create_bind_group(
            label=f"{label} bind group",
            layout=self.environment_layout,
            entries=[
                {"binding": 0, "resource": cube_view},
                {"binding": 1, "resource": self.sampler},
            ],
        )

    def _create_cubemap(self, faces, use_cache: bool) -> None:
        cube = self.plan.cubemap
        start = wallclock.perf_counter()
        if faces is None and use_cache and cube.bake == "cpu":
            faces = load_faces(cube)
            self.cube_source = "cache" if faces is not None else None
        else:
            self.cube_source = "given" if faces is not None else None
        if faces is not None:
            self.cube_texture, view = upload_cube(self.device, faces)
        elif cube.bake == "gpu":
            baker = GPUBaker(self.device, cube.format, cube.quantize)
            self.cube_texture, view = baker.bake(cube.size, cube.sun)
            self.cube_source = "gpu"
        else:
            texels = bake_faces(cube.size, cube.sun, cube.quantize, cube.format)
            self.cube_texture, view = upload_cube(self.device, texels)
            if use_cache:  # only once the GPU has taken it: never cache what cannot load
                store_faces(cube, texels)
            self.cube_source = "cpu"
        self.bake_seconds = wallclock.perf_counter() - start
        self.environment_bind_group = self.environment_binding(view, "sky environment")

    def _pipeline(self, plan, vertex_entry, fragment_entry, buffers, *, skybox=False):
        key = (plan.shader, vertex_entry, fragment_entry, skybox)
        if key in self._pipelines:  # identical shaders share one pipeline
            return self._pipelines[key]
        layouts = [self.frame_layout]
        if plan.environment == "cube":
            layouts.append(self.environment_layout)
        module = self.device.create_shader_module(
            label=f"{plan.pipeline} shader", code=shader_source(*plan.shader)
        )
        self.pipelines_created += 1
        pipeline = self.device.create_render_pipeline(
            label=f"{plan.pipeline} pipeline",
            layout=self.device.create_pipeline_layout(
                label=f"{plan.pipeline} pipeline layout", bind_group_layouts=layouts
            ),
            vertex={"module": module, "entry_point": vertex_entry, "buffers": buffers},
            primitive={"topology": "triangle-list", "cull_mode": "none"},
            depth_stencil={
                "format": self.settings.depth_format,
                # The skybox is drawn last at depth 1.0 without writing depth, so it
                # fills exactly the pixels still at the cleared 1.0.
                "depth_write_enabled": not skybox,
                "depth_compare": "less-equal" if skybox else "less",
            },
            multisample={"count": self.settings.msaa},
            fragment={
                "module": module,
                "entry_point": fragment_entry,
                "targets": [{"format": self.color_format}],
            },
        )
        self._pipelines[key] = pipeline
        return pipeline

    def _create_pass(self, plan) -> None:
        if plan.name == "floor":
            mesh = _Mesh(self.device, "floor", *floor_quad())
            pipeline = self._pipeline(plan, "vs_floor", "fs_floor", [_CORNER_LAYOUT])
            self._draws["floor"] = (pipeline, mesh)
        elif plan.name == "skybox":
            mesh = _Mesh(self.device, "skybox", *skybox_cube())
            pipeline = self._pipeline(
                plan, "vs_skybox", "fs_skybox", [_POSITION_LAYOUT], skybox=True
            )
            self._draws["skybox"] = (pipeline, mesh)
        elif plan.name in ("sphere", "sphere scene-reflection", "sphere probe"):
            if not hasattr(self, "instance_buffer"):
                self._create_sphere_buffers()
            if self.settings.sphere == "analytic":
                entries = ("vs_sphere_raycast", "fs_sphere_raycast")
            else:
                entries = ("vs_sphere", "fs_sphere")
            buffers = [_POSITION_LAYOUT, _SPHERE_INSTANCE_LAYOUT]
            self._draws[plan.name] = (self._pipeline(plan, *entries, buffers), self.sphere_mesh)

    def _create_sphere_buffers(self) -> None:
        count = len(self.scene.spheres)
        self.instance_buffer = self.device.create_buffer(
            label="sphere instance buffer",
            size=SPHERE_INSTANCE_DTYPE.itemsize * count,
            usage=wgpu.BufferUsage.VERTEX | wgpu.BufferUsage.COPY_DST,
        )
        if self.settings.sphere == "analytic":
            self.sphere_mesh = _Mesh(self.device, "sphere proxy", *skybox_cube())
        else:
            bands, segments = self.settings.sphere_bands, self.settings.sphere_segments
            self.sphere_mesh = _Mesh(self.device, "sphere", *unit_sphere(bands, segments))
        self._write_materials(0.0)

    # -- per frame --------------------------------------------------------------------

    def _write_materials(self, time: float, material=None) -> None:
        spheres = [self.scene.spheres[i] for i in self.sphere_order]
        materials = np.array([material_at(material or s.material, time) for s in spheres])
        data = sphere_instances(spheres, materials).tobytes()
        if data != self._last_materials:
            self.device.queue.write_buffer(self.instance_buffer, 0, data)
            self._last_materials = data
            self._probes_stale = True  # what the probes see has changed
            self.uniform_writes += 1

    @property
    def texture_memory_bytes(self) -> int:
        """Bytes held by the cube maps and the size-dependent attachments."""
        total = texture_bytes(self.cube_texture) if self.cube_texture is not None else 0
        for view in (self._depth_view, self._msaa_view):
            if view is not None:
                total += texture_bytes(view.texture)
        return total + sum(p.memory_bytes for p in self.probes)

    def resize(self, width: int, height: int) -> None:
        """Re-create the depth (and multisample) textures, only when the size changed."""
        if (width, height) == self._size:
            return
        width = check_integer(width, "width")
        height = check_integer(height, "height")
        if width < 1 or height < 1:
            raise ValueError(f"cannot render a {width}x{height} frame")
        limit = self.device.limits["max-texture-dimension-2d"]
        if width > limit or height > limit:
            raise ValueError(f"width and height must be at most {limit} on this device")
        check_allocations(
            scene_allocations(self.plan) + frame_allocations(self.plan, width, height),
            self.device,
        )
        self._depth_view, self._msaa_view = self.create_attachments(width, height, "frame")
        self._size = (width, height)

    def create_attachments(self, width: int, height: int, label: str):
        """(depth view, multisample colour view or None) of one size."""
        samples = self.settings.msaa
        depth = self.device.create_texture(
            label=f"{label} depth texture",
            size=(width, height, 1),
            format=self.settings.depth_format,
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

    def frame_data(self, camera: Camera, aspect: float) -> bytes:
        """The FRAME_DTYPE bytes for ``camera`` at ``aspect``."""
        projection = camera.projection(aspect)
        return frame_uniforms(
            view_proj=projection @ camera.view(),
            sky_view_proj=projection @ camera.sky_view(),
            eye=camera.eye,
            sun=self.scene.sun,
            background=self.scene.background,
            floor=self.scene.floor,
        ).tobytes()

    def update(self, camera: Camera, time: float = 0.0, material=None) -> None:
        """Write this frame's uniforms: the camera, and the materials when they change.

        ``material`` (a preset name, "cycle" or 4 numbers) overrides every sphere's.
        """
        width, height = self._size
        frame = self.frame_data(camera, width / max(height, 1))
        if frame != self._last_frame:  # a still scene writes its uniforms once
            self.device.queue.write_buffer(self.uniform_buffer, 0, frame)
            self._last_frame = frame
            self.uniform_writes += 1
        if self.scene.spheres and (material is not None or "materials" in self.plan.per_frame):
            self._write_materials(time, material)

    def draw_scene(self, render_pass, frame_bind_group, skip_instance=None) -> None:
        """Draw every planned pass into an open render pass.

        Inside a probe (``skip_instance`` set) the probe's own sphere is left out and
        the other spheres reflect the sky: one bounce.
        """
        render_pass.set_bind_group(0, frame_bind_group)
        if self.environment_bind_group is not None:
            render_pass.set_bind_group(1, self.environment_bind_group)
        in_probe = skip_instance is not None
        for plan in self.plan.passes:
            name = plan.name
            if name == "sphere probe" or (name == "skybox" and not self.draw_skybox):
                continue
            if name == "sphere scene-reflection":
                if in_probe:
                    self._draw_probe_spheres_as_sky(render_pass, skip_instance)
                    continue
                pipeline, mesh = self._draws[name]
                render_pass.set_pipeline(pipeline)
                render_pass.set_vertex_buffer(1, self.instance_buffer)
                for probe in self.probes:
                    render_pass.set_bind_group(1, probe.bind_group)
                    mesh.draw(render_pass, 1, probe.instance)
                if self.environment_bind_group is not None:
                    render_pass.set_bind_group(1, self.environment_bind_group)
                continue
            pipeline, mesh = self._draws[name]
            render_pass.set_pipeline(pipeline)
            if name == "sphere":
                render_pass.set_vertex_buffer(1, self.instance_buffer)
                mesh.draw(render_pass, plan.instances)  # the sky spheres come first
            else:
                mesh.draw(render_pass)

    def _draw_probe_spheres_as_sky(self, render_pass, skip_instance: int) -> None:
        """Inside a probe, the other probe spheres are drawn reflecting the sky."""
        pipeline, mesh = self._draws["sphere probe"]
        render_pass.set_pipeline(pipeline)
        render_pass.set_vertex_buffer(1, self.instance_buffer)
        for probe in self.probes:
            if probe.instance != skip_instance:
                mesh.draw(render_pass, 1, probe.instance)

    def encode(self, encoder, target_view, timestamp_writes=None) -> None:
        """Record the frame into ``encoder``, drawing into ``target_view``.

        Probes whose view changed are re-rendered first, in passes of their own.
        """
        if self._depth_view is None:
            raise RuntimeError("call resize(width, height) before rendering")
        if self.probes and self._probes_stale:
            for probe in self.probes:
                probe.encode(encoder)
            self._probes_stale = False
            self.probe_renders += 1
        render_pass = self.begin_pass(
            encoder,
            target_view,
            self._depth_view,
            self._msaa_view,
            "scene pass",
            timestamp_writes,
        )
        self.draw_scene(render_pass, self.frame_bind_group)
        render_pass.end()

    def begin_pass(self, encoder, view, depth_view, msaa_view, label, timestamp_writes=None):
        """A render pass clearing to the background and depth 1.0."""
        colour = {
            "view": view,
            "clear_value": (*self.scene.background, 1.0),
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

    def render(self, target_view) -> None:
        """Encode and submit one frame into ``target_view``."""
        encoder = self.device.create_command_encoder(label="frame encoder")
        self.encode(encoder, target_view)
        self.device.queue.submit([encoder.finish()])
