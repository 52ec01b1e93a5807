"""The checker floor: matte, or reflecting the sky (or the background), lit or not."""

from __future__ import annotations

from ..pipeline_state import CORNER_LAYOUT, PipelineSpec
from ..types import DrawPlan, PassPlan
from .context import environment_feature, sky_binding

NAME = "floor"


def environment(context) -> str:
    """What the floor's shader samples: the sky's environment when it reflects."""
    return context.environment if context.scene.floor.reflection > 0.0 else "flat"


def constants(context, edged: bool) -> tuple:
    """The floor's override constants (its edge pass's too)."""
    checker = (("checker_filtered", int(context.settings.checker == "filtered")),)
    lit = "floor" in context.lit
    return context.constants(environment(context), edged=edged, lit=lit, reflects=True) + checker


def plan(context) -> PassPlan | None:
    """The pass, or None without a floor."""
    floor = context.scene.floor
    if floor is None:
        return None
    settings = context.settings
    reflects = floor.reflection > 0.0
    sky = environment(context)
    # Shaded once a pixel when MSAA is asked to resolve coverage only.
    pixel = settings.msaa > 1 and settings.msaa_shading == "pixel"
    entries = ("vs_floor_pixel", "fs_floor_pixel") if pixel else ("vs_floor", "fs_floor")
    state = PipelineSpec(
        *entries,
        (CORNER_LAYOUT,),
        constants=constants(context, edged=context.edges),
        depth_format=settings.depth_format,
    )
    features = ("checker-filtered",) if state.constant("checker_filtered") else ("checker",)
    if pixel:
        features += ("pixel-shaded",)
    if reflects:  # the sky's environment, or the background
        shown = environment_feature(sky, state)
        features += ("reflection",) if shown == "background" else (shown,)
    if state.constant("sky_lit"):
        features += ("lit-sky",)
    return PassPlan(
        kind=NAME,
        pipeline="floor" if reflects else "floor matte",
        features=features,
        instances=1,
        per_frame=context.camera_per_frame,
        environment=sky,
        shader=context.shader(sky, context.irradiance_file("floor"), "floor"),
        state=state,
        draws=(DrawPlan("floor", 0, 1, sky_binding(sky)),),
        triangles=2,
    )
