"""The compute work that builds the sky's cube, planned as data.

A sky is built by a list of steps in dependency order (SkyBuild.steps): uploads of what
the host read (the sky's texels, a panorama), compute passes (the GPU bake, the
panorama's conversion, the atmosphere's LUTs and its bake, each prefiltered mip, the
irradiance projection) and copies into the sRGB format. Each step names the resources
it reads and writes (SkyBuild.resources); ``again`` says what makes it run again ("sun":
it reads, perhaps through other steps, what the sun changes). One executor a side runs
the list (gpu/compute.py; the page's compute.js).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

from ..skies.texels import SRGB_FORMAT, TEXEL_BYTES, cube_texels, mip_size
from .irradiance_layout import IRRADIANCE_BYTES, SUN_LIGHT_BYTES, partial_sum_bytes

WORKGROUP = 8  # texels a side of every compute pass's workgroup
# Views a binding takes of its resource, and whether the step writes through it.
WRITE_VIEWS = ("storage", "buffer out")
# "cube": one level (``level``) of a cube; "cube mips": all its levels.
READ_VIEWS = ("uniform", "buffer in", "texture", "cube", "cube mips", "layers", "sampler")


@dataclass(frozen=True)
class ResourcePlan:
    """A texture, buffer or sampler the steps use, made once by the executor.

    ``kind``: "cube" (six layers of ``size`` a side, ``mip_levels``), "texture" (2D,
    ``size`` = (width, height)), "uniform" (its words: ``floats``, with the u32 words
    ``uints`` = ((index, value), ...) put in), "buffer" (storage of ``bytes``; ``given``:
    the renderer's own, such as the frame's irradiance), "sampler" (linear, ``around``
    its u address mode)."""

    name: str
    kind: str
    size: tuple = ()
    format: str = ""
    mip_levels: int = 1
    floats: tuple = ()
    uints: tuple = ()
    bytes: int = 0
    around: str = "clamp-to-edge"
    given: bool = False

    @property
    def memory_bytes(self) -> int:
        """Bytes of GPU memory it takes (a sampler none; a given buffer is counted by
        its owner)."""
        if self.kind == "cube":
            return 6 * cube_texels(self.size[0], self.mip_levels) * _texel_bytes(self.format)
        if self.kind == "texture":
            return self.size[0] * self.size[1] * _texel_bytes(self.format)
        if self.kind == "uniform":
            return 4 * len(self.floats)
        return 0 if self.given else self.bytes


def _texel_bytes(texel_format: str) -> int:
    return TEXEL_BYTES.get(texel_format.removesuffix("-srgb"), 8)


@dataclass(frozen=True)
class BindingPlan:
    """One entry of a pass's bind group: ``view`` of ``resource`` (READ_VIEWS or
    WRITE_VIEWS; textures at mip ``level``)."""

    binding: int
    resource: str
    view: str
    level: int = 0


@dataclass(frozen=True)
class ComputePassPlan:
    """One compute pass: its WGSL files (joined in order, storage_out's TEXEL_FORMAT
    made ``storage_format``), entry point, override constants and bindings; it runs
    over ``size`` texels (workgroups of WORKGROUP a side; ``groups`` given: exactly
    those) on ``layers`` z groups. ``tile_origin``: the uniform whose u32 words
    TILE_OFFSET, TILE_OFFSET + 1 take the first texel of each tile when a long pass runs
    in tiles of ``steps_per_texel`` steps a texel (gpu.compute.tiles)."""

    name: str
    shader: tuple
    entry: str
    constants: tuple = ()  # ((name, value), ...)
    bindings: tuple = ()
    size: tuple = (1, 1)
    layers: int = 1
    groups: tuple = ()
    storage_format: str = "rgba16float"
    tile_origin: str = ""
    steps_per_texel: int = 1
    again: str = "once"  # or "sun"
    # For the plan's text (the atmosphere's passes): what it integrates with, what it
    # writes ("transmittance", "multiscatter" or "cube") and the bytes of that.
    steps: str = ""
    target: str = ""
    memory_bytes: int = 0
    step: str = field(default="compute", init=False)

    @property
    def sun(self) -> bool:
        """True when a moved sun runs it again."""
        return self.again == "sun"

    @property
    def reads(self) -> tuple:
        """The resources it reads."""
        return tuple(dict.fromkeys(b.resource for b in self.bindings if b.view in READ_VIEWS))

    @property
    def writes(self) -> tuple:
        """The resources it writes."""
        return tuple(dict.fromkeys(b.resource for b in self.bindings if b.view in WRITE_VIEWS))

    @property
    def workgroups(self) -> tuple:
        """The (x, y, z) workgroups it is dispatched with whole."""
        if self.groups:
            return self.groups
        width, height = self.size
        return (-(-width // WORKGROUP), -(-height // WORKGROUP), self.layers)


@dataclass(frozen=True)
class CopyPlan:
    """A copy of mip ``levels`` of one cube texture into another of the same texels (an
    8-bit cube into the sRGB format, which storage cannot write)."""

    name: str
    source: str
    target: str
    levels: tuple
    again: str = "once"
    step: str = field(default="copy", init=False)

    @property
    def reads(self) -> tuple:
        return (self.source,)

    @property
    def writes(self) -> tuple:
        return (self.target,)


@dataclass(frozen=True)
class UploadPlan:
    """Texels the host reads (``source``: "sky texels", the cube's six faces; or
    "panorama") written into level 0 of ``target``."""

    name: str
    source: str
    target: str
    again: str = "once"
    step: str = field(default="upload", init=False)

    @property
    def reads(self) -> tuple:
        return ()

    @property
    def writes(self) -> tuple:
        return (self.target,)


@dataclass(frozen=True)
class SkyBuild:
    """The resources and the steps, in order, that build the sky's cube; ``sampled``:
    the cube the scene's passes sample."""

    resources: tuple
    steps: tuple
    sampled: str

    def resource(self, name: str) -> ResourcePlan:
        """The resource of that name."""
        return next(r for r in self.resources if r.name == name)

    def step(self, name: str):
        """The step of that name."""
        return next(s for s in self.steps if s.name == name)

    def again(self, cause: str = "sun") -> tuple:
        """The names of the steps ``cause`` runs again, in order."""
        return tuple(s.name for s in self.steps if s.again == cause)

    @property
    def memory_bytes(self) -> int:
        """The GPU memory of its resources."""
        return sum(r.memory_bytes for r in self.resources)


def grid(name: str, size: int, sun=(0.0, 0.0, 0.0)) -> ResourcePlan:
    """A cube_grid.wgsl uniform (BakeParams): the sun (the procedural bake's), then the
    face size as a u32."""
    return ResourcePlan(name, "uniform", floats=(*sun, 0.0, 0.0, 0.0, 0.0, 0.0), uints=((4, size),))


def in_order(steps) -> tuple:
    """``steps`` with ``again`` carried along what they read: a step that reads what a
    step run again by a cause writes runs again with it."""
    cause_of: dict = {}  # resource -> the cause that rewrites it
    ordered = []
    for step in steps:
        again = step.again
        if again == "once":
            again = next((cause_of[r] for r in step.reads if r in cause_of), "once")
        for resource in step.writes:
            if again != "once":
                cause_of[resource] = again
        ordered.append(step if again == step.again else replace(step, again=again))
    return tuple(ordered)


# The bindings every pass over the cube's level 0 takes: its grid, its storage view.
CUBE_GRID = BindingPlan(0, "cube grid", "uniform")
CUBE_OUT = BindingPlan(9, "sky cube map", "storage")


# The resources the scene's passes bind beside the sampled cube (group 1).
RADIANCE_MIPS = "sky radiance mips"
DFG_TABLE = "DFG table"


def radiance_format(cube) -> str:
    """The radiance chain's texels: the cube's float format, or half floats for an 8-bit
    cube (what sampling it gives, linear light through an sRGB view, kept unrounded)."""
    return cube.format if cube.format != "rgba8unorm" else "rgba16float"


def _radiance_mips(cube, sampled: str, resources: list) -> list:
    """The passes of the radiance chain: level 0 the sampled cube's texels as sampling
    gives them, each level after it the mean of four texels of the one before (one
    bilinear lookup at their shared corner)."""
    levels = cube.radiance_levels
    resources.append(
        ResourcePlan(RADIANCE_MIPS, "cube", (cube.size,), radiance_format(cube), levels)
    )
    steps = []
    for level in range(levels):
        n = mip_size(cube.size, level)
        resources.append(grid(f"radiance {level} grid", n))
        source = BindingPlan(7, sampled, "cube", 0)
        if level:
            source = BindingPlan(7, RADIANCE_MIPS, "cube", level - 1)
        steps.append(
            ComputePassPlan(
                name=f"radiance mip {level}",
                shader=("cube_grid", "storage_out", "radiance_mips"),
                entry="cs_radiance_mip",
                bindings=(
                    BindingPlan(0, f"radiance {level} grid", "uniform"),
                    BindingPlan(9, RADIANCE_MIPS, "storage", level),
                    source,
                    BindingPlan(8, "mip sampler", "sampler"),
                ),
                size=(n, n),
                layers=6,
                storage_format=radiance_format(cube),
            )
        )
    return steps


def sky_build(cube, atmosphere=None, parameters=None) -> SkyBuild:
    """The steps that build ``cube`` (a CubemapPlan; ``atmosphere``: its AtmospherePlan's
    passes' resources and ``parameters``, the model's uniform words, when it has one)."""
    size, levels = cube.size, cube.mip_levels
    srgb_view = cube.srgb and cube.format == "rgba8unorm"
    on_gpu = cube.layout in ("equirect", "atmosphere") or (
        cube.layout == "procedural" and cube.bake == "gpu"
    )
    computed = on_gpu or levels > 1  # a compute pass writes the cube: a storage format
    storage = cube.format
    resources, steps = [], []
    if computed:
        resources.append(ResourcePlan("sky cube map", "cube", (size,), storage, levels))
        if srgb_view:
            resources.append(
                ResourcePlan("sky cube map sRGB", "cube", (size,), SRGB_FORMAT, levels)
            )
    else:  # uploaded as it is (display texels in the sRGB format)
        resources.append(
            ResourcePlan("sky cube map", "cube", (size,), SRGB_FORMAT if srgb_view else storage)
        )
    sampled = "sky cube map sRGB" if srgb_view and computed else "sky cube map"
    if cube.layout in ("equirect", "atmosphere") or cube.irradiance:
        resources.append(grid("cube grid", size))
    if cube.layout == "procedural" and cube.bake == "gpu":
        from ..skies.procedural import normalize_sun

        resources.append(
            grid("bake parameters", size, tuple(float(v) for v in normalize_sun(cube.sun)))
        )
        steps.append(
            ComputePassPlan(
                name="sky bake",
                shader=("sky", "cube_grid", "storage_out", "bake"),
                entry="cs_bake",
                constants=(
                    ("truncate", int(cube.quantize == "truncate")),
                    ("sun_coverage", int(cube.sun_edge == "coverage")),
                    ("texel_kind", ("rgba8unorm", "rgba16float", "rgba32float").index(storage)),
                ),
                bindings=(
                    BindingPlan(0, "bake parameters", "uniform"),
                    CUBE_OUT,
                ),
                size=(size, size),  # each invocation: six faces
                storage_format=storage,
            )
        )
    elif cube.layout == "equirect":
        width, height = cube.source_size
        panorama_format = SRGB_FORMAT if srgb_view else storage
        resources += [
            ResourcePlan("sky panorama", "texture", (width, height), panorama_format),
            ResourcePlan("panorama sampler", "sampler", around="repeat"),  # u: the seam
        ]
        steps += [
            UploadPlan("panorama", "panorama", "sky panorama"),
            ComputePassPlan(
                name="panorama conversion",
                shader=("sky", "cube_grid", "storage_out", "equirect"),
                entry="cs_equirect",
                constants=(("store_srgb", int(srgb_view)),),
                bindings=(
                    CUBE_GRID,
                    CUBE_OUT,
                    BindingPlan(4, "sky panorama", "texture"),
                    BindingPlan(5, "panorama sampler", "sampler"),
                ),
                size=(size, size),
                storage_format=storage,
            ),
        ]
    elif cube.layout == "atmosphere":
        resources += [
            ResourcePlan(
                "atmosphere parameters", "uniform", floats=parameters, uints=((20, 0), (21, 0))
            ),
            ResourcePlan("sun light", "buffer", bytes=SUN_LIGHT_BYTES),
            ResourcePlan("LUT sampler", "sampler"),
            *atmosphere.resources,
        ]
        steps += atmosphere.passes
    else:  # the CPU's bake, the cache, face images or a cross: texels from the host
        steps.append(UploadPlan("sky texels", "sky texels", "sky cube map"))
    if srgb_view and computed:
        steps.append(CopyPlan("sky cube sRGB copy", "sky cube map", "sky cube map sRGB", (0,)))
    if cube.radiance_levels:
        resources.append(ResourcePlan("mip sampler", "sampler"))
        steps += _radiance_mips(cube, sampled, resources)
    if levels > 1:
        for level in range(1, levels):
            n = mip_size(size, level)
            resources += [
                grid(f"mip {level} grid", n),
                ResourcePlan(
                    f"mip {level} lobe",
                    "uniform",
                    floats=(level / (levels - 1), 0.0, 0.0, 0.0),
                    uints=((1, cube.prefilter_samples),),
                ),
            ]
            steps.append(
                ComputePassPlan(
                    name=f"prefilter mip {level}",
                    shader=("sky", "cube_grid", "storage_out", "prefilter"),
                    entry="cs_prefilter",
                    # Stored encoded when the lobes average an sRGB cube's linear light.
                    constants=(("store_srgb", int(srgb_view)),),
                    bindings=(
                        BindingPlan(0, f"mip {level} grid", "uniform"),
                        BindingPlan(9, "sky cube map", "storage", level),
                        BindingPlan(6, f"mip {level} lobe", "uniform"),
                        # Each sample reads the level its density implies.
                        BindingPlan(7, RADIANCE_MIPS, "cube mips"),
                        BindingPlan(8, "mip sampler", "sampler"),
                    ),
                    size=(n, n),
                    layers=6,  # z: the face
                    storage_format=storage,
                )
            )
        if srgb_view:
            copied = tuple(range(1, levels))
            steps.append(
                CopyPlan("sky mips sRGB copy", "sky cube map", "sky cube map sRGB", copied)
            )
    if cube.dfg_size:
        n = cube.dfg_size
        resources += [
            ResourcePlan("DFG table grid", "uniform", floats=(0.0,) * 4, uints=((0, n),)),
            ResourcePlan(DFG_TABLE, "texture", (n, n), "rgba16float"),
        ]
        steps.append(
            ComputePassPlan(
                name="DFG table",
                shader=("dfg_table",),
                entry="cs_dfg_table",
                bindings=(
                    BindingPlan(0, "DFG table grid", "uniform"),
                    BindingPlan(1, DFG_TABLE, "storage"),
                ),
                size=(n, n),
            )
        )
    if cube.irradiance:
        sun_light = "sun light" if cube.layout == "atmosphere" else "no sun light"
        if sun_light == "no sun light":  # the sun light of a sky without one: nothing
            resources.append(ResourcePlan("no sun light", "buffer", bytes=SUN_LIGHT_BYTES))
        # From level 0, or from a coarser level of the radiance chain where the plan
        # asks (a moving sun's: order-2 harmonics do not see the texels' size).
        source, level, n, grid_name = sampled, 0, size, "cube grid"
        if cube.irradiance_level:
            level, n = cube.irradiance_level, mip_size(size, cube.irradiance_level)
            source, grid_name = RADIANCE_MIPS, f"radiance {level} grid"
        groups = -(-n // WORKGROUP)
        resources += [
            ResourcePlan("irradiance partial sums", "buffer", bytes=partial_sum_bytes(n)),
            ResourcePlan("irradiance", "buffer", bytes=IRRADIANCE_BYTES, given=True),
        ]
        steps += [
            ComputePassPlan(
                name="irradiance partial sums",
                shader=("cube_grid", "irradiance"),
                entry="cs_irradiance_partials",
                bindings=(
                    BindingPlan(0, grid_name, "uniform"),
                    BindingPlan(4, source, "layers", level),
                    BindingPlan(5, "irradiance partial sums", "buffer out"),
                ),
                size=(n, n),
            ),
            ComputePassPlan(
                name="irradiance total",
                shader=("cube_grid", "irradiance"),
                entry="cs_irradiance_total",
                # The disc is taken out of the harmonics only where the cube holds it.
                constants=(("sun_in_cube", int(bool(atmosphere and atmosphere.disc_in_cube))),),
                bindings=(
                    BindingPlan(5, "irradiance partial sums", "buffer in"),
                    BindingPlan(6, "irradiance", "buffer out"),
                    BindingPlan(7, sun_light, "buffer in"),
                ),
                groups=(1, 1, 1),  # one invocation sums every partial
                size=(groups, groups),
            ),
        ]
    return SkyBuild(resources=tuple(resources), steps=in_order(steps), sampled=sampled)
