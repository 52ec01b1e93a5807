"""A sphere's own environment: the scene rendered into a cube map at its centre.

Spheres with ``reflects = "scene"`` get one, so their mirror shows the floor and the
other spheres, not only the sky. A probe is re-rendered only when something it sees
changes (another sphere's metal); the camera does not matter, as the probe sits at
the sphere's centre.
"""

from __future__ import annotations

import wgpu

from .cube_texture import texture_bytes
from .executor import draw_scene
from .frame_bindings import FrameBindings
from .probe_faces import face_uniforms


class SceneProbe:
    """The cube map of one sphere, with everything needed to render its six faces."""

    def __init__(self, resources, probe):
        self.resources = resources
        self.instance = instance = probe.instance  # the sphere's index in the instances
        device = resources.device
        size = probe.size
        self.texture = device.create_texture(
            label=f"sphere {instance} probe cube texture",
            size=(size, size, 6),
            format=resources.color_format,
            usage=wgpu.TextureUsage.RENDER_ATTACHMENT
            | wgpu.TextureUsage.TEXTURE_BINDING
            | wgpu.TextureUsage.COPY_DST,
        )
        self.face_views = [
            self.texture.create_view(
                label=f"sphere {instance} probe face {f}",
                dimension="2d",
                base_array_layer=f,
                array_layer_count=1,
            )
            for f in range(6)
        ]
        cube = self.texture.create_view(
            label=f"sphere {instance} probe cube view", dimension="cube", array_layer_count=6
        )
        self.bind_group = resources.environment_binding(cube, f"sphere {instance} probe", own=True)
        self.depth_view, self.msaa_view = resources.attachments(
            size, size, f"sphere {instance} probe"
        )
        # Multisampled faces resolve into a plain 2D texture that is then copied into
        # the face's layer: some drivers (lavapipe in Mesa 22.3) resolve into layer 0
        # whatever layer the view names.
        self.resolve_texture = self.resolve_view = None
        if self.msaa_view is not None:
            self.resolve_texture = device.create_texture(
                label=f"sphere {instance} probe resolve texture",
                size=(size, size, 1),
                format=resources.color_format,
                usage=wgpu.TextureUsage.RENDER_ATTACHMENT | wgpu.TextureUsage.COPY_SRC,
            )
            self.resolve_view = self.resolve_texture.create_view(
                label=f"sphere {instance} probe resolve view"
            )
        self.sphere_cull = probe.cull
        self.bindings, self._buffers = [], []
        for face in range(6):
            buffer, bind_group = resources.frame_binding(f"sphere {instance} face {face}")
            self._buffers.append(buffer)
            self.bindings.append(bind_group)
        self._resources, self._probe = resources, probe
        self.write_faces()

    def write_faces(self) -> None:
        """Write the six face views' uniforms, with the plan's frame constants (again
        after a new plan: a moved sun)."""
        constants = self._resources.plan.frame_constants
        for buffer, data in zip(self._buffers, face_uniforms(constants, self._probe)):
            self._resources.device.queue.write_buffer(buffer, 0, data)

    @property
    def memory_bytes(self) -> int:
        """Texel memory of the probe's cube and attachments."""
        total = texture_bytes(self.texture) + texture_bytes(self.depth_view.texture)
        if self.msaa_view is not None:
            total += texture_bytes(self.msaa_view.texture) + texture_bytes(self.resolve_texture)
        return total

    def encode(self, encoder, passes, environment) -> None:
        """Record the six face renders of ``passes`` (the scene's own), this sphere left out
        (the executor's draws "inside probes" leave it out)."""
        size = self.texture.size[0]
        for face, view in enumerate(self.face_views):
            target = view if self.resolve_texture is None else self.resolve_view
            render_pass = self.resources.begin_pass(
                encoder, target, self.depth_view, self.msaa_view, f"probe face {face} pass"
            )
            bindings = FrameBindings(
                self.bindings[face],
                environment,
                inside_probe=self.instance,
                sphere_cull=self.sphere_cull,
            )
            draw_scene(render_pass, self.resources, passes, bindings)
            render_pass.end()
            if self.resolve_texture is not None:
                encoder.copy_texture_to_texture(
                    {"texture": self.resolve_texture, "mip_level": 0, "origin": (0, 0, 0)},
                    {"texture": self.texture, "mip_level": 0, "origin": (0, 0, face)},
                    (size, size, 1),
                )
