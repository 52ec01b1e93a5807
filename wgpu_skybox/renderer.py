"""The scene renderer: GPU objects created once, a frame writes uniforms and encodes passes.

``SceneRenderer.render(view)`` is the single render path: the window, the snapshot
command and the tests all call it, only the target view differs.
"""

from __future__ import annotations

import numpy as np
import wgpu

from .bake import DEFAULT_FACE_SIZE, bake_faces
from .camera import Camera
from .cube_texture import create_cube_texture, create_sky_sampler
from .geometry import floor_quad, skybox_cube, uv_sphere
from .shaders import shader_source
from .sky import SUN_DIRECTION, normalize_sun
from .uniforms import FRAME_DTYPE, frame_uniforms

CLEAR_COLOUR = (0.0, 0.0, 0.0, 1.0)
DEPTH_FORMATS = ("depth24plus", "depth32float")

_SURFACE_LAYOUT = {
    "array_stride": 24,
    "step_mode": "vertex",
    "attributes": [
        {"format": "float32x3", "offset": 0, "shader_location": 0},
        {"format": "float32x3", "offset": 12, "shader_location": 1},
    ],
}
_SKYBOX_LAYOUT = {
    "array_stride": 12,
    "step_mode": "vertex",
    "attributes": [{"format": "float32x3", "offset": 0, "shader_location": 0}],
}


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

    def draw(self, pass_encoder) -> None:
        pass_encoder.set_vertex_buffer(0, self.vertex_buffer)
        pass_encoder.set_index_buffer(self.index_buffer, wgpu.IndexFormat.uint32)
        pass_encoder.draw_indexed(self.index_count)


class SceneRenderer:
    """Draws the sphere, the floor and the skybox into any view of ``color_format``."""

    def __init__(
        self,
        device,
        color_format: str = "rgba8unorm",
        *,
        face_size: int = DEFAULT_FACE_SIZE,
        sun=SUN_DIRECTION,
        depth_format: str = "depth24plus",
        faces: np.ndarray | None = None,
    ):
        if depth_format not in DEPTH_FORMATS:
            raise ValueError(f"depth_format must be one of {', '.join(DEPTH_FORMATS)}")
        self.device = device
        self.color_format = color_format
        self.depth_format = depth_format
        self.sun = normalize_sun(sun)
        self.draw_skybox = True
        self._depth_view = None
        self._size = (0, 0)

        if faces is None:
            faces = bake_faces(face_size, self.sun)
        self.cube_texture, cube_view = create_cube_texture(device, faces)
        self.face_size = faces.shape[1]
        self.uniform_buffer = device.create_buffer(
            label="frame uniform buffer",
            size=FRAME_DTYPE.itemsize,
            usage=wgpu.BufferUsage.UNIFORM | wgpu.BufferUsage.COPY_DST,
        )
        self._create_bindings(cube_view, create_sky_sampler(device))
        self.sphere = _Mesh(device, "sphere", *uv_sphere())
        self.floor = _Mesh(device, "floor", *floor_quad())
        self.skybox = _Mesh(device, "skybox", *skybox_cube())
        self._create_pipelines()

    def _create_bindings(self, cube_view, sampler) -> None:
        visible = wgpu.ShaderStage.VERTEX | wgpu.ShaderStage.FRAGMENT
        self.bind_group_layout = self.device.create_bind_group_layout(
            label="frame bind group layout",
            entries=[
                {"binding": 0, "visibility": visible, "buffer": {"type": "uniform"}},
                {
                    "binding": 1,
                    "visibility": wgpu.ShaderStage.FRAGMENT,
                    "texture": {"sample_type": "float", "view_dimension": "cube"},
                },
                {
                    "binding": 2,
                    "visibility": wgpu.ShaderStage.FRAGMENT,
                    "sampler": {"type": "filtering"},
                },
            ],
        )
        self.bind_group = self.device.create_bind_group(
            label="frame bind group",
            layout=self.bind_group_layout,
            entries=[
                {"binding": 0, "resource": {"buffer": self.uniform_buffer}},
                {"binding": 1, "resource": cube_view},
                {"binding": 2, "resource": sampler},
            ],
        )

    def _pipeline(self, name, vertex_entry, fragment_entry, layout, *, skybox=False):
        module = self.device.create_shader_module(
            label=f"{name} shader", code=shader_source("common", name)
        )
        return self.device.create_render_pipeline(
            label=f"{name} pipeline",
            layout=self.device.create_pipeline_layout(
                label=f"{name} pipeline layout",
                bind_group_layouts=[self.bind_group_layout],
            ),
            vertex={"module": module, "entry_point": vertex_entry, "buffers": [layout]},
            primitive={"topology": "triangle-list", "cull_mode": "none"},
            depth_stencil={
                "format": self.depth_format,
                # The skybox is drawn last at depth 1.0 without writing depth, so it
                # fills exactly the pixels still at the cleared 1.0.
                "depth_write_enabled": not skybox,
                "depth_compare": "less-equal" if skybox else "less",
            },
            fragment={
                "module": module,
                "entry_point": fragment_entry,
                "targets": [{"format": self.color_format}],
            },
        )

    def _create_pipelines(self) -> None:
        self.sphere_pipeline = self._pipeline("sphere", "vs_surface", "fs_sphere", _SURFACE_LAYOUT)
        self.floor_pipeline = self._pipeline("floor", "vs_surface", "fs_floor", _SURFACE_LAYOUT)
        self.skybox_pipeline = self._pipeline(
            "skybox", "vs_skybox", "fs_skybox", _SKYBOX_LAYOUT, skybox=True
        )

    def resize(self, width: int, height: int) -> None:
        """Re-create the depth texture, only when the size really changed."""
        if (width, height) == self._size:
            return
        if width < 1 or height < 1:
            raise ValueError(f"cannot render a {width}x{height} frame")
        depth = self.device.create_texture(
            label="depth texture",
            size=(width, height, 1),
            format=self.depth_format,
            usage=wgpu.TextureUsage.RENDER_ATTACHMENT,
        )
        self._depth_view = depth.create_view(label="depth view")
        self._size = (width, height)

    def update(self, camera: Camera, material) -> None:
        """Write this frame's uniforms for the current size."""
        width, height = self._size
        aspect = width / max(height, 1)
        projection = camera.projection(aspect)
        frame = frame_uniforms(
            view_proj=projection @ camera.view(),
            sky_view_proj=projection @ camera.sky_view(),
            eye=camera.eye,
            material=material,
            sun=self.sun,
        )
        self.device.queue.write_buffer(self.uniform_buffer, 0, frame)

    def encode(self, encoder, target_view) -> None:
        """Record the frame's render pass into ``encoder``, drawing into ``target_view``."""
        if self._depth_view is None:
            raise RuntimeError("call resize(width, height) before rendering")
        render_pass = encoder.begin_render_pass(
            label="scene pass",
            color_attachments=[
                {
                    "view": target_view,
                    "clear_value": CLEAR_COLOUR,
                    "load_op": "clear",
                    "store_op": "store",
                }
            ],
            depth_stencil_attachment={
                "view": self._depth_view,
                "depth_clear_value": 1.0,
                "depth_load_op": "clear",
                "depth_store_op": "store",
            },
        )
        render_pass.set_bind_group(0, self.bind_group)
        render_pass.set_pipeline(self.sphere_pipeline)
        self.sphere.draw(render_pass)
        render_pass.set_pipeline(self.floor_pipeline)
        self.floor.draw(render_pass)
        if self.draw_skybox:
            render_pass.set_pipeline(self.skybox_pipeline)
            self.skybox.draw(render_pass)
        render_pass.end()

    def render(self, target_view) -> None:
        """Encode and submit one frame into ``target_view``."""
        encoder = self.device.create_command_encoder(label="frame encoder")
        self.encode(encoder, target_view)
        self.device.queue.submit([encoder.finish()])
