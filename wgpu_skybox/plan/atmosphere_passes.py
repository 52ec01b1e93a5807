"""The compute passes that build the atmosphere's sky: its LUTs, then the cube."""

from __future__ import annotations

from dataclasses import dataclass

from ..model.atmosphere import (
    GROUND_AZIMUTHS,
    GROUND_IRRADIANCE_SIZE,
    GROUND_ROWS,
    GROUND_STEPS,
    LARGEST,
    LUT_FORMAT,
    LUT_TEXEL_BYTES,
    MULTISCATTER_DIRECTIONS,
    Atmosphere,
    sky_view_height,
)
from .compute import BindingPlan, ComputePassPlan, ResourcePlan


@dataclass(frozen=True)
class AtmospherePlan:
    """The atmosphere's passes, in order, and the parameters they read."""

    model: Atmosphere
    passes: tuple
    resources: tuple = ()  # the LUTs' textures
    # True: the sun's disc is baked into the cube (settings.sun_disc "baked"); else the
    # cube holds the sky alone and the scene's passes draw the disc.
    disc_in_cube: bool = False
    # "exact": each cube texel's ray marched; "lut": the sky-view LUT marched, the cube
    # filled from it (settings.sky_march, resolved by make_plan).
    march: str = "exact"

    @property
    def luts(self) -> tuple:
        """The LUT passes (not the cube's bake)."""
        return tuple(p for p in self.passes if p.target != "cube")


_READS_TRANSMITTANCE = (
    BindingPlan(3, "transmittance LUT", "texture"),
    BindingPlan(4, "LUT sampler", "sampler"),
)
_PARAMETERS = BindingPlan(1, "atmosphere parameters", "uniform")
_TILED = {"tile_origin": "atmosphere parameters", "storage_format": "rgba16float"}


def atmosphere_plan(
    model: Atmosphere,
    settings,
    face_size: int,
    cube_format: str,
    cube_bytes: int,
    march: str = "exact",
):
    """The compute passes that build ``model``'s sky into a cube of ``face_size``;
    ``march`` "lut" marches the sky-view LUT and fills the cube from it."""
    flags = (
        ("use_rayleigh", int(model.has("rayleigh"))),
        ("use_mie", int(model.has("mie"))),
        ("use_ozone", int(model.has("ozone"))),
    )
    width = settings.transmittance_size
    height = max(1, width // 4)
    passes = [
        ComputePassPlan(
            name="transmittance LUT",
            shader=("atmosphere", "atmosphere_transmittance"),
            entry="cs_transmittance",
            constants=(*flags, ("transmittance_steps", settings.transmittance_steps)),
            target="transmittance",
            size=(width, height),
            steps=f"{settings.transmittance_steps} steps a texel",
            memory_bytes=width * height * LUT_TEXEL_BYTES,
            bindings=(_PARAMETERS, BindingPlan(2, "transmittance LUT", "storage")),
            steps_per_texel=settings.transmittance_steps,
            **_TILED,
        )
    ]
    multiple = model.has("multiple")
    if multiple:
        n = settings.multiscatter_size
        passes.append(
            ComputePassPlan(
                name="multiple-scattering LUT",
                shader=("atmosphere", "atmosphere_multiscatter"),
                entry="cs_multiscatter",
                constants=(*flags, ("multiscatter_steps", settings.multiscatter_steps)),
                target="multiscatter",
                size=(n, n),
                steps=(
                    f"{MULTISCATTER_DIRECTIONS} directions x {settings.multiscatter_steps} steps"
                ),
                memory_bytes=n * n * LUT_TEXEL_BYTES,
                bindings=(
                    _PARAMETERS,
                    BindingPlan(2, "multiple-scattering LUT", "storage"),
                    *_READS_TRANSMITTANCE,
                ),
                steps_per_texel=MULTISCATTER_DIRECTIONS * settings.multiscatter_steps,
                **_TILED,
            )
        )
    scattering = "atmosphere_multiple" if multiple else "atmosphere_single"
    disc_in_cube = model.has("sun_disc") and settings.sun_disc == "baked"
    reads_multiple = (BindingPlan(5, "multiple-scattering LUT", "texture"),) if multiple else ()
    # A black ground reflects nothing: no LUT of its light, nothing bound for it.
    lit_ground = model.ground_albedo > 0.0
    if lit_ground:
        directions = GROUND_ROWS * GROUND_AZIMUTHS
        passes.append(
            ComputePassPlan(
                name="ground irradiance LUT",
                shader=(
                    "atmosphere",
                    scattering,
                    "atmosphere_march",
                    "atmosphere_ground_irradiance",
                ),
                entry="cs_ground_irradiance",
                constants=(
                    *flags,
                    ("ground_steps", GROUND_STEPS),
                    ("ground_rows", GROUND_ROWS),
                    ("ground_azimuths", GROUND_AZIMUTHS),
                ),
                target="ground",
                size=(GROUND_IRRADIANCE_SIZE, 1),
                steps=f"{directions} directions x {GROUND_STEPS} steps",
                memory_bytes=GROUND_IRRADIANCE_SIZE * LUT_TEXEL_BYTES,
                bindings=(
                    _PARAMETERS,
                    BindingPlan(2, "ground irradiance LUT", "storage"),
                    *_READS_TRANSMITTANCE,
                    *reads_multiple,
                ),
                steps_per_texel=directions * GROUND_STEPS,
                **_TILED,
            )
        )
    ground = "atmosphere_ground_lit" if lit_ground else "atmosphere_ground_black"
    view = (scattering, ground, "atmosphere_march", "atmosphere_view")
    reads_luts = (
        *_READS_TRANSMITTANCE,
        *reads_multiple,
        *((BindingPlan(6, "ground irradiance LUT", "texture"),) if lit_ground else ()),
    )
    writes_cube = (
        BindingPlan(9, "sky cube map", "storage", 0),
        BindingPlan(10, "sun light", "buffer out"),
    )
    sun_constants = (("sun_disc", int(model.has("sun_disc"))), ("largest", LARGEST[cube_format]))
    if march == "lut":
        size = (settings.sky_view_size, sky_view_height(settings.sky_view_size))
        passes += [
            ComputePassPlan(
                name="sky-view LUT",
                shader=("atmosphere", *view, "atmosphere_sky_view"),
                entry="cs_sky_view",
                constants=(*flags, *sun_constants, ("view_steps", settings.sky_view_steps)),
                target="sky view",
                size=size,
                steps=f"{settings.sky_view_steps} steps a texel",
                memory_bytes=size[0] * size[1] * LUT_TEXEL_BYTES,
                bindings=(_PARAMETERS, BindingPlan(2, "sky-view LUT", "storage"), *reads_luts),
                again="sun",
                steps_per_texel=settings.sky_view_steps,
                **_TILED,
            ),
            ComputePassPlan(
                name="sky fill",
                shader=(
                    "cube_grid",
                    "storage_out",
                    "atmosphere",
                    *view,
                    "atmosphere_sky_view",
                    "atmosphere_sky_fill",
                ),
                entry="cs_sky_fill",
                # view_steps: the one march it makes, along the sun (its light)
                constants=(*flags, *sun_constants, ("view_steps", settings.atmosphere_steps)),
                target="cube",
                size=(face_size, face_size),
                steps="a lookup a texel",
                memory_bytes=cube_bytes,
                bindings=(
                    BindingPlan(0, "cube grid", "uniform"),
                    _PARAMETERS,
                    *reads_luts,
                    BindingPlan(7, "sky-view LUT", "texture"),
                    *writes_cube,
                ),
                again="sun",
                steps_per_texel=6,
                tile_origin="atmosphere parameters",
                storage_format=cube_format,
            ),
        ]
    else:
        passes.append(
            ComputePassPlan(
                name="sky bake",
                shader=("cube_grid", "storage_out", "atmosphere", *view, "atmosphere_sky"),
                entry="cs_atmosphere",
                constants=(
                    *flags,
                    *sun_constants,
                    ("disc_in_cube", int(disc_in_cube)),
                    ("view_steps", settings.atmosphere_steps),
                ),
                target="cube",
                size=(face_size, face_size),
                steps=f"{settings.atmosphere_steps} steps a texel",
                memory_bytes=cube_bytes,
                bindings=(
                    BindingPlan(0, "cube grid", "uniform"),
                    _PARAMETERS,
                    *reads_luts,
                    *writes_cube,
                ),
                again="sun",
                steps_per_texel=6 * settings.atmosphere_steps,
                tile_origin="atmosphere parameters",
                storage_format=cube_format,
            )
        )
    luts = tuple(
        ResourcePlan(p.name, "texture", p.size, LUT_FORMAT) for p in passes if p.target != "cube"
    )
    return AtmospherePlan(
        model=model, passes=tuple(passes), resources=luts, disc_in_cube=disc_in_cube, march=march
    )


# The uniform block of shaders/atmosphere.wgsl (struct Atmosphere), 96 bytes; the sun's
# direction is its floats SUN_OFFSET .. SUN_OFFSET + 2, the tile's first texel (two u32)
# TILE_OFFSET and TILE_OFFSET + 1 (0, 0: a pass dispatched whole).
