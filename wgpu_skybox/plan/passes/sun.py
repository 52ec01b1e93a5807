"""The physical sky's sun: its disc drawn per pixel over the skybox, at depth 1.0 as the
sky is, in one triangle around it, so that only the pixels near the sun run the disc's
integral (shaders/sun_pass.wgsl; the disc's formulas in docs/formulas.md, section 14)."""

from __future__ import annotations

from ..types import DrawPlan, PassPlan
from .context import environment_feature, sky_binding

NAME = "sun"


def plan(context) -> PassPlan | None:
    """The pass, or None where the scene's passes draw no sun (no physical sky, a disc
    baked into the cube, a sky without one)."""
    if context.sun is None:
        return None
    environment = context.environment
    state = context.sky_state("vs_sun", "fs_sun")
    return PassPlan(
        kind=NAME,
        pipeline="sun",
        features=(environment_feature(environment, state), "disc per pixel", "depth=1.0"),
        instances=1,
        per_frame=context.camera_per_frame,
        environment=environment,
        shader=context.shader(environment, "sun_pass"),
        state=state,
        draws=(DrawPlan("sun", 0, 1, sky_binding(environment)),),
        triangles=1,
    )
