"""Quality settings: how exactly the renderer computes what a scene shows.

Every knob defaults to the seed's choice; ``wgpu-skybox bench accuracy`` measures
what each one costs in time and gains in accuracy.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ..runtime.arguments import check_choice, check_integer
from ..skies.texels import (
    QUANTIZE_MODES,
    SUN_EDGE_MODES,
    TEXEL_FORMATS,
)
from .atmosphere import sky_view_height
from .choices import SPHERE_BANDS, SPHERE_SEGMENTS

BAKE_MODES = ("cpu", "gpu")
SKY_MODES = ("cube", "analytic")
SPHERE_MODES = ("mesh", "analytic")
MSAA_COUNTS = (1, 4)
# The physical sky's sun: drawn per pixel wherever the sky is seen (its cube holds the
# sky alone), or baked into the cube's texels with the sky.
SUN_DISC_MODES = ("drawn", "baked")
# Antialiasing by analysis (docs/formulas.md, section 5): each off by default.
CHECKER_MODES = ("sharp", "filtered")  # filtered: the cells averaged over the pixel
MSAA_SHADING_MODES = ("sample", "pixel")  # pixel: with MSAA, the floor shaded once a pixel
EDGE_MODES = ("aliased", "analytic")  # analytic: silhouettes by their share of each pixel
# Reflections and rough metals (docs/formulas.md, section 17): each off by default.
REFLECTION_MODES = ("sharp", "footprint")  # footprint: the sky's mips at the pixel's spread
METAL_FRESNEL_MODES = ("schlick", "split-sum")  # split-sum: Karis's DFG table, rough metals
SPECULAR_AA_MODES = ("off", "variance")  # variance: roughness widened by the normal's spread
DEPTH_FORMATS = ("depth24plus", "depth32float")
# The atmosphere's sky in its cube: each texel's ray marched ("exact"), or the sky-view
# LUT marched and the cube filled from it ("lut"); "auto" takes the LUT where the sun
# moves (make_plan's moving_sun: a scene's sun path, a live view) and exact elsewhere.
SKY_MARCH_MODES = ("auto", "exact", "lut")
MAX_SUPERSAMPLE = 8
# What one GPU invocation can loop over on lavapipe (65,535 iterations in all).
MAX_PREFILTER_SAMPLES = 65000
MAX_MULTISCATTER_STEPS = 1000


# What each knob changes (a knob's ``group``): export-sky offers the groups that change
# the sky's images (commands/export_sky.py), the studies sweep theirs (bench/).
KNOB_GROUPS = {
    "frame": "how the frame draws the sky and the spheres",
    "antialiasing": "how a pixel's samples are taken and shaded",
    "cube": "the cube map's texels: their format and how the bake makes them",
    "sun": "the sun disc",
    "prefilter": "the rough metals' GGX-prefiltered mips",
    "metals": "how mirrors and rough metals reflect: footprint, Fresnel, antialiasing",
    "atmosphere": "the atmosphere's single scattering: view rays and transmittance LUT",
    "multiple scattering": "the atmosphere's multiple-scattering LUT",
}


def knob(
    default,
    help: str,
    *,
    group: str,
    choices=None,
    metavar=None,
    only=None,
    without=None,
    study=None,
    quick=None,
    reference=None,
    row=None,
    label="{n}",
    export_help=None,
):
    """A RenderSettings field that is a quality knob: its ``help`` (the default is
    appended), its ``group`` (KNOB_GROUPS), its choices, and which commands offer it
    (``only``: just these; ``without``: all but these). What the accuracy studies sweep
    (bench/) is here too: ``study``, the values (default its choices), ``quick``, those
    of a quick study (default all), ``reference``, the exact value a study measures
    against, ``row``, the study's name for its rows (default the knob's), and ``label``,
    how a value is written there (``{n}`` the value, ``{quarter}`` a fourth of it).
    ``export_help`` is export-sky's help when it says more of the sky alone. The command
    line's options, export-sky's and the studies' rows are made from this metadata
    (commands/options.py, bench/), so a knob is declared here once."""
    if group not in KNOB_GROUPS:
        raise ValueError(f"group must be one of {', '.join(KNOB_GROUPS)}, got {group!r}")
    study = tuple(choices or ()) if study is None else tuple(study)
    meta = {"help": help, "group": group, "choices": choices, "metavar": metavar}
    meta |= {"only": only, "without": without, "export_help": export_help}
    meta |= {"study": study, "quick": study if quick is None else tuple(quick)}
    meta |= {"reference": reference, "row": row, "label": label}
    return field(default=default, metadata=meta)


@dataclass(frozen=True)
class RenderSettings:
    """The renderer's quality knobs (the scene's sky sets the cube face size)."""

    checker: str = knob(
        "sharp",
        "the floor's cells at the pixel centre, or averaged over the pixel",
        group="antialiasing",
        choices=CHECKER_MODES,
    )
    sun_edge: str = knob(
        "step",
        "the sun disc's edge as a step, or its share of each texel or pixel",
        group="sun",
        choices=SUN_EDGE_MODES,
        export_help="the sun disc's edge as a step, or its share of each texel",
    )
    sun_disc: str = knob(
        "drawn",
        "the physical sky's sun disc drawn per pixel (the cube holds the sky alone), or "
        "baked into the cube",
        group="sun",
        choices=SUN_DISC_MODES,
        study=(),  # the atmosphere's alone: not a row of the seed frame's study
        export_help="the physical sky's sun disc left out of the faces (drawn by the "
        "renderer that reads them), or baked into them",
    )
    edges: str = knob(
        "aliased",
        "silhouettes (the floor's border, ray-cast spheres) as they fall on pixel "
        "centres, or by their share of each pixel",
        group="antialiasing",
        choices=EDGE_MODES,
    )
    reflections: str = knob(
        "sharp",
        "mirror reflections (spheres, the floor) read at the sky cube's finest level, or "
        "at their footprint in its filtered mip chain",
        group="metals",
        choices=REFLECTION_MODES,
    )
    metal_fresnel: str = knob(
        "schlick",
        "rough metals' Fresnel: Schlick's at the view angle, or the split sum's GGX-"
        "averaged table (a mirror keeps Schlick's)",
        group="metals",
        choices=METAL_FRESNEL_MODES,
    )
    specular_aa: str = knob(
        "off",
        "rough metals' roughness as given, or widened by the normal's spread over the pixel",
        group="metals",
        choices=SPECULAR_AA_MODES,
    )
    prefilter_samples: int = knob(  # GGX samples a texel of a rough metal's mip chain
        64,
        "GGX samples a texel of the sky's mips for rough metals",
        group="prefilter",
        metavar="N",
        study=(4, 16, 64, 256, 1024),
        quick=(16, 64, 256),
        reference=4096,  # a Monte Carlo reference
        row="prefilter",
        label="{n} samples",
    )
    msaa_shading: str = knob(
        "sample",
        "with --msaa 4: shade the floor per sample, or once a pixel",
        group="antialiasing",
        choices=MSAA_SHADING_MODES,
    )
    sky: str = knob(
        "cube",
        "cube map, or the sky formula per pixel",
        group="frame",
        choices=SKY_MODES,
        reference="analytic",  # the formula itself
    )
    sphere: str = knob(
        "analytic",
        "a per-pixel ray cast of the exact sphere, or the seed's UV-sphere mesh",
        group="frame",
        choices=SPHERE_MODES,
        reference="analytic",  # the exact sphere
    )
    texel_format: str = knob(
        "rgba8unorm",
        "cube map texel format (for HDR images, rgba32float keeps values beyond half floats)",
        group="cube",
        choices=TEXEL_FORMATS,
        row="format",
        export_help="the cube's texel format; a float one exports as .exr or .hdr, and for "
        "HDR images rgba32float keeps values beyond half floats",
    )
    quantize: str = knob(
        "truncate",
        "how the bake rounds to the format: floor(255 c) as the seed does, or to nearest",
        group="cube",
        choices=QUANTIZE_MODES,
        export_help="how the bake rounds to the format",
    )
    bake: str = knob(  # the page always bakes with the compute shader
        "cpu",
        "bake the cube map with numpy or a compute shader",
        group="cube",
        choices=BAKE_MODES,
        without=("web", "serve"),
        export_help="bake with numpy or a compute shader",
    )
    sphere_bands: int = SPHERE_BANDS  # the mesh's tessellation: --tessellation BxS
    sphere_segments: int = SPHERE_SEGMENTS
    msaa: int = knob(
        1, "multisample count, 1 or 4", group="antialiasing", choices=MSAA_COUNTS, metavar="N"
    )
    supersample: int = knob(
        1,
        f"render K x K samples per pixel and average (1..{MAX_SUPERSAMPLE})",
        group="antialiasing",
        metavar="K",
        only=("snapshot",),
        reference=MAX_SUPERSAMPLE,  # the accuracy study's truth; no rows of its own
    )
    depth_format: str = "depth24plus"
    # The atmosphere's integration (a [sky] model = "atmosphere" only; docs/accuracy.md).
    atmosphere_steps: int = knob(
        48,
        "the atmosphere's steps along each view ray of the cube's bake",
        group="atmosphere",
        metavar="N",
        study=(8, 16, 24, 32, 48, 64, 96, 128),
        quick=(8, 16, 32, 48, 64),
    )
    sky_march: str = knob(
        "auto",
        "the atmosphere's sky: each cube texel's ray marched (exact), or a sky-view LUT "
        "marched and the cube filled from it (lut: fast where the sun moves); auto takes "
        "the LUT where the sun moves (a sun path, the window, the page, a live view)",
        group="atmosphere",
        choices=SKY_MARCH_MODES,
        study=(),  # its rows are the sky-view LUT's (bench atmosphere)
    )
    sky_view_size: int = knob(
        256,
        "the sky-view LUT's width, its azimuths (its height half, rounded to even)",
        group="atmosphere",
        metavar="W",
        study=(64, 128, 192, 256, 400),  # its rows take sky_march "lut" (bench/)
        quick=(64, 256),
        label="{n}x{half}",
    )
    sky_view_steps: int = knob(
        32,
        "the atmosphere's steps along each view ray of the sky-view LUT",
        group="atmosphere",
        metavar="N",
        study=(8, 16, 32, 48),
        quick=(8, 32),
    )
    transmittance_size: int = knob(
        256,
        "the atmosphere's transmittance LUT width (its height a quarter)",
        group="atmosphere",
        metavar="W",
        study=(64, 128, 256, 512),
        quick=(64, 256),
        label="{n}x{quarter}",
    )
    transmittance_steps: int = knob(
        40,
        "steps to the top of the atmosphere a transmittance LUT texel",
        group="atmosphere",
        metavar="N",
        study=(10, 20, 40, 80),
        quick=(10, 40),
    )
    multiscatter_size: int = knob(
        32,
        "the atmosphere's multiple-scattering LUT size (N x N)",
        group="multiple scattering",
        metavar="N",
        study=(8, 16, 32, 64),
        quick=(8, 32),
        label="{n}x{n}",
    )
    multiscatter_steps: int = knob(
        20,
        "steps along each of the multiple-scattering LUT's 64 directions",
        group="multiple scattering",
        metavar="N",
        study=(5, 10, 20, 40),
        quick=(5, 20),
    )

    def __post_init__(self):
        for name, choices in (
            ("edges", EDGE_MODES),
            ("checker", CHECKER_MODES),
            ("sun_edge", SUN_EDGE_MODES),
            ("sun_disc", SUN_DISC_MODES),
            ("sky_march", SKY_MARCH_MODES),
            ("reflections", REFLECTION_MODES),
            ("metal_fresnel", METAL_FRESNEL_MODES),
            ("specular_aa", SPECULAR_AA_MODES),
            ("msaa_shading", MSAA_SHADING_MODES),
            ("texel_format", TEXEL_FORMATS),
            ("quantize", QUANTIZE_MODES),
            ("bake", BAKE_MODES),
            ("sky", SKY_MODES),
            ("sphere", SPHERE_MODES),
            ("msaa", MSAA_COUNTS),
            ("depth_format", DEPTH_FORMATS),
        ):
            object.__setattr__(self, name, check_choice(getattr(self, name), name, choices))
        for name, low, high in (
            ("sphere_bands", 2, 4096),
            ("sphere_segments", 3, 4096),
            ("supersample", 1, MAX_SUPERSAMPLE),
            # lavapipe ends an invocation's loops silently after 65,535 iterations in
            # all: a prefilter texel loops over its samples, a multiple-scattering texel
            # over 64 directions x its steps (64 x 1000 = 64,000); past these bounds
            # the numbers would be short, not slow.
            ("prefilter_samples", 1, MAX_PREFILTER_SAMPLES),
            ("atmosphere_steps", 1, 4096),
            ("sky_view_size", 4, 4096),
            ("sky_view_steps", 1, 4096),
            ("transmittance_size", 4, 4096),
            ("transmittance_steps", 1, 4096),
            ("multiscatter_size", 2, 1024),
            ("multiscatter_steps", 1, MAX_MULTISCATTER_STEPS),
        ):
            object.__setattr__(self, name, check_integer(getattr(self, name), name, low, high))
        tessellated = (self.sphere_bands, self.sphere_segments) != (SPHERE_BANDS, SPHERE_SEGMENTS)
        if tessellated and self.sphere != "mesh":  # it would change nothing
            raise ValueError(
                "sphere_bands and sphere_segments are the mesh sphere's: "
                "set sphere='mesh' to tessellate it"
            )


SEED_SETTINGS = RenderSettings()


# Named presets (``--quality NAME``): the seed's look, and the most accurate settings
# that stay cheap (what "bench accuracy" measures them at is in the README).
QUALITY_PRESETS = {
    "seed": SEED_SETTINGS,
    "fine": RenderSettings(
        quantize="round",
        checker="filtered",
        sun_edge="coverage",
        sphere="analytic",
        edges="analytic",
        reflections="footprint",
        metal_fresnel="split-sum",
        # specular_aa stays "off": on smooth spheres (no normal maps) it made rims
        # brighter than their 4x self (docs/accuracy.md, "Clean up close").
    ),
}


def knobs(group=None, *, command=None) -> list:
    """RenderSettings' quality knobs (the fields declared with ``knob``), in their
    order: those of ``group`` (a KNOB_GROUPS name, or several) when it is given, those
    ``command`` offers when it is given."""
    from dataclasses import fields

    groups = (group,) if isinstance(group, str) else group
    if groups is not None:
        for name in groups:
            check_choice(name, "group", tuple(KNOB_GROUPS))
    offered = []
    for knob_field in fields(RenderSettings):
        meta = knob_field.metadata
        if "help" not in meta:
            continue
        if groups is not None and meta["group"] not in groups:
            continue
        if command is not None and meta["only"] and command not in meta["only"]:
            continue
        if command is not None and meta["without"] and command in meta["without"]:
            continue
        offered.append(knob_field)
    return offered


def knob_names(group=None) -> list:
    """The names of ``knobs(group)``."""
    return [k.name for k in knobs(group)]


def quality_knobs(command: str | None = None) -> list:
    """The knobs ``command`` offers (every one when it is None): the command line's
    options and a scene file's [settings] keys are made from them."""
    return knobs(command=command)


def _knob(name: str):
    for knob_field in knobs():
        if knob_field.name == name:
            return knob_field
    raise ValueError(f"name must be a quality knob ({', '.join(knob_names())}), got {name!r}")


def study_values(name: str, quick: bool = False) -> tuple:
    """The values of knob ``name`` the accuracy studies sweep (a quick study's when
    ``quick``); () for a knob with no rows of its own."""
    return _knob(name).metadata["quick" if quick else "study"]


def study_reference(name: str):
    """The exact value of knob ``name`` a study measures against, or None."""
    return _knob(name).metadata["reference"]


def study_row(name: str) -> str:
    """The study's name for the rows of knob ``name``."""
    return _knob(name).metadata["row"] or name


def study_label(name: str, value) -> str:
    """How the study's rows write ``value`` of knob ``name`` ("256x64", "16 samples")."""
    label = _knob(name).metadata["label"]
    whole = isinstance(value, int)
    half = sky_view_height(value) if whole else value
    return label.format(n=value, quarter=value // 4 if whole else value, half=half)


# Which sky each knob that belongs to a sky applies to, by kind (sky_kind). A kind listed
# under a knob is one it does not apply to: (the values that say what that sky does
# anyway, why). Asked for there, any other value is an error naming both (docs/cli.md).
SKY_KINDS = ("procedural", "image", "atmosphere", "none")
SKY_KNOBS = {
    "bake": {
        "image": ((), "an image sky is read from its files (a panorama converted on the GPU)"),
        "atmosphere": (("gpu",), "the atmosphere is baked on the GPU"),
        "none": ((), "this scene has no sky"),
    },
    "quantize": {
        "image": ((), "an image sky's texels are its files' own"),
        "atmosphere": ((), "the atmosphere's float texels are written by its compute shader"),
        "none": ((), "this scene has no sky"),
    },
    # For an image sky the float formats choose half or full floats for HDR images (an
    # 8-bit image is read as it is). With no sky every format is taken and changes
    # nothing, as before (tests/test_hostile_round3.py renders them all).
    "texel_format": {
        "atmosphere": (
            ("rgba16float", "rgba32float"),
            "the atmosphere's radiance is HDR, kept in float texels",
        ),
        "none": (TEXEL_FORMATS, "this scene has no sky"),
    },
    "sun_edge": {
        "image": ((), "an image sky's sun is in its pixels"),
        "atmosphere": ((), "the atmosphere draws its own sun disc"),
        "none": ((), "this scene has no sky"),
    },
    "sun_disc": {
        "procedural": ((), "the procedural sky's disc is its formula's"),
        "image": ((), "an image sky's sun is in its pixels"),
        "none": ((), "this scene has no sky"),
    },
    **{  # reflections of a sky cube: with no sky there is nothing to filter
        name: {"none": (choices, "this scene has no sky")}
        for name, choices in (
            ("reflections", REFLECTION_MODES),
            ("metal_fresnel", METAL_FRESNEL_MODES),
            ("specular_aa", SPECULAR_AA_MODES),
        )
    },
    "sky": {  # the analytic sky is the procedural sky's formula
        "image": (("cube",), "an image sky is sampled from its cube"),
        "atmosphere": (("cube",), "the atmosphere is baked into a cube"),
        "none": (("cube",), "this scene has no sky"),
    },
    **{  # the atmosphere's integration
        name: {
            kind: ((), why)
            for kind, why in (
                ("procedural", "this is the procedural sky"),
                ("image", "this sky comes from images"),
                ("none", "this scene has no sky"),
            )
        }
        for name in knob_names(("atmosphere", "multiple scattering"))
    },
}
_KIND_NAMES = {
    "procedural": "the procedural sky",
    "image": "image skies",
    "atmosphere": "the atmosphere",
}


def sky_kind(sky) -> str:
    """The kind of a scene.Sky (or None) that SKY_KNOBS is keyed by."""
    if sky is None:
        return "none"
    if sky.layout in ("procedural", "atmosphere"):
        return sky.layout
    return "image"


def knob_conflict(kind: str, name: str, value):
    """(values that kind takes, why) when knob ``name`` at ``value`` does not apply to a
    sky of ``kind``, else None."""
    fixed = SKY_KNOBS.get(name, {}).get(kind)
    if fixed is None or value in fixed[0]:
        return None
    return fixed


def knob_applies_to(name: str) -> str:
    """The skies knob ``name`` applies to, in words ("the procedural sky and image skies")."""
    kinds = [_KIND_NAMES[k] for k in SKY_KINDS[:3] if k not in SKY_KNOBS.get(name, {})]
    return " and ".join(kinds)


def knobs_for(kind: str) -> dict:
    """What ``plan`` says of a sky's knobs (SKY_KNOBS): ``applies``, those that apply to
    a sky of ``kind``, each with the values that choose something (None: every one);
    ``does_not_apply``, the others, each with the values taken as what the sky does
    anyway (any other is an error); ``changes_nothing``, any value taken, none used."""
    from dataclasses import fields

    choices = {f.name: f.metadata.get("choices") for f in fields(RenderSettings)}
    applies, others, moot = {}, {}, []
    for name, kinds in SKY_KNOBS.items():
        fixed = kinds.get(kind)
        if fixed is None:
            applies[name] = None
        elif choices[name] is not None and set(fixed[0]) == set(choices[name]):
            moot.append(name)
        elif len(fixed[0]) > 1:  # these choose something (half or full floats)
            applies[name] = list(fixed[0])
        else:
            others[name] = list(fixed[0])
    return {"applies": applies, "does_not_apply": others, "changes_nothing": moot}


def check_knobs_apply(sky, settings: RenderSettings) -> None:
    """Raise ValueError for a knob whose value does not apply to ``sky`` (a scene.Sky or
    None), naming both. Here a value is taken as asked for when no preset has it: a knob
    at its default (or at "fine"'s) cannot be told from one not given. The command line
    knows what was given and refuses even a default (commands/options.py)."""
    kind = sky_kind(sky)
    for name in SKY_KNOBS:
        value = getattr(settings, name)
        conflict = knob_conflict(kind, name, value)
        if conflict is None or any(getattr(p, name) == value for p in QUALITY_PRESETS.values()):
            continue
        taken, why = conflict
        fix = f"leave {name} at its default"
        if len(taken) > 1:
            fix = f"give {name} {' or '.join(map(repr, taken))}"
        raise ValueError(f"{name}={value!r} applies to {knob_applies_to(name)}; {why}: {fix}")


def default_quality(scene=None) -> str:
    """The preset a scene is drawn with when none is asked for: the seed's for the seed's
    own scene (whose frames stay the seed's bytes), "fine" for every other."""
    from .scene import SEED_SCENE

    return "seed" if scene is None or scene == SEED_SCENE else "fine"


def resolve_settings(settings, scene=None) -> RenderSettings:
    """RenderSettings as given, or the preset of that name ("seed", "fine"); None: the
    preset ``scene`` is drawn with by default (default_quality)."""
    if settings is None:
        return QUALITY_PRESETS[default_quality(scene)]
    if isinstance(settings, str):
        return QUALITY_PRESETS[check_choice(settings, "settings", tuple(QUALITY_PRESETS))]
    if not isinstance(settings, RenderSettings):
        raise TypeError(
            "settings must be RenderSettings or a preset name "
            f"({', '.join(QUALITY_PRESETS)}), not {type(settings).__name__}"
        )
    return settings
