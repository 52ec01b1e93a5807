"""The render plan's types: what a scene builds and what each frame does, as data.

Nothing the plan leaves out is created: no cube map without a sky, no pipeline,
buffer or draw for an absent floor or for zero spheres, no cube binding for a floor
that does not reflect. ``make_plan`` (make.py) fills them; ``wgpu-skybox plan``
prints them.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

from ..model.settings import knobs_for
from ..skies.texels import TEXEL_BYTES, cube_texels, mip_size
from .pipeline_state import PipelineSpec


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
    # Above 0: the sky's radiance in a box-filtered mip chain of these levels (float
    # texels), which the prefilter reads by each sample's density and mirrors by their
    # footprint (``footprint``: the scene's passes bind it).
    radiance_levels: int = 0
    footprint: bool = False
    # Above 0: the irradiance projected from this level of the radiance chain (a moving
    # sun's, MOVING_IRRADIANCE_FACE texels a side), else from the cube's level 0.
    irradiance_level: int = 0
    # Above 0: the split sum's DFG table of rough metals, dfg_size x dfg_size texels.
    dfg_size: int = 0
    # True: the texels are display (sRGB-encoded) values, decoded to linear light when
    # sampled (8-bit: through an sRGB view, before filtering; float: in the shader).
    srgb: bool = False
    clamped: int = 0  # negative values of HDR images clamped to 0 (lossy codecs)
    # True: the sky's irradiance as order-2 spherical harmonics, for diffuse surfaces.
    irradiance: bool = False
    # The physical sky's compute passes (atmosphere_passes.AtmospherePlan), or None.
    atmosphere: object = None
    # True: the sun's disc is drawn per pixel where the sky is seen (shaders/sun.wgsl),
    # and the cube holds the sky alone.
    sun_drawn: bool = False
    # What builds it on the GPU: resources and steps in order (compute.SkyBuild).
    build: object = None

    @property
    def memory_bytes(self) -> int:
        """Bytes of texel memory the cube map takes, its mip chain included."""
        return 6 * cube_texels(self.size, self.mip_levels) * TEXEL_BYTES[self.format]


@dataclass(frozen=True)
class DrawPlan:
    """One draw of a pass: a mesh, a range of instances, the environment bound (group 1:
    "sky", "probe K", or None when the shader samples no cube), and where it is drawn:
    "everywhere" (the frame and every probe face), "outside probes" (the frame only),
    "inside probes" (the probe faces of every other sphere's probe), or "output" (the
    output pass, after the scene)."""

    mesh: str  # "skybox", "floor", "floor border", "sun", "sphere" or "fullscreen"
    first: int = 0
    count: int = 1
    environment: str | None = None
    where: str = "everywhere"


@dataclass(frozen=True)
class PassPlan:
    """One pass of the frame: what it draws, with which pipeline and features."""

    kind: str  # the name of its kind: the module of plan/passes/ that planned it
    pipeline: str
    features: tuple
    instances: int
    per_frame: tuple
    environment: str  # which environment source its shader is built with
    shader: tuple = field(default=())  # the WGSL files joined for its module
    state: PipelineSpec | None = None  # its render pipeline, as data
    draws: tuple = ()  # its DrawPlans, in order
    triangles: int = 0  # what its draws cost a frame (a probe's six faces included)

    @property
    def name(self) -> str:
        """The pass's name, as ``plan`` prints it."""
        return self.kind

    @property
    def output(self) -> bool:
        """True for the output pass: drawn into the target after the scene."""
        return any(d.where == "output" for d in self.draws)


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
    # The atmosphere's sun path (model.atmosphere.Atmosphere.sun_path) a frame's time
    # moves the sun along ("sun" in per_frame), or None.
    sun_path: tuple | None = None
    probe_sizes: tuple = ()  # the face size of each sphere's own cube map
    sphere_mesh: tuple | None = None  # (vertices, triangles) of the one sphere mesh
    triangles_per_frame: int = 0  # the probes' six faces included
    msaa: int = 1
    supersample: int = 1
    tone_map: tuple | None = None  # (operator, exposure) of the output pass, if any
    # True: the output pass dithers before an 8-bit write, and under supersampling it
    # averages the K x K samples itself, before the dither (shaders/tonemap.wgsl).
    dither: bool = False
    color: str = "seed"  # how colours reach the frame (scene.OUTPUT_COLORS)
    # True: the target is an -srgb format (as a canvas may prefer), which encodes what it
    # is given; the output pass hands it the light of the bytes a plain target holds.
    srgb_target: bool = False
    # What is lit by the irradiance (of the sky, or of the background): "floor", "spheres"
    lit: tuple = ()
    # True: the spheres cast shadows where the drawn sun lights a surface (the passes
    # bind each sphere's centre and radius, shaders/shadows.wgsl).
    shadows: bool = False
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
        """The colour format the scene is drawn in before the target: float for a tone
        map; 8-bit, as a plain target holds it, for the output pass of an -srgb target;
        else None (the target's own)."""
        if self.tone_map is not None:
            return "rgba16float"
        return "rgba8unorm" if self.srgb_target else None

    def memory_bytes(self, size=(640, 480)) -> dict:
        """GPU memory in bytes: ``scene`` (any frame size) and ``frame`` at ``size``;
        ``host``: what the host holds for its recorded draws and probes (memory.py)."""
        from .memory import frame_allocations, host_allocations, scene_allocations

        scene = sum(p.bytes for p in scene_allocations(self))
        frame = sum(p.bytes for p in frame_allocations(self, *size))
        host = sum(p.bytes for p in host_allocations(self))
        return {"scene": scene, "frame": frame, "host": host, "size": list(size)}

    def pass_named(self, name: str) -> PassPlan | None:
        """The pass of that name, or None when the plan leaves it out."""
        return next((p for p in self.passes if p.kind == name), None)

    @property
    def output_downsample(self) -> int:
        """The supersampling factor the output pass averages itself before its dither
        (into an 8-bit target of the frame's own size), or 1: the host box-downsamples
        the K-times-larger 8-bit frame (outputs' ``downsample``)."""
        pass_ = self.output_pass
        return pass_.state.constant("downsample", 1) if pass_ is not None else 1

    @property
    def output_pass(self) -> PassPlan | None:
        """The first output pass, which reads the scene's colour (the tone map's, else
        an -srgb target's), if any."""
        return next((p for p in self.passes if p.output), None)

    @property
    def output_chain(self) -> tuple:
        """(pass, the format it writes) of each output pass in order: the last writes the
        target (None); one before it writes the plain 8-bit texture the next reads."""
        outputs = [p for p in self.passes if p.output]
        return tuple((p, None if p is outputs[-1] else "rgba8unorm") for p in outputs)

    def scene_passes(self, sky: bool = True) -> list:
        """The passes drawn into the scene's own colour, in order: all but the output
        pass (and, with ``sky`` False, without those that draw the sky)."""
        return [p for p in self.passes if not p.output and (sky or p.state.overlay != "sky")]

    def to_json(self) -> dict:
        """The plan as plain JSON data (keys ``cubemap`` and ``passes``)."""
        return _without_negative_zero(self._json())

    def _json(self) -> dict:
        cubemap = None
        if self.cubemap is not None:
            cubemap = asdict(self.cubemap) | {"memory_bytes": self.cubemap.memory_bytes}
            for entry, step in zip(cubemap["build"]["steps"], self.cubemap.build.steps):
                entry |= {"reads": list(step.reads), "writes": list(step.writes)}
                if step.step == "compute":
                    entry["workgroups"] = list(step.workgroups)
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
            "sun_path": [list(self.sun_path[0]), list(self.sun_path[1]), self.sun_path[2]]
            if self.sun_path
            else None,
            "triangles_per_frame": self.triangles_per_frame,
            "tone_map": list(self.tone_map) if self.tone_map else None,
            "dither": self.dither,
            "color": self.color,
            "srgb_target": self.srgb_target,
            "lit": list(self.lit),
            "shadows": self.shadows,
            "environment_beside": [list(entry) for entry in self.environment_beside],
            "sky_knobs": self.sky_knobs(),
        }

    @property
    def environment_beside(self) -> tuple:
        """What group 1 binds beside the sampled cube and its sampler: (binding, the sky
        build's resource, view dimension), the radiance chain of mirrors read at their
        footprint and the DFG table of rough metals. A probe's bind group puts its own
        cube in the chain's place (its shaders read neither)."""
        from .compute import DFG_TABLE, RADIANCE_MIPS

        c = self.cubemap
        if c is None:
            return ()
        beside = ((2, RADIANCE_MIPS, "cube"),) if c.footprint else ()
        return beside + (((3, DFG_TABLE, "2d"),) if c.dfg_size else ())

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
            if c.radiance_levels:
                from .compute import RADIANCE_MIPS

                use = "mirrors by their footprint" if c.footprint else "the prefilter"
                mib = c.build.resource(RADIANCE_MIPS).memory_bytes / 2**20
                made += f", a {c.radiance_levels}-level radiance mip chain ({use}, {mib:.2f} MiB)"
            if c.mip_levels > 1:
                made += (
                    f", {c.mip_levels - 1} GGX-prefiltered mips ({c.prefilter_samples} "
                    "samples, filtered importance sampling)"
                )
            if c.dfg_size:
                made += f", a {c.dfg_size}x{c.dfg_size} DFG table"
            if c.irradiance:
                made += ", irradiance as order-2 spherical harmonics (on the GPU"
                if c.irradiance_level:
                    n = mip_size(c.size, c.irradiance_level)
                    made += f", from the radiance chain's {n}x{n} level: the sun moves"
                made += ")"
            lines.append(
                f"cubemap: 6 x {c.size}x{c.size} {c.format}, {made}, "
                f"{c.memory_bytes / 2**20:.2f} MiB"
            )
            if cached_at is not None:
                lines.append(f"  (cached: {cached_at}, no bake needed)")
            atmosphere = {p.name for p in c.atmosphere.passes} if c.atmosphere else set()
            kinds = {r.name: r.kind for r in c.build.resources}
            for step in c.build.steps:  # the atmosphere's passes have lines of their own
                if step.name not in atmosphere:
                    again = "again when the sun moves" if step.again == "sun" else "once"
                    read = [r for r in step.reads if kinds[r] not in ("uniform", "sampler")]
                    reads = f"reads {', '.join(read)}" if read else "from the host"
                    lines.append(
                        f"  {step.step} {step.name}: {reads}; writes "
                        f"{', '.join(step.writes)}; {again}"
                    )
            if c.atmosphere is not None:
                for p in c.atmosphere.passes:
                    width, height = p.size
                    where = "6 x " if p.target == "cube" else ""
                    again = "re-run when the sun moves" if p.sun else "once"
                    lines.append(
                        f"  atmosphere pass {p.name}: {where}{width}x{height}, {p.steps}, "
                        f"{p.memory_bytes / 2**20:.2f} MiB, {again}"
                    )
                lines.append("  " + _march_line(c.atmosphere))
                if c.atmosphere.model.has("sun_disc"):
                    model = c.atmosphere.model
                    line = _sun_disc_line(model, c.size, c.format, c.sun_drawn)
                    lines.append("  " + line)
        for p in self.passes:
            per_frame = ", ".join(p.per_frame) or "nothing"
            lines.append(
                f"pass {p.name}: pipeline {p.pipeline!r}, {p.instances} instance(s), "
                f"features [{', '.join(p.features)}], per frame: {per_frame}"
            )
        if self.shadows:
            count = len(self.spheres)
            lines.append(
                f"shadows: {count} sphere{'s' if count != 1 else ''} hide the drawn sun (its "
                "disc's share, two circles' overlap) and the sky (its form factor) where they "
                "light a surface"
            )
        lines.append(
            "each frame writes: " + (", ".join(self.per_frame) or "nothing (drawn on demand)")
        )
        lines.append(f"triangles per frame: {self.triangles_per_frame:,}")
        if self.color == "srgb":
            lines.append("colour: lit in linear light, encoded to sRGB on output")
        else:
            lines.append("colour: the seed's (the formula's values written as they are)")
        if self.srgb_target:
            lines.append(
                "target: an -srgb format, given the light of the bytes a plain one holds "
                "(the same bytes)"
            )
        if self.dither:
            downsampled = (
                f"; the {self.supersample} x {self.supersample} samples averaged in float first"
                if self.supersample > 1
                else ""
            )
            lines.append(
                "dither: triangular noise of one level either way added to the encoded "
                "value before an 8-bit target rounds it, keyed by the pixel and the frame's "
                f"time (none on a float target){downsampled}"
            )
        elif self.tone_map is not None:
            lines.append("dither: none (the tone map's values rounded as they are)")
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


def _sun_disc_line(model, face_size: int, cube_format: str, drawn: bool) -> str:
    """Where the sun's disc is: drawn per pixel by the scene's passes, or in the cube,
    all its energy kept while its brightest texel can fit the format, else that it may
    be clipped and what keeps it."""
    from ..model.atmosphere import LARGEST, sun_disc_peak

    across = f"{math.degrees(2 * model.sun_angular_radius):.3g} deg across"
    if drawn:
        return (
            f"sun disc: {across}, drawn per pixel where the sky is seen (limb-darkened, "
            "box-filtered), not in the cube; its light on the metals by GGX over the disc"
        )
    peak = sun_disc_peak(model, face_size)
    if peak <= LARGEST[cube_format]:
        return f"sun disc: {across}, up to {peak:.3g} a texel, its energy kept"
    return (
        f"sun disc: {across}, up to {peak:.3g} a texel, past {cube_format}'s "
        f"{LARGEST[cube_format]:g}: its energy may be clipped (rgba32float keeps it)"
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


def _march_line(atmosphere) -> str:
    """What the plan says of how the atmosphere's sky is made, and why."""
    path = atmosphere.model.sun_path
    moves = ""
    if path is not None:
        (e0, a0), (e1, a1), seconds = path
        moves = (
            f"; the sun moves from ({e0:g}, {a0:g}) to ({e1:g}, {a1:g}) deg over "
            f"{seconds:g} s, each frame where its time has it"
        )
    if atmosphere.march == "lut":
        return (
            "sky: the sky-view LUT marched, the cube filled from it by lookup (the sun "
            f"moves: a sky-view LUT is far fewer rays than the cube; sky_march exact "
            f"marches every texel){moves}"
        )
    return (
        "sky: every cube texel's ray marched (exact; where the sun moves, sky_march auto "
        f"takes the sky-view LUT){moves}"
    )
