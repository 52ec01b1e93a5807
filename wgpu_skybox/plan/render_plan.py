"""The render plan: derived from a scene and the settings, it decides what exists.

Nothing the plan leaves out is created: no cube map without a sky, no pipeline,
buffer or draw for an absent floor or for zero spheres, no cube binding for a floor
that does not reflect. ``wgpu-skybox plan`` prints it.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, replace
from enum import Enum

from ..model.geometry import SILHOUETTE_SIDES
from ..model.scene import SEED_SCENE, Scene
from ..model.settings import (
    SEED_SETTINGS,
    RenderSettings,
    check_knobs_apply,
    knobs_for,
    resolve_settings,
    sky_kind,
)
from ..runtime.arguments import check_instance
from ..skies.colour import srgb_to_linear
from ..skies.texels import TEXEL_BYTES
from .pipeline_state import CORNER_LAYOUT, POSITION_LAYOUT, SPHERE_BUFFERS, PipelineSpec


@dataclass(frozen=True)
class CubemapPlan:
    """The sky cube map: its size, format and how it is made."""

    size: int
    format: str
    bake: str  # "cpu" or "gpu"
    quantize: str
    sun: tuple
    sun_edge: str = "step"  # or "coverage": the disc's share of each texel
    layout: str = "procedural"  # or the images it is read from: faces, (vertical) cross, equirect
    sources: tuple = ()  # the image files read
    source_size: tuple = ()  # a panorama's (width, height), converted on the GPU
    mip_levels: int = 1  # above 1: a GGX-prefiltered chain for rough metals
    prefilter_samples: int = 0
    # True: the texels are display (sRGB-encoded) values, decoded to linear light when
    # sampled (8-bit: through an sRGB view, before filtering; float: in the shader).
    srgb: bool = False
    clamped: int = 0  # negative values of HDR images clamped to 0 (lossy codecs)
    # True: the sky's irradiance as order-2 spherical harmonics, for diffuse surfaces.
    irradiance: bool = False
    # The physical sky's compute passes (atmosphere.AtmospherePlan), or None.
    atmosphere: object = None

    @property
    def memory_bytes(self) -> int:
        """Bytes of texel memory the cube map takes, its mip chain included."""
        texels = sum(max(1, self.size >> k) ** 2 for k in range(self.mip_levels))
        return 6 * texels * TEXEL_BYTES[self.format]


class PassKind(Enum):
    """The kinds of pass a plan can name; each is drawn by the executor from its state and
    draws (executor.py, and the page's drawPasses)."""

    SPHERES = "sphere"  # spheres reflecting the sky: one instanced draw
    PROBES = "sphere probe"  # the cube maps of spheres reflecting the scene
    PROBE_SPHERES = "sphere scene-reflection"  # those spheres, each with its own cube
    FLOOR = "floor"
    SKYBOX = "skybox"
    # Drawn after the sky: the pixels a silhouette crosses, blended by their share.
    FLOOR_EDGES = "floor edges"
    SPHERE_EDGES = "sphere edges"
    # The frame drawn in float colour (an HDR sky, or linear light), then exposed, tone
    # mapped and encoded into the target.
    TONE_MAP = "tone map"


@dataclass(frozen=True)
class DrawPlan:
    """One draw of a pass: a mesh, a range of instances, the environment bound (group 1:
    "sky", "probe K", or None when the shader samples no cube), and where it is drawn:
    "everywhere" (the frame and every probe face), "outside probes" (the frame only),
    "inside probes" (the probe faces of every other sphere's probe), or "output" (the
    output pass, after the scene)."""

    mesh: str  # "skybox", "floor", "floor border", "sphere" or "fullscreen"
    first: int = 0
    count: int = 1
    environment: str | None = None
    where: str = "everywhere"


@dataclass(frozen=True)
class PassPlan:
    """One pass of the frame: what it draws, with which pipeline and features."""

    kind: PassKind
    pipeline: str
    features: tuple
    instances: int
    per_frame: tuple
    environment: str  # which environment source its shader is built with
    shader: tuple = field(default=())  # the WGSL files joined for its module
    state: PipelineSpec | None = None  # its render pipeline, as data
    draws: tuple = ()  # its DrawPlans, in order

    @property
    def name(self) -> str:
        """The pass's name, as ``plan`` prints it."""
        return self.kind.value


@dataclass(frozen=True)
class FrameConstants:
    """The part of the frame uniforms (uniforms.FRAME_DTYPE) the scene fixes: the sun,
    the background (as the shaders take it: a display colour) and the floor."""

    sun: tuple
    background: tuple
    floor: object | None


@dataclass(frozen=True)
class ProbePlan:
    """A sphere that reflects the scene: its instance, its cube's face size, where it sits,
    and how the other spheres may be culled in its (mirrored) face views."""

    instance: int
    size: int
    center: tuple
    radius: float
    near: float
    far: float
    cull: str


@dataclass(frozen=True)
class RenderPlan:
    """What the renderer builds for a scene, and what each frame does."""

    cubemap: CubemapPlan | None
    passes: tuple
    per_frame: tuple  # what a frame writes before it draws
    static: bool  # True: nothing changes with time, draw on demand
    probe_sizes: tuple = ()  # the face size of each sphere's own cube map
    sphere_mesh: tuple | None = None  # (vertices, triangles) of the one sphere mesh
    triangles_per_frame: int = 0  # the probes' six faces included
    msaa: int = 1
    supersample: int = 1
    tone_map: tuple | None = None  # (operator, exposure) of the output pass, if any
    color: str = "seed"  # how colours reach the frame (scene.OUTPUT_COLORS)
    # What is lit by the irradiance (of the sky, or of the background): "floor", "spheres"
    lit: tuple = ()
    # What the executors need beyond the passes, decided here once:
    spheres: tuple = ()  # the scene's spheres in instance order (the sky's mirrors first)
    probes: tuple = ()  # a ProbePlan for each sphere with its own cube
    sphere_shape: tuple = ()  # ("silhouette", sides) or ("uv", bands, segments)
    depth_format: str = "depth24plus"
    clear_colour: tuple = (0.0, 0.0, 0.0)  # the background, in the light it is drawn in
    frame_constants: FrameConstants | None = None  # the frame uniforms the scene fixes
    camera: object | None = None  # the scene's CameraRig: each frame's camera comes from it
    sky_kind: str = "procedural"  # settings.SKY_KINDS: which of the sky's knobs apply

    @property
    def scene_format(self) -> str | None:
        """The colour format the scene is drawn in before the target: float for an HDR
        sky's tone map, else None (the target's own)."""
        return "rgba16float" if self.tone_map is not None else None

    def memory_bytes(self, size=(640, 480)) -> dict:
        """GPU memory in bytes: ``scene`` (any frame size) and ``frame`` at ``size``;
        ``host``: what the host holds for its recorded draws and probes (memory.py)."""
        from .memory import frame_allocations, host_allocations, scene_allocations

        scene = sum(p.bytes for p in scene_allocations(self))
        frame = sum(p.bytes for p in frame_allocations(self, *size))
        host = sum(p.bytes for p in host_allocations(self))
        return {"scene": scene, "frame": frame, "host": host, "size": list(size)}

    def pass_named(self, name: str | PassKind) -> PassPlan | None:
        """The pass of that kind (or name), or None when the plan leaves it out."""
        kind = PassKind(name)
        return next((p for p in self.passes if p.kind is kind), None)

    def to_json(self) -> dict:
        """The plan as plain JSON data (keys ``cubemap`` and ``passes``)."""
        return _without_negative_zero(self._json())

    def _json(self) -> dict:
        cubemap = None
        if self.cubemap is not None:
            cubemap = asdict(self.cubemap) | {"memory_bytes": self.cubemap.memory_bytes}
        passes = [
            {
                "name": p.name,
                "pipeline": p.pipeline,
                "features": list(p.features),
                "instances": p.instances,
                "per_frame": list(p.per_frame),
                "environment": p.environment,
                "shader": list(p.shader),
            }
            for p in self.passes
        ]
        return {
            "cubemap": cubemap,
            "passes": passes,
            "per_frame": list(self.per_frame),
            "static": self.static,
            "triangles_per_frame": self.triangles_per_frame,
            "tone_map": list(self.tone_map) if self.tone_map else None,
            "color": self.color,
            "lit": list(self.lit),
            "sky_knobs": self.sky_knobs(),
        }

    def sky_knobs(self) -> dict:
        """Which of the knobs that belong to a sky apply to this one and which do not
        (settings.knobs_for, from the one table settings.SKY_KNOBS)."""
        return {"sky": self.sky_kind} | knobs_for(self.sky_kind)

    def describe(self, cached_at: str | None = None) -> str:
        """A human-readable summary, one line a pass (``cached_at``: where the baked
        cube map already is, said under its line)."""
        lines = []
        if self.cubemap is None:
            lines.append("cubemap: none")
        else:
            c = self.cubemap
            if c.layout == "procedural":
                made = f"baked on the {c.bake.upper()} ({c.quantize}"
                made += ", sun edge covered)" if c.sun_edge == "coverage" else ")"
            elif c.layout == "equirect":
                width, height = c.source_size
                made = f"converted on the GPU from the {width}x{height} panorama {c.sources[0]}"
            elif c.layout == "faces":
                made = "read from the face images " + ", ".join(c.sources)
            elif c.layout == "atmosphere":
                model = c.atmosphere.model
                made = (
                    f"the atmosphere baked on the GPU (sun at {model.sun_elevation + 0.0:g} "
                    f"deg, azimuth {model.sun_azimuth + 0.0:g}; effects: "
                    f"{', '.join(model.effects)})"
                )
            else:
                made = f"cut from the {c.layout} {c.sources[0]}"
            if c.clamped:
                made += f", clamped {c.clamped:,} negative values"
            if c.srgb:
                made += ", sRGB texels decoded to linear light"
            if c.mip_levels > 1:
                made += f", {c.mip_levels - 1} GGX-prefiltered mips ({c.prefilter_samples} samples)"
            if c.irradiance:
                made += ", irradiance as order-2 spherical harmonics (on the GPU)"
            lines.append(
                f"cubemap: 6 x {c.size}x{c.size} {c.format}, {made}, "
                f"{c.memory_bytes / 2**20:.2f} MiB"
            )
            if cached_at is not None:
                lines.append(f"  (cached: {cached_at}, no bake needed)")
            if c.atmosphere is not None:
                for p in c.atmosphere.passes:
                    width, height = p.size
                    where = "6 x " if p.target == "cube" else ""
                    again = "re-run when the sun moves" if p.sun else "once"
                    lines.append(
                        f"  atmosphere pass {p.name}: {where}{width}x{height}, {p.steps}, "
                        f"{p.memory_bytes / 2**20:.2f} MiB, {again}"
                    )
                if c.atmosphere.model.has("sun_disc"):
                    lines.append("  " + _sun_disc_line(c.atmosphere.model, c.size, c.format))
        for p in self.passes:
            per_frame = ", ".join(p.per_frame) or "nothing"
            lines.append(
                f"pass {p.name}: pipeline {p.pipeline!r}, {p.instances} instance(s), "
                f"features [{', '.join(p.features)}], per frame: {per_frame}"
            )
        lines.append(
            "each frame writes: " + (", ".join(self.per_frame) or "nothing (drawn on demand)")
        )
        lines.append(f"triangles per frame: {self.triangles_per_frame:,}")
        if self.color == "srgb":
            lines.append("colour: lit in linear light, encoded to sRGB on output")
        else:
            lines.append("colour: the seed's (the formula's values written as they are)")
        knobs = self.sky_knobs()
        applies = [
            name if values is None else f"{name} ({' or '.join(values)})"
            for name, values in knobs["applies"].items()
        ]
        others = [
            f"{name} (only {values[0]})" if values else name
            for name, values in knobs["does_not_apply"].items()
        ]
        sky = {
            "procedural": "the procedural sky",
            "image": "an image sky",
            "atmosphere": "the atmosphere",
            "none": "no sky",
        }[self.sky_kind]
        line = f"knobs for {sky}: apply: {', '.join(applies) or 'none'}"
        if others:
            line += f"; do not apply (an error if given): {', '.join(others)}"
        if knobs["changes_nothing"]:
            line += f"; change nothing: {', '.join(knobs['changes_nothing'])}"
        lines.append(line)
        return "\n".join(lines)

    def describe_memory(self, size=(640, 480)) -> str:
        """One line: the GPU memory of the scene and of a frame at ``size``, and the
        host's for its recorded draws and probes."""
        from .memory import mib, recorded_draws

        memory = self.memory_bytes(size)
        return (
            f"GPU memory: {mib(memory['scene'])} for the scene + {mib(memory['frame'])} "
            f"for a {size[0]}x{size[1]} frame; host memory: {mib(memory['host'])} for "
            f"{recorded_draws(self):,} recorded draws and {len(self.probes)} "
            + ("probe" if len(self.probes) == 1 else "probes")
        )


def _sun_disc_line(model, face_size: int, cube_format: str) -> str:
    """What the cube keeps of the sun's disc: all its energy while its brightest texel
    can fit the format, else that it may be clipped and what keeps it."""
    from ..model.atmosphere import LARGEST, sun_disc_peak

    peak = sun_disc_peak(model, face_size)
    across = f"{math.degrees(2 * model.sun_angular_radius):.3g} deg across"
    if peak <= LARGEST[cube_format]:
        return f"sun disc: {across}, up to {peak:.3g} a texel, its energy kept"
    return (
        f"sun disc: {across}, up to {peak:.3g} a texel, past {cube_format}'s "
        f"{LARGEST[cube_format]:g}: its energy may be clipped (rgba32float keeps it)"
    )


def make_plan(scene: Scene = SEED_SCENE, settings: RenderSettings = SEED_SETTINGS) -> RenderPlan:
    """Derive the render plan of ``scene`` under ``settings``."""
    check_instance(scene, "scene", Scene)
    settings = resolve_settings(settings)
    check_knobs_apply(scene.sky, settings)  # each knob does what it says for this sky
    has_sky = scene.sky is not None
    if not has_sky:
        environment = "flat"
    elif settings.sky == "analytic":  # the procedural sky's formula (check_knobs_apply)
        environment = "analytic"
    else:
        environment = "cube"
    env_files = {
        "cube": ("environment_cube",),
        "analytic": ("sky", "environment_sky"),
        "flat": ("environment_flat",),
    }

    color = scene.output_color
    # Diffuse surfaces take the sky's irradiance, computed from the cube only for them.
    lit = ()
    if scene.floor is not None and scene.floor.lit == "sky":
        lit += ("floor",)
    if any(s.diffuse for s in scene.spheres):
        lit += ("spheres",)
    if lit and environment == "analytic":
        raise ValueError("diffuse light is the sky cube's irradiance: leave out --sky analytic")

    # Rough metals sample the sky's prefiltered mips; nothing is built without them.
    rough = any(s.roughness > 0.0 for s in scene.spheres)
    if rough and environment == "analytic":
        raise ValueError(
            "rough metals sample the sky cube's prefiltered mips: leave out --sky analytic"
        )
    mip_levels = 1
    if rough and environment == "cube":  # down to 8 x 8 texels a face
        mip_levels = max(1, scene.sky.face_size.bit_length() - 1 - 2)

    camera_moves = not scene.camera.fixed
    animated = any(s.animated for s in scene.spheres)
    passes = []

    sky_spheres = [s for s in scene.spheres if s.reflects == "sky"]
    probe_spheres = [s for s in scene.spheres if s.reflects == "scene"]
    raycast = settings.sphere == "analytic"
    # Where a diffuse surface's light comes from: the sky cube's harmonics, the flat
    # background, or nowhere (no surface is diffuse, and nothing is bound for it).
    irradiance_file = "irradiance_none"
    if lit:
        irradiance_file = "irradiance_sh" if has_sky else "irradiance_flat"
    sphere_irradiance = irradiance_file if "spheres" in lit else "irradiance_none"
    floor_irradiance = irradiance_file if "floor" in lit else "irradiance_none"
    sphere_files = (sphere_irradiance, "sphere") + (("sphere_raycast",) if raycast else ())
    sphere_pipeline = "sphere raycast" if raycast else "sphere mesh"
    sphere_per_frame = ("camera",) if camera_moves else ()
    if animated:
        sphere_per_frame += ("materials",)

    if sky_spheres:
        passes.append(
            PassPlan(
                kind=PassKind.SPHERES,
                pipeline=sphere_pipeline,
                features=(),
                instances=len(sky_spheres),
                per_frame=sphere_per_frame,
                environment=environment,
                shader=("common", *env_files[environment], *sphere_files),
            )
        )

    if probe_spheres:
        # What a probe sees moves only when another sphere's metal changes: the
        # probe sits at its sphere's centre, independent of the camera.
        sees_motion = any(
            other.animated
            for probe in probe_spheres
            for other in scene.spheres
            if other is not probe
        )
        passes.append(
            PassPlan(
                kind=PassKind.PROBES,
                # Six face renders of the scene's own passes; its pipeline draws the
                # other probe spheres inside them, reflecting the sky (one bounce).
                pipeline=sphere_pipeline,
                features=(),
                instances=len(probe_spheres),
                per_frame=("re-render",) if sees_motion else (),
                environment=environment,
                # Inside a probe the other spheres reflect the sky: the plain sphere
                # pipeline (shared with the "sphere" pass when there is one).
                shader=("common", *env_files[environment], *sphere_files),
            )
        )
        passes.append(
            PassPlan(
                kind=PassKind.PROBE_SPHERES,
                pipeline=f"{sphere_pipeline} (probe)",
                features=(),
                instances=len(probe_spheres),
                per_frame=sphere_per_frame,
                environment="cube",
                shader=("common", "environment_cube", "irradiance_none", *sphere_files[1:]),
            )
        )

    if scene.floor is not None:
        reflects = scene.floor.reflection > 0.0
        floor_env = environment if reflects else "flat"
        passes.append(
            PassPlan(
                kind=PassKind.FLOOR,
                pipeline="floor" if reflects else "floor matte",
                features=(),
                instances=1,
                per_frame=("camera",) if camera_moves else (),
                environment=floor_env,
                shader=("common", *env_files[floor_env], floor_irradiance, "floor"),
            )
        )

    if has_sky:
        passes.append(
            PassPlan(
                kind=PassKind.SKYBOX,
                pipeline="skybox",
                features=(),
                instances=1,
                per_frame=("camera",) if camera_moves else (),
                environment=environment,
                shader=("common", *env_files[environment], "skybox"),
            )
        )

    if settings.edges == "analytic":
        floor_pass = next((p for p in passes if p.kind is PassKind.FLOOR), None)
        if floor_pass is not None:
            passes.append(
                replace(
                    floor_pass,
                    kind=PassKind.FLOOR_EDGES,
                    pipeline=f"{floor_pass.pipeline} edges",
                    features=(),
                )
            )
        sphere_pass = next((p for p in passes if p.kind is PassKind.SPHERES), None)
        if sphere_pass is not None and raycast:  # a mesh's silhouette is a polygon
            passes.append(
                replace(
                    sphere_pass,
                    kind=PassKind.SPHERE_EDGES,
                    pipeline="sphere raycast edges",
                    features=(),
                )
            )

    # Only an HDR sky, or linear light, builds an output stage: the seed writes its
    # formula's values straight into the target.
    tone_map = None
    hdr = has_sky and scene.sky.hdr
    if hdr:
        tone_map = (scene.sky.tone_map, scene.sky.exposure)
    elif color == "srgb":
        tone_map = ("none", 1.0)
    if tone_map is not None:
        encoding = "srgb out" if color == "srgb" else "linear out"
        passes.append(
            PassPlan(
                kind=PassKind.TONE_MAP,
                pipeline=f"tone map ({tone_map[0]}, {encoding})",
                features=(),
                instances=1,
                per_frame=(),
                environment="flat",
                shader=("tonemap",),
            )
        )

    cubemap = None
    if environment == "cube":  # a sky sampled from a cube: the skybox pass needs it
        sky = scene.sky
        images = not sky.procedural
        if sky.hdr:  # float images: half floats, or full ones when the settings ask
            texel_format = (
                "rgba32float" if settings.texel_format == "rgba32float" else "rgba16float"
            )
        else:  # 8-bit images are read as they are
            texel_format = "rgba8unorm" if images else settings.texel_format
        clamped = 0
        if sky.hdr:
            from ..skies.images import clamped_values

            clamped = sum(clamped_values(path) for path in dict.fromkeys(sky.sources))
        atmosphere = None
        if sky.layout == "atmosphere":
            from ..model.atmosphere import atmosphere_plan

            texels = sum(max(1, sky.face_size >> k) ** 2 for k in range(mip_levels))
            cube_bytes = 6 * texels * TEXEL_BYTES[texel_format]
            atmosphere = atmosphere_plan(
                sky.atmosphere, settings, sky.face_size, texel_format, cube_bytes
            )
            images = False
        cubemap = CubemapPlan(
            size=sky.face_size,
            format=texel_format,
            bake="gpu"
            if sky.layout in ("equirect", "atmosphere")
            else ("cpu" if images else settings.bake),
            quantize="round" if images or atmosphere else settings.quantize,
            sun=sky.sun,
            sun_edge="step" if images or atmosphere else settings.sun_edge,
            layout=sky.layout,
            sources=sky.sources,
            source_size=sky.image_size,
            mip_levels=mip_levels,
            prefilter_samples=settings.prefilter_samples if mip_levels > 1 else 0,
            srgb=color == "srgb" and not sky.hdr,
            clamped=clamped,
            irradiance=bool(lit),
            atmosphere=atmosphere,
        )
    per_frame = (("camera",) if camera_moves else ()) + (("materials",) if animated else ())
    if any("re-render" in p.per_frame for p in passes):
        per_frame += ("probes",)
    sphere_mesh = None
    if scene.spheres:
        if raycast:
            # The polygon around its silhouette each ray-cast sphere is drawn as.
            sphere_mesh = (SILHOUETTE_SIDES, SILHOUETTE_SIDES - 2)
        else:
            bands, segments = settings.sphere_bands, settings.sphere_segments
            sphere_mesh = ((bands + 1) * (segments + 1), 2 * bands * segments)
    per_sphere = sphere_mesh[1] if sphere_mesh else 0
    rest = (2 if scene.floor is not None else 0) + (12 if has_sky else 0)
    count = len(scene.spheres)
    probe_face = (count - 1) * per_sphere + rest  # a probe leaves its own sphere out
    triangles = count * per_sphere + rest + 6 * len(probe_spheres) * probe_face
    for p in passes:  # the edge passes draw the floor and the sky's spheres again
        if p.kind is PassKind.FLOOR_EDGES:
            triangles += 8  # the ring along the border
        elif p.kind is PassKind.TONE_MAP:
            triangles += 1
        elif p.kind is PassKind.SPHERE_EDGES:
            triangles += p.instances * per_sphere
    # Everything after the plan reads these fields only: the pipeline of each pass,
    # what it draws, the spheres in instance order, the probes.
    first_probe = len(sky_spheres)
    kinds = {p.kind for p in passes}
    passes = [
        replace(
            p,
            state=_pipeline_state(p, settings, kinds, cubemap, color, lit, tone_map),
            draws=_draws(p, len(sky_spheres), first_probe, len(probe_spheres)),
        )
        for p in passes
    ]
    passes = [replace(p, features=_features(p)) for p in passes]  # the text, from the data
    probes = tuple(
        ProbePlan(
            instance=first_probe + k,
            size=sphere.probe_size,
            center=sphere.center,
            radius=sphere.radius,
            # Just outside the sphere itself, out to the scene camera's far plane.
            near=max(1e-4, 0.01 * sphere.radius),
            far=max(scene.camera.far, 10.0 * sphere.radius),
            cull=_probe_cull(scene, sphere),
        )
        for k, sphere in enumerate(probe_spheres)
    )
    shape = ()
    if scene.spheres:
        shape = (
            ("silhouette", SILHOUETTE_SIDES)
            if raycast
            else ("uv", settings.sphere_bands, settings.sphere_segments)
        )
    background = scene.background
    clear = tuple(srgb_to_linear(c) for c in background) if color == "srgb" else background
    return RenderPlan(
        spheres=tuple(sky_spheres + probe_spheres),
        probes=probes,
        sphere_shape=shape,
        depth_format=settings.depth_format,
        clear_colour=clear,
        frame_constants=FrameConstants(scene.sun, background, scene.floor),
        camera=scene.camera,
        sky_kind=sky_kind(scene.sky),
        cubemap=cubemap,
        passes=tuple(passes),
        per_frame=per_frame,
        static=not per_frame,
        probe_sizes=tuple(s.probe_size for s in probe_spheres),
        sphere_mesh=sphere_mesh,
        triangles_per_frame=triangles,
        msaa=settings.msaa,
        supersample=settings.supersample,
        tone_map=tone_map,
        color=color,
        lit=lit,
    )


def _without_negative_zero(value):
    """``value`` with each -0.0 made 0.0 (x + 0.0 is 0.0 for either zero): a plan never
    prints "-0" (a sun at azimuth -0, a sun vector's -0 component)."""
    if isinstance(value, float):
        return value + 0.0
    if isinstance(value, dict):
        return {key: _without_negative_zero(item) for key, item in value.items()}
    if isinstance(value, (list, tuple)):
        return [_without_negative_zero(item) for item in value]
    return value


def _probe_cull(scene, sphere) -> str:
    """How the other spheres may be culled in this probe's faces: "back" or "none"."""
    import math

    # The probe's eye is its sphere's centre, which it leaves out of its faces; the
    # face views are mirrored (cube_faces.face_basis), which flips the winding.
    others = [s for s in scene.spheres if s is not sphere]
    outside = all(math.dist(s.center, sphere.center) > s.radius * (1 + 1e-6) for s in others)
    return "back" if outside else "none"


# The passes whose spheres reflect the sky's cube (and so its mips, when rough).
_SKY_SPHERES = (PassKind.SPHERES, PassKind.PROBES, PassKind.SPHERE_EDGES)
_EDGE_PASSES = {PassKind.FLOOR: PassKind.FLOOR_EDGES, PassKind.SPHERES: PassKind.SPHERE_EDGES}


def _pipeline_state(pass_plan, settings, kinds, cubemap, color, lit, tone_map):
    """The render pipeline of one planned pass: every choice of its state made here."""
    kind = pass_plan.kind
    floor_lit, spheres_lit = "floor" in lit, "spheres" in lit
    if kind is PassKind.TONE_MAP:
        from ..model.scene import TONE_MAPS

        operator, exposure = tone_map
        constants = (
            ("exposure", exposure),
            ("tone_operator", TONE_MAPS.index(operator)),
            ("encode_srgb", int(color == "srgb")),
        )
        return PipelineSpec("vs_tone_map", "fs_tone_map", constants=constants)
    depth = settings.depth_format
    constants = ()
    if pass_plan.environment == "analytic":  # the modules that hold sky.wgsl
        constants += (("sun_coverage", int(settings.sun_edge == "coverage")),)
    # A pass followed by its edge pass leaves the pixels its silhouette crosses.
    edged = kind in _EDGE_PASSES and _EDGE_PASSES[kind] in kinds
    constants += (("edge_coverage", int(edged)),)
    # The seed's display colours taken to linear light, or not.
    constants += (("linear_light", int(color == "srgb")),)
    if pass_plan.environment == "cube" and cubemap is not None:
        # Float texels of display values are decoded after sampling; a probe's own
        # cube holds linear light already.
        display = cubemap.srgb and cubemap.format != "rgba8unorm"
        display = display and kind is not PassKind.PROBE_SPHERES
        constants += (("environment_display", int(display)),)
    lit = floor_lit if kind in (PassKind.FLOOR, PassKind.FLOOR_EDGES) else None
    if kind in (PassKind.SPHERES, PassKind.SPHERE_EDGES):
        lit = spheres_lit
    if lit:
        constants += (("sky_lit", 1),)
    sky_mips = cubemap is not None and cubemap.mip_levels > 1
    if sky_mips and pass_plan.environment == "cube" and kind in _SKY_SPHERES:
        constants += (("sky_mip_levels", float(cubemap.mip_levels)),)
    checker = (("checker_filtered", int(settings.checker == "filtered")),)
    if kind is PassKind.SKYBOX:
        return PipelineSpec(
            "vs_skybox",
            "fs_skybox",
            (POSITION_LAYOUT,),
            overlay="sky",
            constants=constants,
            depth_format=depth,
        )
    if kind is PassKind.FLOOR_EDGES:
        return PipelineSpec(
            "vs_floor_edge",
            "fs_floor_edge",
            (CORNER_LAYOUT,),
            overlay="edges",
            blend=True,
            constants=constants + checker,
            depth_format=depth,
        )
    if kind is PassKind.FLOOR:
        # Shaded once a pixel when MSAA is asked to resolve coverage only.
        pixel = settings.msaa > 1 and settings.msaa_shading == "pixel"
        entries = ("vs_floor_pixel", "fs_floor_pixel") if pixel else ("vs_floor", "fs_floor")
        return PipelineSpec(
            *entries, (CORNER_LAYOUT,), constants=constants + checker, depth_format=depth
        )
    if kind is PassKind.SPHERE_EDGES:  # blending sees each pixel once: one proxy polygon
        return PipelineSpec(
            "vs_sphere_raycast",
            "fs_sphere_raycast_edge",
            SPHERE_BUFFERS,
            overlay="edges",
            blend=True,
            constants=constants,
            depth_format=depth,
        )
    if settings.sphere == "analytic":  # one polygon facing the eye: nothing to cull
        return PipelineSpec(
            "vs_sphere_raycast",
            "fs_sphere_raycast",
            SPHERE_BUFFERS,
            constants=constants,
            depth_format=depth,
        )
    # From outside a sphere the mesh's far side is exactly the hidden half; a
    # probe's face views are mirrored, which flips which side that is.
    usual = "back" if kind is PassKind.PROBES else "front"
    return PipelineSpec(
        "vs_sphere",
        "fs_sphere",
        SPHERE_BUFFERS,
        cull=usual,
        can_cull=True,
        constants=constants,
        depth_format=depth,
    )


def _draws(pass_plan, sky_spheres: int, first_probe: int, probes: int) -> tuple:
    """What one pass draws, in order."""
    kind = pass_plan.kind
    sky = "sky" if pass_plan.environment == "cube" else None
    if kind in (PassKind.SPHERES, PassKind.SPHERE_EDGES):  # one instanced draw
        return (DrawPlan("sphere", 0, sky_spheres, sky),)
    if kind is PassKind.PROBES:  # inside a probe: the other probe spheres, as mirrors
        return tuple(
            DrawPlan("sphere", first_probe + k, 1, sky, "inside probes") for k in range(probes)
        )
    if kind is PassKind.PROBE_SPHERES:  # each with its own probe's cube bound
        return tuple(
            DrawPlan("sphere", first_probe + k, 1, f"probe {k}", "outside probes")
            for k in range(probes)
        )
    mesh = {
        PassKind.FLOOR: "floor",
        PassKind.FLOOR_EDGES: "floor border",
        PassKind.SKYBOX: "skybox",
        PassKind.TONE_MAP: "fullscreen",
    }[kind]
    where = "output" if kind is PassKind.TONE_MAP else "everywhere"
    return (DrawPlan(mesh, 0, 1, sky, where),)


def _features(p) -> tuple:
    """What ``plan`` prints of a pass, read off its pipeline state and draws."""
    state, kind = p.state, p.kind
    constant = state.constant
    if kind is PassKind.TONE_MAP:
        from ..model.scene import TONE_MAPS

        encoding = "srgb out" if constant("encode_srgb") else "linear out"
        operator = TONE_MAPS[constant("tone_operator")]
        return (operator, f"exposure {constant('exposure'):g}", encoding, "rgba16float scene")
    if state.blend:
        return ("coverage", "blend")
    environment = {"cube": "env", "flat": "background"}.get(p.environment)
    if p.environment == "analytic":
        covered = constant("sun_coverage")
        environment = "env-analytic-covered" if covered else "env-analytic"
    ray_cast = state.fragment.startswith("fs_sphere_raycast")
    shape = ("raycast", "frag-depth") if ray_cast else ("mesh",)
    if kind is PassKind.SKYBOX:
        return (environment, "depth=1.0")
    if kind is PassKind.PROBES:
        seen = "background" if p.environment == "flat" else "sky"
        return ("cube-render", "6-faces", "floor", "spheres", seen)
    if kind is PassKind.PROBE_SPHERES:
        return ("fresnel", "env-probe", *shape)
    if kind is PassKind.FLOOR:
        features = ("checker-filtered",) if constant("checker_filtered") else ("checker",)
        if state.vertex == "vs_floor_pixel":
            features += ("pixel-shaded",)
        if p.pipeline == "floor":  # it reflects: the sky's environment, or the background
            features += ("reflection",) if environment == "background" else (environment,)
        return features + (("lit-sky",) if constant("sky_lit") else ())
    rough = ("rough",) if constant("sky_mip_levels") else ()
    diffuse = ("diffuse",) if constant("sky_lit") else ()
    return ("fresnel", environment, "instanced", *shape, *rough, *diffuse)
