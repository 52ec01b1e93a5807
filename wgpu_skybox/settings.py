"""Quality settings: how exactly the renderer computes what a scene shows.

Every knob defaults to the seed's choice; ``wgpu-skybox bench accuracy`` measures
what each one costs in time and gains in accuracy.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from .arguments import check_choice, check_integer
from .choices import SPHERE_BANDS, SPHERE_SEGMENTS

# The cube map's texel formats: the numpy dtype of their texels, and bytes per texel.
# (numpy dtype names: np.dtype takes them, and this module imports no numpy)
TEXEL_DTYPES = {"rgba8unorm": "uint8", "rgba16float": "float16", "rgba32float": "float32"}
TEXEL_BYTES = {"rgba8unorm": 4, "rgba16float": 8, "rgba32float": 16}
TEXEL_FORMATS = tuple(TEXEL_DTYPES)
QUANTIZE_MODES = ("truncate", "round")
BAKE_MODES = ("cpu", "gpu")
SKY_MODES = ("cube", "analytic")
SPHERE_MODES = ("mesh", "analytic")
MSAA_COUNTS = (1, 4)
# Antialiasing by analysis (docs/formulas.md, section 5): each off by default.
CHECKER_MODES = ("sharp", "filtered")  # filtered: the cells averaged over the pixel
SUN_EDGE_MODES = ("step", "coverage")  # coverage: the disc's share of each texel/pixel
MSAA_SHADING_MODES = ("sample", "pixel")  # pixel: with MSAA, the floor shaded once a pixel
EDGE_MODES = ("aliased", "analytic")  # analytic: silhouettes by their share of each pixel
DEPTH_FORMATS = ("depth24plus", "depth32float")
MAX_SUPERSAMPLE = 8
# What one GPU invocation can loop over on lavapipe (65,535 iterations in all).
MAX_PREFILTER_SAMPLES = 65000
MAX_MULTISCATTER_STEPS = 1000


def knob(default, help: str, *, choices=None, metavar=None, only=None, without=None):
    """A RenderSettings field that is a quality knob: its ``help`` (the default is
    appended), its choices, and which commands offer it (``only``: just these;
    ``without``: all but these). The command line's options and the accuracy study's
    knobs are made from this metadata (commands/options.py), so a knob is declared here
    once."""
    meta = {"help": help, "choices": choices, "metavar": metavar, "only": only}
    meta["without"] = without
    return field(default=default, metadata=meta)


@dataclass(frozen=True)
class RenderSettings:
    """The renderer's quality knobs (the scene's sky sets the cube face size)."""

    checker: str = knob(
        "sharp",
        "the floor's cells at the pixel centre, or averaged over the pixel",
        choices=CHECKER_MODES,
    )
    sun_edge: str = knob(
        "step",
        "the sun disc's edge as a step, or its share of each texel or pixel",
        choices=SUN_EDGE_MODES,
    )
    edges: str = knob(
        "aliased",
        "silhouettes (the floor's border, ray-cast spheres) as they fall on pixel "
        "centres, or by their share of each pixel",
        choices=EDGE_MODES,
    )
    prefilter_samples: int = knob(  # GGX samples a texel of a rough metal's mip chain
        64, "GGX samples a texel of the sky's mips for rough metals", metavar="N"
    )
    msaa_shading: str = knob(
        "sample",
        "with --msaa 4: shade the floor per sample, or once a pixel",
        choices=MSAA_SHADING_MODES,
    )
    sky: str = knob("cube", "cube map, or the sky formula per pixel", choices=SKY_MODES)
    sphere: str = knob(
        "analytic",
        "a per-pixel ray cast of the exact sphere, or the seed's UV-sphere mesh",
        choices=SPHERE_MODES,
    )
    texel_format: str = knob(
        "rgba8unorm",
        "cube map texel format (for HDR images, rgba32float keeps values beyond half floats)",
        choices=TEXEL_FORMATS,
    )
    quantize: str = knob(
        "truncate",
        "how the bake rounds to the format: floor(255 c) as the seed does, or to nearest",
        choices=QUANTIZE_MODES,
    )
    bake: str = knob(  # the page always bakes with the compute shader
        "cpu",
        "bake the cube map with numpy or a compute shader",
        choices=BAKE_MODES,
        without=("web", "serve"),
    )
    sphere_bands: int = SPHERE_BANDS  # the mesh's tessellation: --tessellation BxS
    sphere_segments: int = SPHERE_SEGMENTS
    msaa: int = knob(1, "multisample count, 1 or 4", choices=MSAA_COUNTS, metavar="N")
    supersample: int = knob(
        1,
        f"render K x K samples per pixel and average (1..{MAX_SUPERSAMPLE})",
        metavar="K",
        only=("snapshot",),
    )
    depth_format: str = "depth24plus"
    # The atmosphere's integration (a [sky] model = "atmosphere" only; docs/accuracy.md).
    atmosphere_steps: int = knob(
        48, "the atmosphere's steps along each view ray of the cube's bake", metavar="N"
    )
    transmittance_size: int = knob(
        256, "the atmosphere's transmittance LUT width (its height a quarter)", metavar="W"
    )
    transmittance_steps: int = knob(
        40, "steps to the top of the atmosphere a transmittance LUT texel", metavar="N"
    )
    multiscatter_size: int = knob(
        32, "the atmosphere's multiple-scattering LUT size (N x N)", metavar="N"
    )
    multiscatter_steps: int = knob(
        20, "steps along each of the multiple-scattering LUT's 64 directions", metavar="N"
    )

    def __post_init__(self):
        for name, choices in (
            ("edges", EDGE_MODES),
            ("checker", CHECKER_MODES),
            ("sun_edge", SUN_EDGE_MODES),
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
    ),
}


def resolve_settings(settings) -> RenderSettings:
    """RenderSettings as given, or the preset of that name ("seed", "fine")."""
    if isinstance(settings, str):
        return QUALITY_PRESETS[check_choice(settings, "settings", tuple(QUALITY_PRESETS))]
    if not isinstance(settings, RenderSettings):
        raise TypeError(
            "settings must be RenderSettings or a preset name "
            f"({', '.join(QUALITY_PRESETS)}), not {type(settings).__name__}"
        )
    return settings


def quality_knobs(command: str | None = None) -> list:
    """RenderSettings' quality knobs (the fields declared with ``knob``), those
    ``command`` offers when it is given: the command line's options and a scene file's
    [settings] keys are made from them."""
    from dataclasses import fields

    offered = []
    for knob_field in fields(RenderSettings):
        meta = knob_field.metadata
        if "help" not in meta:
            continue
        if command is not None and meta["only"] and command not in meta["only"]:
            continue
        if command is not None and meta["without"] and command in meta["without"]:
            continue
        offered.append(knob_field)
    return offered
