"""The -srgb target's pass: the frame's bytes, drawn into a plain 8-bit texture (the
scene's, or the tone map's output), handed to an -srgb target as the light it encodes
back to the same bytes (shaders/srgb_target.wgsl)."""

from __future__ import annotations

from ..pipeline_state import PipelineSpec
from ..types import DrawPlan, PassPlan

NAME = "srgb target"


def plan(context) -> PassPlan | None:
    """The pass, or None for a plain target (which stores the frame's values as given)."""
    if not context.srgb_target:
        return None
    return PassPlan(
        kind=NAME,
        pipeline="srgb target (8-bit frame decoded for the target to encode)",
        features=("rgba8unorm frame", "decoded to light", "encoded again by the target"),
        instances=1,
        per_frame=(),
        environment="flat",
        shader=("srgb", "fullscreen", "srgb_target"),
        state=PipelineSpec("vs_fullscreen", "fs_srgb_target"),
        draws=(DrawPlan("fullscreen", 0, 1, None, "output"),),
        triangles=1,
    )
