"""What the pass modules read: the scene and settings, and the choices make_plan made
once for all of them (the sky's source, the colour path, what is lit, the cube)."""

from __future__ import annotations

from dataclasses import dataclass

from ..pipeline_state import POSITION_LAYOUT, SPHERE_BUFFERS, PipelineSpec

# The WGSL files that give a shader its environment: the sky cube, the procedural
# formula itself, or the flat background.
ENVIRONMENT_FILES = {
    "cube": ("environment_cube",),
    "analytic": ("sky", "environment_sky"),
    "flat": ("environment_flat",),
}


@dataclass(frozen=True)
class PassContext:
    """The decisions every pass kind shares, made once by make_plan."""

    scene: object
    settings: object
    environment: str  # where the sky's light comes from: "cube", "analytic" or "flat"
    color: str  # scene.OUTPUT_COLORS
    lit: tuple  # what the irradiance lights: "floor", "spheres"
    cubemap: object  # the CubemapPlan, or None
    tone_map: tuple | None  # (operator, exposure) of the output stage, or None
    dither: bool  # the output stage dithers before an 8-bit write
    srgb_target: bool  # the target encodes what it is given (an -srgb format)
    sky_spheres: tuple  # the spheres reflecting the sky, then those with a probe
    probe_spheres: tuple
    sphere_triangles: int  # of one sphere's mesh (or silhouette polygon)
    # The physical sky's sun drawn per pixel (shaders/sun.wgsl): (its angular radius, the
    # cosine from the zenith below which a view ray meets the planet), or None.
    sun: tuple | None = None
    shadows: bool = False  # the spheres' shadows where the drawn sun lights a surface

    @property
    def raycast(self) -> bool:
        """True: spheres are ray cast in a polygon around their silhouette."""
        return self.settings.sphere == "analytic"

    @property
    def edges(self) -> bool:
        """True: silhouettes are drawn again, blended by their share of each pixel."""
        return self.settings.edges == "analytic"

    @property
    def camera_per_frame(self) -> tuple:
        """What a pass drawn from the camera writes each frame."""
        return () if self.scene.camera.fixed else ("camera",)

    def shader(self, environment: str, *files: str, own=False) -> tuple:
        """The WGSL files of a pass that samples ``environment`` (``own``: a probe's cube,
        which holds the sun as the probe's faces drew it): the sky's light where it is
        bound, and the sun's disc where the scene's passes draw it."""
        light = ("sky_light",) if self.cubemap is not None and self.cubemap.irradiance else ()
        drawn = self.sun is not None and not own
        sun = ("sun", "sun_drawn") if drawn else ("sun_none",)
        shadows = ("shadows",) if drawn and self.shadows else ("shadows_none",)
        sky = environment == "cube" and not own  # the sky's cube, with what it binds beside
        mirror = "reflections_filtered" if sky and self.footprint else "reflections_sharp"
        if environment == "analytic":  # the analytic sky: its sun's edge from the differentials
            mirror = "reflections_analytic"
        fresnel = "dfg" if sky and self.dfg else "dfg_none"
        return (
            "srgb",
            "common",
            *ENVIRONMENT_FILES[environment],
            mirror,
            fresnel,
            "footprint",
            *light,
            *sun,
            *shadows,
            *files,
        )

    @property
    def footprint(self) -> bool:
        """True: mirrors read the sky's radiance mips at their footprint."""
        return self.cubemap is not None and self.cubemap.footprint

    @property
    def dfg(self) -> bool:
        """True: rough metals take the split sum's DFG table."""
        return self.cubemap is not None and self.cubemap.dfg_size > 0

    def irradiance_file(self, surface: str) -> str:
        """Where a surface's diffuse light comes from: the sky cube's harmonics, the flat
        background, or nowhere (nothing is bound for it)."""
        if surface not in self.lit:
            return "irradiance_none"
        return "irradiance_sh" if self.scene.sky is not None else "irradiance_flat"

    def constants(
        self, environment: str, edged=False, lit=False, sky_mips=False, own=False, reflects=False
    ):
        """The override constants every scene pass sets, in one order: the sun's edge
        (the formula's), whether an edge pass follows, the colour path, how the cube's
        texels are decoded (``own``: a probe's cube holds linear light already), the
        diffuse light, the rough metals' mips (``sky_mips``: a sphere pass), and for a
        pass that reflects the sky (a sphere's, ``reflects``: the floor's) the footprint's
        chain and the rough metals' widening."""
        settings, cubemap = self.settings, self.cubemap
        constants = ()
        if environment == "analytic":  # the modules that hold sky.wgsl
            constants += (("sun_coverage", int(settings.sun_edge == "coverage")),)
        constants += (("edge_coverage", int(edged)),)
        if self.sun is not None and not own:
            radius, horizon = self.sun
            constants += (("sun_angular_radius", radius), ("horizon_cos", horizon))
        constants += (("linear_light", int(self.color == "srgb")),)
        if environment == "cube" and cubemap is not None:
            # Float texels of display values are decoded after sampling.
            display = cubemap.srgb and cubemap.format != "rgba8unorm" and not own
            constants += (("environment_display", int(display)),)
        if lit:
            constants += (("sky_lit", 1),)
        mips = cubemap is not None and cubemap.mip_levels > 1
        if sky_mips and mips and environment == "cube":
            constants += (("sky_mip_levels", float(cubemap.mip_levels)),)
        if (sky_mips or reflects) and environment == "cube" and self.footprint and not own:
            constants += (
                ("reflection_footprint", 1),
                ("footprint_size", float(cubemap.size)),
                ("footprint_levels", float(cubemap.radiance_levels)),
            )
        if sky_mips and mips and self.settings.specular_aa == "variance":
            constants += (("specular_aa", 1),)
        return constants

    def sky_state(self, vertex: str, fragment: str) -> PipelineSpec:
        """A pipeline of the sky's, drawn after the opaque passes at depth 1.0 (the
        skybox, the sun), from a mesh of positions."""
        return PipelineSpec(
            vertex,
            fragment,
            (POSITION_LAYOUT,),
            overlay="sky",
            constants=self.constants(self.environment),
            depth_format=self.settings.depth_format,
        )

    def sphere_state(self, constants: tuple, cull="front") -> PipelineSpec:
        """A sphere pipeline: the ray-cast polygon, or the mesh culled on ``cull``."""
        depth = self.settings.depth_format
        if self.raycast:  # one polygon facing the eye: nothing to cull
            return PipelineSpec(
                "vs_sphere_raycast",
                "fs_sphere_raycast",
                SPHERE_BUFFERS,
                constants=constants,
                depth_format=depth,
            )
        return PipelineSpec(
            "vs_sphere",
            "fs_sphere",
            SPHERE_BUFFERS,
            cull=cull,
            can_cull=True,
            constants=constants,
            depth_format=depth,
        )

    @property
    def sphere_pipeline(self) -> str:
        """The sphere pipeline's name, as ``plan`` prints it."""
        return "sphere raycast" if self.raycast else "sphere mesh"

    @property
    def sphere_files(self) -> tuple:
        """The WGSL files after the environment's for a sphere reflecting the sky."""
        raycast = ("sphere_raycast",) if self.raycast else ()
        return (self.irradiance_file("spheres"), "sphere", *raycast)

    @property
    def sphere_per_frame(self) -> tuple:
        """What a sphere pass writes each frame: the camera, animated metals."""
        animated = any(s.animated for s in self.scene.spheres)
        return self.camera_per_frame + (("materials",) if animated else ())


def environment_feature(environment: str, state: PipelineSpec) -> str:
    """How ``plan`` names the environment a pass samples."""
    if environment == "analytic":
        covered = state.constant("sun_coverage")
        return "env-analytic-covered" if covered else "env-analytic"
    return {"cube": "env", "flat": "background"}[environment]


def sphere_shape(state: PipelineSpec) -> tuple:
    """How ``plan`` names a sphere pipeline's shape."""
    ray_cast = state.fragment.startswith("fs_sphere_raycast")
    return ("raycast", "frag-depth") if ray_cast else ("mesh",)


def sky_binding(environment: str) -> str | None:
    """The environment a draw binds: the sky's cube, or none."""
    return "sky" if environment == "cube" else None
