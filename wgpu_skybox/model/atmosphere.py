"""The physical sky: a planet's atmosphere, and what of it a scene asks to simulate.

``Atmosphere`` holds the model's keys (Hillaire's Earth by default, SI units), checked
once; ``atmosphere_plan`` turns it and the settings into the compute passes that build
the sky (docs/formulas.md, section 13): a transmittance LUT, a multiple-scattering LUT
when "multiple" is asked, and the bake of the cube's faces. An effect left out removes
its pass or its term at compile time (override constants), not only its value.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from ..runtime.arguments import check_number, check_vector, excerpt

EFFECTS = ("rayleigh", "mie", "ozone", "multiple", "sun_disc")
# The multiple-scattering LUT's directions (an 8 x 8 grid on the sphere).
MULTISCATTER_DIRECTIONS = 64
LUT_FORMAT = "rgba16float"  # both LUTs: filterable, a storage format everywhere
LUT_TEXEL_BYTES = 8
MAX_ALTITUDE_FACTOR = 100.0  # the eye may be up to 100 planet radii above the ground


def sun_direction(elevation: float, azimuth: float) -> tuple:
    """The unit direction towards the sun: (sin a cos e, sin e, -cos a cos e), degrees;
    azimuth 0 is along -Z, 90 along +X."""
    e, a = math.radians(elevation), math.radians(azimuth)
    return (math.sin(a) * math.cos(e), math.sin(e), -math.cos(a) * math.cos(e))


def _non_negative(value, name: str, high: float = 1.0):
    return check_number(value, name, 0.0, high)


@dataclass(frozen=True)
class Atmosphere:
    """A planet's atmosphere seen from ``altitude`` metres above its ground.

    Densities are per metre at the ground (Rayleigh and Mie exponential, ozone a tent
    of peak 1 at 25 km, 0 at 10 and 40 km); ``sun_irradiance`` is the sun's white
    irradiance at the top of the atmosphere, the unit the radiance comes out in.
    ``effects``: any subset of EFFECTS; each one left out is not built.
    """

    sun_elevation: float = 30.0
    sun_azimuth: float = 0.0
    altitude: float = 200.0
    planet_radius: float = 6360e3
    atmosphere_height: float = 100e3
    rayleigh_scattering: tuple = (5.802e-6, 13.558e-6, 33.1e-6)
    rayleigh_scale_height: float = 8000.0
    mie_scattering: float = 3.996e-6
    mie_extinction: float = 4.440e-6
    mie_scale_height: float = 1200.0
    mie_g: float = 0.8
    ozone_absorption: tuple = (0.650e-6, 1.881e-6, 0.085e-6)
    ground_albedo: float = 0.0
    sun_irradiance: float = 1.0
    sun_angular_radius: float = 0.004675
    effects: tuple = field(default=EFFECTS)

    def __post_init__(self):
        number = check_number
        set_ = object.__setattr__  # frozen: the checked values replace the given ones
        set_(self, "sun_elevation", number(self.sun_elevation, "sun_elevation", -90.0, 90.0))
        set_(self, "sun_azimuth", number(self.sun_azimuth, "sun_azimuth", -360.0, 360.0))
        radius = number(self.planet_radius, "planet_radius", 1e3, 1e9)
        set_(self, "planet_radius", radius)
        height = number(self.atmosphere_height, "atmosphere_height", 1.0, 1e8)
        set_(self, "atmosphere_height", height)
        high = MAX_ALTITUDE_FACTOR * radius
        set_(self, "altitude", number(self.altitude, "altitude (above the ground)", 0.0, high))
        for name in ("rayleigh_scattering", "ozone_absorption"):
            vector = check_vector(getattr(self, name), name)
            if any(not 0.0 <= c <= 1.0 for c in vector):
                raise ValueError(f"{name} must have components in [0, 1] (per metre)")
            set_(self, name, vector)
        for name in ("rayleigh_scale_height", "mie_scale_height"):
            set_(self, name, number(getattr(self, name), name, 1.0, 1e7))
        set_(self, "mie_scattering", _non_negative(self.mie_scattering, "mie_scattering"))
        set_(self, "mie_extinction", _non_negative(self.mie_extinction, "mie_extinction"))
        if self.mie_extinction < self.mie_scattering:
            raise ValueError(
                "mie_extinction must be at least mie_scattering (extinction is scattering "
                "plus absorption)"
            )
        set_(self, "mie_g", number(self.mie_g, "mie_g", -0.999, 0.999))
        set_(self, "ground_albedo", _non_negative(self.ground_albedo, "ground_albedo"))
        set_(self, "sun_irradiance", number(self.sun_irradiance, "sun_irradiance", 1e-9, 1e9))
        set_(
            self,
            "sun_angular_radius",
            number(self.sun_angular_radius, "sun_angular_radius", 1e-5, 0.2),
        )
        effects = self.effects
        if isinstance(effects, str) or not isinstance(effects, (list, tuple)):
            raise TypeError(f"effects must be a list of names, not {type(effects).__name__}")
        if not effects:
            raise ValueError(f"effects must name at least one of {', '.join(EFFECTS)}")
        for name in effects:
            if not isinstance(name, str):
                raise TypeError(
                    f"effects must be a list of names (strings), not {excerpt(effects)}"
                )
            if name not in EFFECTS:
                raise ValueError(
                    f"effects: unknown effect {name!r}; expected any of {', '.join(EFFECTS)}"
                )
        if len(set(effects)) != len(effects):
            raise ValueError("effects names an effect twice")
        set_(self, "effects", tuple(e for e in EFFECTS if e in effects))  # in one order

    @property
    def sun(self) -> tuple:
        """The unit direction towards the sun."""
        return sun_direction(self.sun_elevation, self.sun_azimuth)

    def has(self, effect: str) -> bool:
        """True when the scene asks for ``effect``."""
        return effect in self.effects


@dataclass(frozen=True)
class ComputePassPlan:
    """One compute pass that builds the atmosphere's sky: its shader files (joined in
    order), entry point, override constants, the texture it writes (a LUT, or "cube"),
    the size it runs over, and whether it depends on the sun (re-run when it moves)."""

    name: str
    shader: tuple
    entry: str
    constants: tuple  # ((name, value), ...)
    target: str  # "transmittance", "multiscatter" or "cube"
    size: tuple  # (width, height) of the target (a cube: its face, each of 6 layers)
    steps: str  # what it integrates with, for the plan's text
    memory_bytes: int
    # ((binding, resource), ...) of group 0: "parameters" (the model's uniform block),
    # "grid" (cube_grid's), "faces" (the cube's layers), "lut out", "transmittance",
    # "sampler" (linear, for the LUTs), "multiscatter".
    bindings: tuple = ()
    sun: bool = False
    # The integration steps one texel takes (its layers' included): how long the pass
    # runs, so how it is split into tiles (atmosphere_bake.tiles).
    steps_per_texel: int = 1


@dataclass(frozen=True)
class AtmospherePlan:
    """The atmosphere's passes, in order, and the parameters they read."""

    model: Atmosphere
    passes: tuple

    @property
    def luts(self) -> tuple:
        """The LUT passes (not the cube's bake)."""
        return tuple(p for p in self.passes if p.target != "cube")


# The largest value each cube format holds: radiance beyond it is clamped, not infinite.
LARGEST = {"rgba16float": 65504.0, "rgba32float": 3.4e38}
_READS_TRANSMITTANCE = ((3, "transmittance"), (4, "sampler"))


def sun_disc_peak(model: Atmosphere, face_size: int) -> float:
    """The most a texel of the cube holds of the sun's disc, before the air dims it: the
    disc's radiance (irradiance over its solid angle) where it covers a texel, and all of
    its irradiance over the texel's solid angle where it is smaller than one. A texel of
    face ``face_size`` at the sun spans (2 / N)^2 |d_major|^3 of solid angle."""
    disc = 4.0 * math.pi * math.sin(0.5 * model.sun_angular_radius) ** 2
    texel = (2.0 / face_size) ** 2 * max(abs(c) for c in model.sun) ** 3
    return model.sun_irradiance / max(disc, texel)


def atmosphere_plan(model: Atmosphere, settings, face_size: int, cube_format: str, cube_bytes: int):
    """The compute passes that build ``model``'s sky into a cube of ``face_size``."""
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
            bindings=((1, "parameters"), (2, "lut out")),
            steps_per_texel=settings.transmittance_steps,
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
                bindings=((1, "parameters"), (2, "lut out"), *_READS_TRANSMITTANCE),
                steps_per_texel=MULTISCATTER_DIRECTIONS * settings.multiscatter_steps,
            )
        )
    scattering = "atmosphere_multiple" if multiple else "atmosphere_single"
    passes.append(
        ComputePassPlan(
            name="sky bake",
            shader=("cube_grid", "storage_out", "atmosphere", scattering, "atmosphere_sky"),
            entry="cs_atmosphere",
            constants=(
                *flags,
                ("sun_disc", int(model.has("sun_disc"))),
                ("view_steps", settings.atmosphere_steps),
                ("largest", LARGEST[cube_format]),
            ),
            target="cube",
            size=(face_size, face_size),
            steps=f"{settings.atmosphere_steps} steps a texel",
            memory_bytes=cube_bytes,
            bindings=(
                (0, "grid"),
                (1, "parameters"),
                *_READS_TRANSMITTANCE,
                *(((5, "multiscatter"),) if multiple else ()),
                (9, "faces"),
                (10, "sun light"),
            ),
            sun=True,
            steps_per_texel=6 * settings.atmosphere_steps,
        )
    )
    return AtmospherePlan(model=model, passes=tuple(passes))


# The uniform block of shaders/atmosphere.wgsl (struct Atmosphere), 96 bytes; the sun's
# direction is its floats SUN_OFFSET .. SUN_OFFSET + 2, the tile's first texel (two u32)
# TILE_OFFSET and TILE_OFFSET + 1 (0, 0: a pass dispatched whole).
PARAMETER_FLOATS = 24
SUN_OFFSET = 16
TILE_OFFSET = 20


def parameter_block(model: Atmosphere):
    """The 24 float32 of atmosphere.wgsl's uniform block for ``model``."""
    import numpy as np

    block = np.zeros(PARAMETER_FLOATS, np.float32)
    block[0:3] = model.rayleigh_scattering
    block[3] = model.rayleigh_scale_height
    block[4:7] = model.ozone_absorption
    block[7] = model.planet_radius
    block[8:12] = (model.mie_scattering, model.mie_extinction, model.mie_scale_height, model.mie_g)
    block[12:16] = (
        model.atmosphere_height,
        model.altitude,
        model.ground_albedo,
        model.sun_irradiance,
    )
    block[SUN_OFFSET : SUN_OFFSET + 3] = model.sun
    block[19] = model.sun_angular_radius
    return block
