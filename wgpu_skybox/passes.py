"""The passes of a frame, one small class each, built from the shared resources and a plan.

Every class has one constructor, ``(resources, plan)``, and one
``draw(render_pass, bindings)`` (the pass may be a render bundle encoder);
``PASS_CLASSES`` maps each ``PassKind`` a plan can name to its class, so a plan
cannot name a pass that nothing builds.
"""

from __future__ import annotations

from dataclasses import dataclass

from .frame_bindings import FrameBindings
from .geometry import floor_border, floor_quad, skybox_cube
from .meshes import CORNER_LAYOUT, POSITION_LAYOUT, SPHERE_INSTANCE_LAYOUT, Mesh
from .plan import PassKind, PassPlan
from .probe import SceneProbe
from .scene import TONE_MAPS
from .settings import RenderSettings


@dataclass(frozen=True)
class PipelineSpec:
    """What a pass's pipeline is made of, beyond its plan: entry points, vertex buffers,
    its depth state and blending, and the sphere culling it is first built with.

    The desktop builds its pipelines from it and ``wgpu-skybox web`` writes it into
    the page's scene.json, so both build the same states.
    """

    vertex: str
    fragment: str
    buffers: tuple
    overlay: str | None = None  # "sky" or "edges": drawn after the opaque passes
    # (see gpu_resources.depth_stencil_state)
    blend: bool = False  # blended by the fragment's alpha (an edge's share)
    cull: str = "none"  # the usual culling; "none" where culling is never allowed
    can_cull: bool = False
    constants: tuple = ()  # (name, value) of the WGSL override constants it sets


_SPHERE_BUFFERS = (POSITION_LAYOUT, SPHERE_INSTANCE_LAYOUT)
_EDGE_PASSES = {PassKind.FLOOR: PassKind.FLOOR_EDGES, PassKind.SPHERES: PassKind.SPHERE_EDGES}
# The passes whose spheres reflect the sky's cube (and so its mips, when rough).
_SKY_SPHERES = (PassKind.SPHERES, PassKind.PROBES, PassKind.SPHERE_EDGES)
# The passes whose surfaces may be diffuse, lit by the irradiance.
_LIT_PASSES = {
    PassKind.SPHERES: "spheres",
    PassKind.SPHERE_EDGES: "spheres",
    PassKind.FLOOR: "floor",
    PassKind.FLOOR_EDGES: "floor",
}


def pipeline_spec(pass_plan: PassPlan, settings: RenderSettings, plan=None) -> PipelineSpec:
    """The pipeline of one planned pass under ``settings`` (``plan``: the whole plan,
    which says whether an edge pass follows it)."""
    kind = pass_plan.kind
    constants = ()
    if pass_plan.environment == "analytic":  # the modules that hold sky.wgsl
        constants += (("sun_coverage", int(settings.sun_edge == "coverage")),)
    # A pass followed by its edge pass leaves the pixels its silhouette crosses.
    edged = plan is not None and kind in _EDGE_PASSES and plan.pass_named(_EDGE_PASSES[kind])
    constants += (("edge_coverage", int(bool(edged))),)
    if plan is not None:  # the seed's display colours taken to linear light, or not
        constants += (("linear_light", int(plan.color == "srgb")),)
        cube = plan.cubemap
        if pass_plan.environment == "cube" and cube is not None:
            # Float texels of display values are decoded after sampling; a probe's own
            # cube holds linear light already.
            display = cube.srgb and cube.format != "rgba8unorm"
            display = display and kind is not PassKind.PROBE_SPHERES
            constants += (("environment_display", int(display)),)
        if _LIT_PASSES.get(kind) in plan.lit:
            constants += (("sky_lit", 1),)
    sky_mips = plan is not None and plan.cubemap is not None and plan.cubemap.mip_levels > 1
    if sky_mips and pass_plan.environment == "cube" and kind in _SKY_SPHERES:
        constants += (("sky_mip_levels", float(plan.cubemap.mip_levels)),)
    if kind is PassKind.SKYBOX:
        return PipelineSpec(
            "vs_skybox", "fs_skybox", (POSITION_LAYOUT,), overlay="sky", constants=constants
        )
    if kind is PassKind.FLOOR_EDGES:
        return PipelineSpec(
            "vs_floor_edge",
            "fs_floor_edge",
            (CORNER_LAYOUT,),
            overlay="edges",
            blend=True,
            constants=constants + (("checker_filtered", int(settings.checker == "filtered")),),
        )
    if kind is PassKind.FLOOR:
        # Shaded once a pixel when MSAA is asked to resolve coverage only.
        pixel = settings.msaa > 1 and settings.msaa_shading == "pixel"
        entries = ("vs_floor_pixel", "fs_floor_pixel") if pixel else ("vs_floor", "fs_floor")
        constants += (("checker_filtered", int(settings.checker == "filtered")),)
        return PipelineSpec(*entries, (CORNER_LAYOUT,), constants=constants)
    if kind is PassKind.SPHERE_EDGES:  # blending sees each pixel once: one proxy polygon
        return PipelineSpec(
            "vs_sphere_raycast",
            "fs_sphere_raycast_edge",
            _SPHERE_BUFFERS,
            overlay="edges",
            blend=True,
            constants=constants,
        )
    if settings.sphere == "analytic":  # one polygon facing the eye: nothing to cull
        return PipelineSpec(
            "vs_sphere_raycast", "fs_sphere_raycast", _SPHERE_BUFFERS, constants=constants
        )
    # From outside a sphere the mesh's far side is exactly the hidden half; a
    # probe's face views are mirrored, which flips which side that is.
    usual = "back" if kind is PassKind.PROBES else "front"
    return PipelineSpec(
        "vs_sphere", "fs_sphere", _SPHERE_BUFFERS, cull=usual, can_cull=True, constants=constants
    )


class _SpherePipelines:
    """A sphere pass's pipeline, with the mesh's far side culled when the eye allows.

    From outside a sphere the triangles facing away are exactly the hidden ones, so
    culling them (half the mesh) leaves the image as it was; with the eye inside or
    on a sphere nothing may be culled. The ray-cast sphere's proxy is one polygon
    facing the eye and is never culled. The usual variant is built at once, the other
    on first use.
    """

    def __init__(self, resources, plan):
        self.resources, self.plan = resources, plan
        self.spec = spec = pipeline_spec(plan, resources.settings, resources.plan)
        self.get(FrameBindings(None, None, sphere_cull=spec.cull))  # the usual one, now

    def get(self, bindings: FrameBindings):
        """The pipeline for the culling these bindings allow."""
        cull = bindings.sphere_cull if self.spec.can_cull else "none"
        return self.resources.pipeline(self.plan, self.spec, cull=cull)


class SkyboxPass:
    """The sky, drawn last at depth 1.0 where nothing else was drawn."""

    kind = PassKind.SKYBOX

    def __init__(self, resources, plan):
        self.mesh = Mesh(resources.device, "skybox", *skybox_cube())
        spec = pipeline_spec(plan, resources.settings, resources.plan)
        self.pipeline = resources.pipeline(plan, spec)

    def draw(self, render_pass, bindings: FrameBindings) -> None:
        """Draw the cube around the camera."""
        render_pass.set_pipeline(self.pipeline)
        self.mesh.draw(render_pass)


class FloorPass:
    """The polished checker floor."""

    kind = PassKind.FLOOR
    mesh_name, make_mesh = "floor", staticmethod(floor_quad)

    def __init__(self, resources, plan):
        self.mesh = Mesh(resources.device, self.mesh_name, *self.make_mesh())
        spec = pipeline_spec(plan, resources.settings, resources.plan)
        self.pipeline = resources.pipeline(plan, spec)

    def draw(self, render_pass, bindings: FrameBindings) -> None:
        """Draw the floor's two triangles."""
        render_pass.set_pipeline(self.pipeline)
        self.mesh.draw(render_pass)


class SpheresPass:
    """Every sphere reflecting the sky, in one instanced draw (they come first)."""

    kind = PassKind.SPHERES

    def __init__(self, resources, plan):
        self.resources, self.instances = resources, plan.instances
        self.pipeline = _SpherePipelines(resources, plan)

    def draw(self, render_pass, bindings: FrameBindings) -> None:
        """Draw instances 0 .. instances - 1."""
        render_pass.set_pipeline(self.pipeline.get(bindings))
        render_pass.set_vertex_buffer(1, self.resources.instance_buffer)
        self.resources.sphere_mesh.draw(render_pass, self.instances)


class ProbesPass:
    """The cube maps of the spheres that reflect the scene, and their re-rendering.

    In the frame's own pass it draws nothing. Inside one probe's faces it draws the
    other probe spheres reflecting the sky (one bounce), with its own pipeline.
    """

    kind = PassKind.PROBES

    def __init__(self, resources, plan):
        self.resources = resources
        self.pipeline = _SpherePipelines(resources, plan)
        spheres = resources.scene.spheres
        first = sum(s.reflects == "sky" for s in spheres)  # probe spheres follow them
        probe_spheres = [s for s in spheres if s.reflects == "scene"]
        self.probes = [
            SceneProbe(resources, first + k, sphere) for k, sphere in enumerate(probe_spheres)
        ]

    def draw(self, render_pass, bindings: FrameBindings) -> None:
        """Inside a probe: the other probe spheres, as mirrors of the sky."""
        if bindings.inside_probe is None:
            return
        render_pass.set_pipeline(self.pipeline.get(bindings))
        render_pass.set_vertex_buffer(1, self.resources.instance_buffer)
        for probe in self.probes:
            if probe.instance != bindings.inside_probe:
                self.resources.sphere_mesh.draw(render_pass, 1, probe.instance)

    def encode(self, encoder, passes, environment) -> None:
        """Record every probe's six face renders of ``passes``."""
        for probe in self.probes:
            probe.encode(encoder, passes, environment)

    @property
    def memory_bytes(self) -> int:
        """Texel memory of all the probes."""
        return sum(p.memory_bytes for p in self.probes)


class ProbeSpheresPass:
    """The spheres that reflect the scene, each with its own probe's cube bound."""

    kind = PassKind.PROBE_SPHERES

    def __init__(self, resources, plan):
        self.resources = resources
        self.pipeline = _SpherePipelines(resources, plan)

    def draw(self, render_pass, bindings: FrameBindings) -> None:
        """One draw a probe sphere (inside a probe, ProbesPass draws them instead)."""
        if bindings.inside_probe is not None:
            return
        render_pass.set_pipeline(self.pipeline.get(bindings))
        render_pass.set_vertex_buffer(1, self.resources.instance_buffer)
        for probe in bindings.probes:
            render_pass.set_bind_group(1, probe.bind_group)
            self.resources.sphere_mesh.draw(render_pass, 1, probe.instance)
        if bindings.environment is not None:
            render_pass.set_bind_group(1, bindings.environment)


class ToneMapPass:
    """The output of a frame drawn in float colour (an HDR sky, or linear light): the
    scene's colour exposed, tone mapped and sRGB-encoded into the target in a pass of
    its own (the renderer draws it after the scene pass)."""

    kind = PassKind.TONE_MAP

    def __init__(self, resources, plan):
        import wgpu

        from .wgsl import shader_source

        device = resources.device
        operator, exposure = resources.plan.tone_map
        module = device.create_shader_module(label="tone map shader", code=shader_source("tonemap"))
        self.layout = device.create_bind_group_layout(
            label="tone map bind group layout",
            entries=[
                {
                    "binding": 0,
                    "visibility": wgpu.ShaderStage.FRAGMENT,
                    "texture": {"sample_type": "unfilterable-float"},
                }
            ],
        )
        constants = {
            "exposure": exposure,
            "tone_operator": TONE_MAPS.index(operator),
            "encode_srgb": int(resources.plan.color == "srgb"),
        }
        self.pipeline = device.create_render_pipeline(
            label=plan.pipeline,
            layout=device.create_pipeline_layout(bind_group_layouts=[self.layout]),
            vertex={"module": module, "entry_point": "vs_tone_map", "buffers": []},
            primitive={"topology": "triangle-list"},
            fragment={
                "module": module,
                "entry_point": "fs_tone_map",
                "constants": constants,
                "targets": [{"format": resources.target_format}],
            },
        )
        resources.stats.pipelines_created += 1
        self.device, self.bind_group = device, None

    def bind(self, scene_view) -> None:
        """Read the scene's float colour from ``scene_view`` (after each resize)."""
        self.bind_group = self.device.create_bind_group(
            label="tone map bind group",
            layout=self.layout,
            entries=[{"binding": 0, "resource": scene_view}],
        )

    def draw(self, render_pass, bindings=None) -> None:
        """The full-screen triangle, into the target."""
        render_pass.set_pipeline(self.pipeline)
        render_pass.set_bind_group(0, self.bind_group)
        render_pass.draw(3)


class FloorEdgesPass(FloorPass):
    """The pixels the floor's border crosses, drawn over the sky by the floor's share;
    only the ring along the border is drawn."""

    kind = PassKind.FLOOR_EDGES
    mesh_name, make_mesh = "floor border", staticmethod(floor_border)


class SphereEdgesPass(SpheresPass):
    """The pixels the sky's spheres' silhouettes cross, blended by the spheres' share."""

    kind = PassKind.SPHERE_EDGES


PASS_CLASSES = {
    cls.kind: cls
    for cls in (
        SpheresPass,
        ProbesPass,
        ProbeSpheresPass,
        FloorPass,
        SkyboxPass,
        FloorEdgesPass,
        SphereEdgesPass,
        ToneMapPass,
    )
}
assert set(PASS_CLASSES) == set(PassKind), "every kind of pass needs a class"
