"""The scene renderer: GPU objects created once, a frame writes uniforms and encodes passes.

``SceneRenderer.render(view)`` is the single render path: the window, the snapshot
command and the tests all call it, only the target view differs. What it builds
comes from the render plan (``plan.py``): nothing the plan leaves out is created.
"""

from __future__ import annotations

import numpy as np
import wgpu

from .bake import bake_faces
from .camera import Camera
from .cube_texture import create_sky_sampler, texture_bytes, upload_cube
from .geometry import floor_quad, skybox_cube, unit_sphere
from .gpu_bake import GPUBaker
from .materials import material_at
from .plan import RenderPlan, make_plan
from .scene import SEED_SCENE, Scene
from .settings import SEED_SETTINGS, RenderSettings
from .shaders import shader_source
from .uniforms import FRAME_DTYPE, SPHERE_INSTANCE_DTYPE, frame_uniforms, sphere_instances

DEPTH_FORMATS = ("depth24plus", "depth32float")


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

    def draw(self, pass_encoder, instances: int = 1) -> None:
        pass_encoder.set_vertex_buffer(0, self.vertex_buffer)
        pass_encoder.set_index_buffer(self.index_buffer, wgpu.IndexFormat.uint32)
        pass_encoder.draw_indexed(self.index_count, instances)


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
    ):
        self.device = device
        self.color_format = color_format
        self.scene = scene
        self.settings = settings
        self.plan: RenderPlan = make_plan(scene, settings)
        self.draw_skybox = True
        self.pipelines_created = 0
        self.bake_seconds = 0.0
        self._depth_view = None
        self._msaa_view = None
        self._size = (0, 0)
        self._last_frame = None  # the uniform bytes last written
        self._last_materials = None
        self.uniform_writes = 0  # buffer writes so far (static scenes write once)

        self.uniform_buffer = device.create_buffer(
            label="frame uniform buffer",
            size=FRAME_DTYPE.itemsize,
            usage=wgpu.BufferUsage.UNIFORM | wgpu.BufferUsage.COPY_DST,
        )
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
        self.frame_bind_group = device.create_bind_group(
            label="frame bind group",
            layout=self.frame_layout,
            entries=[{"binding": 0, "resource": {"buffer": self.uniform_buffer}}],
        )
        self.cube_texture = None
        self.environment_bind_group = None
        if self.plan.cubemap is not None:
            self._create_cubemap(faces)
        self._passes = [self._create_pass(p) for p in self.plan.passes]

    # -- creation -------------------------------------------------------------------

    def _create_cubemap(self, faces) -> None:
        import time

        cube = self.plan.cubemap
        start = time.perf_counter()
        if faces is not None:
            self.cube_texture, view = upload_cube(self.device, faces)
        elif cube.bake == "gpu":
            baker = GPUBaker(self.device, cube.format, cube.quantize)
            self.cube_texture, view = baker.bake(cube.size, cube.sun)
        else:
            texels = bake_faces(cube.size, cube.sun, cube.quantize, cube.format)
            self.cube_texture, view = upload_cube(self.device, texels)
        self.bake_seconds = time.perf_counter() - start
        filterable = cube.format != "rgba32float" or "float32-filterable" in self.device.features
        self.environment_layout = self.device.create_bind_group_layout(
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
        sampler = create_sky_sampler(self.device, linear=filterable)
        self.environment_bind_group = self.device.create_bind_group(
            label="environment bind group",
            layout=self.environment_layout,
            entries=[{"binding": 0, "resource": view}, {"binding": 1, "resource": sampler}],
        )

    def _pipeline(self, plan, vertex_entry, fragment_entry, buffers, *, skybox=False):
        layouts = [self.frame_layout]
        if plan.environment == "cube":
            layouts.append(self.environment_layout)
        module = self.device.create_shader_module(
            label=f"{plan.pipeline} shader", code=shader_source(*plan.shader)
        )
        self.pipelines_created += 1
        return self.device.create_render_pipeline(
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

    def _create_pass(self, plan):
        """(plan, pipeline, draw function) for one planned pass."""
        if plan.name == "sphere":
            return self._create_sphere_pass(plan)
        if plan.name == "floor":
            mesh = _Mesh(self.device, "floor", *floor_quad())
            pipeline = self._pipeline(plan, "vs_floor", "fs_floor", [_CORNER_LAYOUT])
            return plan, pipeline, mesh.draw
        mesh = _Mesh(self.device, "skybox", *skybox_cube())
        pipeline = self._pipeline(plan, "vs_skybox", "fs_skybox", [_POSITION_LAYOUT], skybox=True)
        return plan, pipeline, mesh.draw

    def _create_sphere_pass(self, plan):
        spheres = self.scene.spheres
        self.instance_buffer = self.device.create_buffer(
            label="sphere instance buffer",
            size=SPHERE_INSTANCE_DTYPE.itemsize * len(spheres),
            usage=wgpu.BufferUsage.VERTEX | wgpu.BufferUsage.COPY_DST,
        )
        self._write_materials(0.0)
        buffers = [_POSITION_LAYOUT, _SPHERE_INSTANCE_LAYOUT]
        if self.settings.sphere == "analytic":
            mesh = _Mesh(self.device, "sphere proxy", *skybox_cube())
            pipeline = self._pipeline(plan, "vs_sphere_raycast", "fs_sphere_raycast", buffers)
        else:
            bands, segments = self.settings.sphere_bands, self.settings.sphere_segments
            mesh = _Mesh(self.device, "sphere", *unit_sphere(bands, segments))
            pipeline = self._pipeline(plan, "vs_sphere", "fs_sphere", buffers)
        count = len(spheres)

        def draw(pass_encoder):
            pass_encoder.set_vertex_buffer(1, self.instance_buffer)
            mesh.draw(pass_encoder, count)

        return plan, pipeline, draw

    # -- per frame --------------------------------------------------------------------

    def _write_materials(self, time: float, material=None) -> None:
        spheres = self.scene.spheres
        materials = np.array([material_at(material or s.material, time) for s in spheres])
        self.device.queue.write_buffer(
            self.instance_buffer, 0, sphere_instances(spheres, materials)
        )

    @property
    def texture_memory_bytes(self) -> int:
        """Bytes held by the cube map and the size-dependent attachments."""
        total = texture_bytes(self.cube_texture) if self.cube_texture is not None else 0
        for view in (self._depth_view, self._msaa_view):
            if view is not None:
                total += texture_bytes(view.texture)
        return total

    def resize(self, width: int, height: int) -> None:
        """Re-create the depth (and multisample) textures, only when the size changed."""
        if (width, height) == self._size:
            return
        if width < 1 or height < 1:
            raise ValueError(f"cannot render a {width}x{height} frame")
        samples = self.settings.msaa
        depth = self.device.create_texture(
            label="depth texture",
            size=(width, height, 1),
            format=self.settings.depth_format,
            usage=wgpu.TextureUsage.RENDER_ATTACHMENT,
            sample_count=samples,
        )
        self._depth_view = depth.create_view(label="depth view")
        if samples > 1:
            colour = self.device.create_texture(
                label="multisample colour texture",
                size=(width, height, 1),
                format=self.color_format,
                usage=wgpu.TextureUsage.RENDER_ATTACHMENT,
                sample_count=samples,
            )
            self._msaa_view = colour.create_view(label="multisample colour view")
        self._size = (width, height)

    def update(self, camera: Camera, time: float = 0.0, material=None) -> None:
        """Write this frame's uniforms: the camera, and the materials when they change.

        ``material`` (a preset name, "cycle" or 4 numbers) overrides every sphere's.
        """
        width, height = self._size
        projection = camera.projection(width / max(height, 1))
        frame = frame_uniforms(
            view_proj=projection @ camera.view(),
            sky_view_proj=projection @ camera.sky_view(),
            eye=camera.eye,
            sun=self.scene.sun,
            background=self.scene.background,
            floor=self.scene.floor,
        ).tobytes()
        if frame != self._last_frame:  # a still scene writes its uniforms once
            self.device.queue.write_buffer(self.uniform_buffer, 0, frame)
            self._last_frame = frame
            self.uniform_writes += 1
        if self.scene.spheres and (material is not None or "materials" in self.plan.per_frame):
            self._write_materials(time, material)

    def encode(self, encoder, target_view, timestamp_writes=None) -> None:
        """Record the frame's render pass into ``encoder``, drawing into ``target_view``."""
        if self._depth_view is None:
            raise RuntimeError("call resize(width, height) before rendering")
        colour = {
            "view": target_view,
            "clear_value": (*self.scene.background, 1.0),
            "load_op": "clear",
            "store_op": "store",
        }
        if self._msaa_view is not None:
            colour.update(view=self._msaa_view, resolve_target=target_view, store_op="discard")
        render_pass = encoder.begin_render_pass(
            label="scene pass",
            color_attachments=[colour],
            depth_stencil_attachment={
                "view": self._depth_view,
                "depth_clear_value": 1.0,
                "depth_load_op": "clear",
                "depth_store_op": "discard",
            },
            timestamp_writes=timestamp_writes,
        )
        render_pass.set_bind_group(0, self.frame_bind_group)
        if self.environment_bind_group is not None:
            render_pass.set_bind_group(1, self.environment_bind_group)
        for plan, pipeline, draw in self._passes:
            if plan.name == "skybox" and not self.draw_skybox:
                continue
            render_pass.set_pipeline(pipeline)
            draw(render_pass)
        render_pass.end()

    def render(self, target_view) -> None:
        """Encode and submit one frame into ``target_view``."""
        encoder = self.device.create_command_encoder(label="frame encoder")
        self.encode(encoder, target_view)
        self.device.queue.submit([encoder.finish()])
