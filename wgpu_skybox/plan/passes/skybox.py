"""The sky: a cube drawn last at depth 1.0 (clip z = w), less-equal, no depth writes."""

from __future__ import annotations

from ..types import DrawPlan, PassPlan
from .context import environment_feature, sky_binding

NAME = "skybox"


def plan(context) -> PassPlan | None:
    """The pass, or None without a sky."""
    if context.scene.sky is None:
        return None
    environment = context.environment
    state = context.sky_state("vs_skybox", "fs_skybox")
    return PassPlan(
        kind=NAME,
        pipeline="skybox",
        features=(environment_feature(environment, state), "depth=1.0"),
        instances=1,
        per_frame=context.camera_per_frame,
        environment=environment,
        shader=context.shader(environment, "skybox"),
        state=state,
        draws=(DrawPlan("skybox", 0, 1, sky_binding(environment)),),
        triangles=12,
    )
