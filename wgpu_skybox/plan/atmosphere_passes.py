"""The compute passes that build the atmosphere's sky: its LUTs, then the cube."""

from __future__ import annotations

from dataclasses import dataclass

from ..model.atmosphere import (
    LARGEST,
    LUT_TEXEL_BYTES,
    MULTISCATTER_DIRECTIONS,
    Atmosphere,
)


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


_READS_TRANSMITTANCE = ((3, "transmittance"), (4, "sampler"))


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
