"""The physical sky: a planet's atmosphere, and what of it a scene asks to simulate.

``Atmosphere`` holds the model's keys (Hillaire's Earth by default, SI units), checked
once; ``atmosphere_plan`` turns it and the settings into the compute passes that build
the sky (docs/formulas.md, section 13): a transmittance LUT, a multiple-scattering LUT
when "multiple" is asked, the ground's irradiance LUT when the ground reflects light
(``ground_albedo`` > 0), and the bake of the cube's faces. An effect left out removes
its pass or its term at compile time (override constants), not only its value.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from ..runtime.arguments import check_number, check_vector, excerpt

EFFECTS = ("rayleigh", "mie", "ozone", "multiple", "sun_disc")
# The multiple-scattering LUT's directions (an 8 x 8 grid on the sphere).
MULTISCATTER_DIRECTIONS = 64
# The ground's irradiance LUT (a lit ground, ground_albedo > 0): its texels over the
# sun's cosine at the ground, from -1 to 1, and its hemisphere's quadrature, rows of
# mu^2 by azimuths from the sun over [0, pi], each direction marched in GROUND_STEPS.
GROUND_IRRADIANCE_SIZE = 128
GROUND_ROWS, GROUND_AZIMUTHS = 64, 16
GROUND_STEPS = 32
LUT_FORMAT = "rgba16float"  # every LUT: filterable, a storage format everywhere
LUT_TEXEL_BYTES = 8
MAX_ALTITUDE_FACTOR = 100.0  # the eye may be up to 100 planet radii above the ground


def sun_direction(elevation: float, azimuth: float) -> tuple:
    """The unit direction towards the sun: (sin a cos e, sin e, -cos a cos e), degrees;
    azimuth 0 is along -Z, 90 along +X."""
    e, a = math.radians(elevation), math.radians(azimuth)
    return (math.sin(a) * math.cos(e), math.sin(e), -math.cos(a) * math.cos(e))


def sky_view_height(width: int) -> int:
    """The sky-view LUT's height for ``width`` azimuths: half of it, rounded to even so
    that the horizon falls between two rows (shaders/atmosphere_sky_view.wgsl)."""
    return max(2, 2 * (width // 4))


def sun_on_path(path, time: float) -> tuple:
    """The sun's (elevation, azimuth) at ``time`` seconds on ``path`` (Atmosphere.sun_path):
    each angle linear from its start to its end over the path's seconds, held before and
    after."""
    (e0, a0), (e1, a1), seconds = path
    f = min(max(float(time) / seconds, 0.0), 1.0)
    return (e0 + (e1 - e0) * f, a0 + (a1 - a0) * f)


def _non_negative(value, name: str, high: float = 1.0):
    return check_number(value, name, 0.0, high)


@dataclass(frozen=True)
class Atmosphere:
    """A planet's atmosphere seen from ``altitude`` metres above its ground.

    Densities are per metre at the ground (Rayleigh and Mie exponential, ozone a tent
    of peak 1 at 25 km, 0 at 10 and 40 km); ``sun_irradiance`` is the sun's white
    irradiance at the top of the atmosphere, the unit the radiance comes out in;
    ``ground_albedo`` the ground's Lambertian albedo (Bevy's Earth: 0.3), lit by the sun
    and the sky, 0 a black ground.
    ``effects``: any subset of EFFECTS; each one left out is not built.
    ``sun_path_to`` (elevation, azimuth) and ``sun_path_seconds``: the sun moves from
    ``sun_path_from`` (by default the model's sun_elevation and sun_azimuth as it is made)
    there over so many seconds of the scene's time, each angle linearly, and stays
    (``sun_path``, ``sun_on_path``); moving the sun by its angles leaves the path.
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
    ground_albedo: float = 0.3
    sun_irradiance: float = 1.0
    sun_angular_radius: float = 0.004675
    effects: tuple = field(default=EFFECTS)
    sun_path_to: tuple | None = None
    sun_path_seconds: float = 0.0
    sun_path_from: tuple | None = None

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
        self._check_sun_path()

    def _check_sun_path(self):
        set_ = object.__setattr__
        seconds = check_number(self.sun_path_seconds, "sun_path_seconds", 0.0, 1e7)
        set_(self, "sun_path_seconds", seconds)
        if self.sun_path_to is None:
            for name, value in (
                ("sun_path_seconds", seconds),
                ("sun_path_from", self.sun_path_from),
            ):
                if value:
                    raise ValueError(
                        f"{name} needs sun_path_to, the [elevation, azimuth] the sun moves to"
                    )
            return
        start = self.sun_path_from or (self.sun_elevation, self.sun_azimuth)
        for name, angles in (("sun_path_from", start), ("sun_path_to", self.sun_path_to)):
            angles = check_vector(angles, f"{name} (elevation, azimuth)", 2)
            check_number(angles[0], f"{name}'s elevation", -90.0, 90.0)
            check_number(angles[1], f"{name}'s azimuth", -360.0, 360.0)
            set_(self, name, angles)
        if not seconds:
            raise ValueError(
                "sun_path_to needs sun_path_seconds, the seconds the sun takes to get there"
            )

    @property
    def sun(self) -> tuple:
        """The unit direction towards the sun."""
        return sun_direction(self.sun_elevation, self.sun_azimuth)

    def with_sun_at(self, **angles) -> Atmosphere:
        """The model with ``sun_elevation`` and/or ``sun_azimuth`` set as the scene file
        sets them: a sun path then starts there (``dataclasses.replace`` keeps the path's
        start, as a frame moving the sun along it does)."""
        from dataclasses import replace

        return replace(self, **angles, sun_path_from=None)

    @property
    def sun_path(self) -> tuple | None:
        """((elevation, azimuth) at time 0, (elevation, azimuth) at the end, seconds), or
        None for a sun that stays."""
        if self.sun_path_to is None:
            return None
        return (self.sun_path_from, self.sun_path_to, self.sun_path_seconds)

    def has(self, effect: str) -> bool:
        """True when the scene asks for ``effect``."""
        return effect in self.effects


# The sun disc's limb darkening, I(mu) / I(1) = mu^alpha for R, G, B: the power law fitted
# to Neckel and Labs (1994), as shaders/sun.wgsl's LIMB_ALPHA (held equal by a test).
SUN_LIMB_ALPHA = (0.397, 0.503, 0.652)


def sun_solid_angle(angular_radius: float) -> float:
    """The sun disc's solid angle 2 pi (1 - cos r), as 4 pi sin^2(r / 2) (no cancellation)."""
    return 4.0 * math.pi * math.sin(0.5 * angular_radius) ** 2


# The largest value each cube format holds: radiance beyond it is clamped, not infinite.
LARGEST = {"rgba16float": 65504.0, "rgba32float": 3.4e38}


def sun_disc_peak(model: Atmosphere, face_size: int) -> float:
    """The most a texel of the cube holds of the sun's disc, before the air dims it: the
    disc's radiance (irradiance over its solid angle) where it covers a texel, and all of
    its irradiance over the texel's solid angle where it is smaller than one. A texel of
    face ``face_size`` at the sun spans (2 / N)^2 |d_major|^3 of solid angle."""
    disc = 4.0 * math.pi * math.sin(0.5 * model.sun_angular_radius) ** 2
    texel = (2.0 / face_size) ** 2 * max(abs(c) for c in model.sun) ** 3
    return model.sun_irradiance / max(disc, texel)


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
