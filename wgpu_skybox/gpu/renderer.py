"""The scene renderer: GPU objects created once, a frame writes uniforms and encodes passes.

``SceneRenderer.render(view)`` is the single render path: the window, the snapshot
command and the tests all call it, only the target view differs. What it builds and
draws comes from the render plan (``plan/``) alone: the executor (``executor.py``)
runs the plan's passes and draws, and nothing the plan leaves out exists.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..model.atmosphere import sun_on_path
from ..model.camera import Camera
from ..model.materials import sphere_materials
from ..model.scene import SEED_SCENE, Scene
from ..model.settings import RenderSettings, resolve_settings
from ..plan.changes import passes_to_run_again
from ..plan.make import make_plan
from ..plan.memory import (
    check_allocations,
    check_sky_fits,
    check_triangles,
    frame_allocations,
    host_allocations,
    scene_allocations,
)
from ..plan.types import RenderPlan
from ..plan.uniforms import frame_bytes, sphere_instances, tone_map_bytes
from ..runtime.arguments import check_choice, check_instance, check_integer
from ..skies.images import clamped_in
from ..skies.texels import TEXEL_DTYPES
from .cube_texture import texture_bytes
from .executor import OutputPass, draw_scene
from .frame_bindings import FrameBindings, outside_spheres
from .probe import SceneProbe
from .render_stats import RenderStats
from .resources import SharedResources
from .sky_cube import SkyCube

# Colour formats a frame may be drawn into (offscreen, or a window's surface).
COLOR_FORMATS = ("rgba8unorm", "bgra8unorm", "rgba8unorm-srgb", "bgra8unorm-srgb", "rgba16float")


class SceneRenderer:
    """Draws a scene into any view of ``color_format``, as its render plan says.

    Any format a canvas prefers gives the same picture: an -srgb one (which encodes what
    it is given) gets the light of the bytes a plain one holds, so the two targets hold
    the same bytes (the plan's output pass, plan/passes/tone_map.py).

    ``stats`` counts what it has done (pipelines, uniform writes, probe renders, the
    cube map's source and bake time). Set ``draw_skybox = False`` to leave the sky
    out of later frames (a check that the skybox covers only the background), and
    ``cull_spheres = False`` to draw the spheres' far sides too (a check that
    culling them changes nothing).
    """

    def __init__(
        self,
        device,
        color_format: str = "rgba8unorm",
        scene: Scene = SEED_SCENE,
        settings: RenderSettings | None = None,
        *,
        faces: np.ndarray | None = None,
        use_cache: bool = True,
        plan: RenderPlan | None = None,
        moving_sun: bool = False,
    ):
        self.device = device
        self.color_format = check_choice(color_format, "color_format", COLOR_FORMATS)
        # The plan decides everything from here on; ``plan`` given: already made (the
        # scene and settings it was made from are then taken as they are).
        srgb_target = self.color_format.endswith("-srgb")
        if plan is None:
            check_instance(scene, "scene", Scene)
            plan = make_plan(
                scene,
                settings,
                clamped_in(scene.sky),
                srgb_target=srgb_target,
                moving_sun=moving_sun,
            )
        else:
            check_instance(plan, "plan", RenderPlan)
            if plan.srgb_target != srgb_target:
                raise ValueError(
                    f"the plan was made for {'an -srgb' if plan.srgb_target else 'a plain'} "
                    f"target, not {color_format}: make it with "
                    f"make_plan(..., srgb_target={srgb_target})"
                )
        self.scene = scene
        self.settings = resolve_settings(settings, scene)
        self.plan = plan
        # The path a frame's time moves the atmosphere's sun along (the plan's), or None:
        # the sun stays where it is put (move_sun).
        self.sun_path = plan.sun_path
        self.stats = RenderStats()
        self.draw_skybox = True
        self.cull_spheres = True
        check_sky_fits(self.plan, device)
        if faces is not None:
            faces = self._check_faces(faces)
        # Refuse what cannot fit before anything is baked or allocated.
        check_allocations(scene_allocations(self.plan), device, host_allocations(self.plan))
        check_triangles(self.plan)

        self.resources = SharedResources(device, self.color_format, self.plan, self.stats)
        self.uniform_buffer, self.frame_bind_group = self.resources.frame_binding("frame")
        self.cube_texture = self.environment_bind_group = self.sky_cube = None
        cube = self.plan.cubemap
        if cube is not None:
            self.sky_cube = SkyCube(
                device, cube, faces, use_cache, self.resources.irradiance_buffer
            )
            self.cube_texture = self.sky_cube.texture
            self.stats.cube_source = self.sky_cube.source
            self.stats.bake_seconds = self.sky_cube.seconds
            self.resources.take_sky_build(self.sky_cube.builder)
            self.environment_bind_group = self.resources.environment_binding(
                self.sky_cube.view, "sky environment"
            )
        self.passes = self.plan.passes
        for planned in self.plan.scene_passes():  # the usual pipelines, now
            self.resources.pipeline(planned)
        self._probe_list = [SceneProbe(self.resources, probe) for probe in self.plan.probes]
        # Output passes: the scene is drawn into a texture of its own (float for a tone
        # map), then each pass reads what the one before wrote, the last into the target.
        self._outputs = [
            OutputPass(self.resources, planned, fmt or self.resources.target_format)
            for planned, fmt in self.plan.output_chain
        ]
        self._output_views: list = []  # what each output pass draws into, but the last
        self._scene_view = None
        self._depth_view = self._msaa_view = None
        self._size = (0, 0)
        self._last_frame = self._last_materials = None
        self._probes_stale = True
        self._eye_outside = False
        self._bundles: dict[tuple, object] = {}
        if self.plan.spheres:
            self._write_materials(0.0)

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

    @property
    def atmosphere(self):
        """The sky cube an atmosphere's steps build (whose sun moves), or None."""
        sky = self.sky_cube
        return sky if sky is not None and sky.source == "atmosphere" else None

    def move_sun(self, elevation: float, azimuth: float) -> None:
        """Move the atmosphere's sun (degrees): the moved model makes a new plan, and
        the passes that read the sun run again (its LUTs and pipelines are kept)."""
        if self.atmosphere is None:
            raise ValueError('only the atmosphere\'s sun moves: use a [sky] model = "atmosphere"')
        model = replace(self.scene.sky.atmosphere, sun_elevation=elevation, sun_azimuth=azimuth)
        self.replan(self.scene.with_sky(atmosphere=model))

    def replan(self, scene: Scene) -> None:
        """Take ``scene``, whose plan differs from this one's only in the atmosphere's
        sun (plan.changes): the compute passes whose input changed run again, and the
        frame's constants are the new plan's. Anything else needs a new renderer."""
        check_instance(scene, "scene", Scene)
        settings = self.settings
        cube = self.plan.cubemap
        if cube is not None and cube.atmosphere is not None:  # its sky made as before
            settings = replace(settings, sky_march=cube.atmosphere.march)
        plan = make_plan(scene, settings, clamped_in(scene.sky), srgb_target=self.plan.srgb_target)
        again = passes_to_run_again(self.plan, plan)
        self.scene, self.plan = scene, plan
        self.resources.plan = plan
        for probe in self._probe_list:
            probe.write_faces()  # their face uniforms hold the frame's constants
        if again:
            self.sky_cube.run_again(plan.cubemap, again)
        self._last_frame = None  # the frame uniforms are written again
        self._probes_stale = True

    @property
    def probes(self) -> list:
        """The SceneProbe of every sphere that reflects the scene."""
        return self._probe_list

    @property
    def size(self) -> tuple[int, int]:
        """The frame size the attachments were last made for ((0, 0) before resize)."""
        return self._size

    @property
    def depth_view(self):
        """The depth attachment of the current size (re-created on resize only)."""
        return self._depth_view

    @property
    def texture_memory_bytes(self) -> int:
        """Bytes held by the cube maps (with what group 1 binds beside the sky's: its
        radiance chain, the DFG table) and the size-dependent attachments."""
        total = texture_bytes(self.cube_texture) if self.cube_texture is not None else 0
        for _, name, _ in self.plan.environment_beside:
            total += texture_bytes(self.sky_cube.builder.texture(name))
        for view in (self._depth_view, self._msaa_view):
            if view is not None:
                total += texture_bytes(view.texture)
        return total + sum(p.memory_bytes for p in self._probe_list)

    # -- per frame --------------------------------------------------------------------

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
            # The size asked for is the one drawn: an offscreen renderer has already
            # multiplied it by the supersampling factor.
            scene_allocations(self.plan)
            + frame_allocations(self.plan, width, height, supersampled=True),
            self.device,
            host_allocations(self.plan),
        )
        self._depth_view, self._msaa_view = self.resources.attachments(width, height, "frame")
        if self._outputs:
            self._scene_view = self._colour_view(
                "frame scene colour (before the output passes)",
                (width, height),
                self.plan.scene_format,
            )
            self._outputs[0].bind(self._scene_view)
            # The tone map may average K x K samples itself: what it writes is smaller.
            d = self.plan.output_downsample
            self._output_views = []
            for (planned, fmt), following in zip(self.plan.output_chain, self._outputs[1:]):
                view = self._colour_view(f"{planned.name} output", (width // d, height // d), fmt)
                following.bind(view)
                self._output_views.append(view)
        self._size = (width, height)

    def _colour_view(self, label: str, size: tuple, fmt: str):
        import wgpu

        texture = self.device.create_texture(
            label=f"{label} texture",
            size=(*size, 1),
            format=fmt,
            usage=wgpu.TextureUsage.RENDER_ATTACHMENT | wgpu.TextureUsage.TEXTURE_BINDING,
        )
        return texture.create_view(label=f"{label} view")

    def update(self, camera: Camera, time: float = 0.0, material=None) -> None:
        """Write this frame's uniforms: the camera, and the materials when they change.

        ``material`` (a preset name, "cycle" or 4 numbers) overrides every sphere's.
        """
        if self.sun_path is not None:  # the sun where its path has it at ``time``
            elevation, azimuth = sun_on_path(self.sun_path, time)
            model = self.scene.sky.atmosphere
            if (elevation, azimuth) != (model.sun_elevation, model.sun_azimuth):
                self.move_sun(elevation, azimuth)
        width, height = self._size
        # Only a mesh sphere culls (the ray-cast proxy is one polygon): the test, and a
        # second bundle, are the mesh's alone.
        plan = self.plan
        mesh = plan.sphere_shape[:1] == ("uv",)
        self._eye_outside = mesh and outside_spheres(camera.eye, plan.spheres)
        frame = frame_bytes(camera, width / max(height, 1), plan.frame_constants, height)
        if frame != self._last_frame:  # a still scene writes its uniforms once
            self.device.queue.write_buffer(self.uniform_buffer, 0, frame)
            self._last_frame = frame
            self.stats.uniform_writes += 1
        if plan.spheres and (material is not None or "materials" in plan.per_frame):
            self._write_materials(time, material)
        if self._outputs:
            frame_key = tone_map_bytes(time, plan.static)
            for output in self._outputs:
                if output.write_frame(frame_key):
                    self.stats.uniform_writes += 1

    def _write_materials(self, time: float, material=None) -> None:
        materials = sphere_materials(self.plan.spheres, time, material)
        data = sphere_instances(self.plan.spheres, np.array(materials)).tobytes()
        if data != self._last_materials:
            self.device.queue.write_buffer(self.resources.instance_buffer, 0, data)
            self._last_materials = data
            self._probes_stale = True  # what the probes see has changed
            self.stats.uniform_writes += 1

    def encode(self, encoder, target_view, timestamp_writes=None) -> None:
        """Record the frame into ``encoder``, drawing into ``target_view``.

        Probes whose view changed are re-rendered first, in passes of their own.
        """
        if self._depth_view is None:
            raise RuntimeError("call resize(width, height) before rendering")
        passes = self.plan.scene_passes(sky=self.draw_skybox)
        if self._probe_list and self._probes_stale:
            for probe in self._probe_list:
                probe.encode(encoder, passes, self.environment_bind_group)
            self._probes_stale = False
            self.stats.probe_renders += 1
        scene_view = self._scene_view if self._outputs else target_view
        render_pass = self.resources.begin_pass(
            encoder, scene_view, self._depth_view, self._msaa_view, "scene pass", timestamp_writes
        )
        cull = "front" if self._eye_outside and self.cull_spheres else "none"
        render_pass.execute_bundles([self._bundle(passes, cull)])
        render_pass.end()
        for output, view in zip(self._outputs, [*self._output_views, target_view]):
            output_pass = encoder.begin_render_pass(
                label=f"{output.name} pass",
                color_attachments=[{"view": view, "load_op": "clear", "store_op": "store"}],
            )
            output.draw(output_pass)
            output_pass.end()

    def _bundle(self, passes, cull: str):
        """The frame's draws, recorded once per variant (sphere culling, the skybox).

        Everything a draw binds is fixed for the renderer's life; a frame changes only
        buffer contents, so replaying the recording draws the frame.
        """
        key = (cull, self.draw_skybox)
        if key not in self._bundles:
            encoder = self.device.create_render_bundle_encoder(
                label="scene bundle encoder",
                color_formats=[self.resources.color_format],
                depth_stencil_format=self.plan.depth_format,
                sample_count=self.plan.msaa,
            )
            bindings = FrameBindings(
                self.frame_bind_group, self.environment_bind_group, self.probes, sphere_cull=cull
            )
            draw_scene(encoder, self.resources, passes, bindings)
            self._bundles[key] = encoder.finish(label=f"scene bundle ({cull} culling)")
        return self._bundles[key]

    def render(self, target_view) -> None:
        """Encode and submit one frame into ``target_view``."""
        encoder = self.device.create_command_encoder(label="frame encoder")
        self.encode(encoder, target_view)
        self.device.queue.submit([encoder.finish()])
