"""The output pass: the frame drawn in float colour (an HDR sky, or linear light),
exposed, tone mapped and encoded into the target."""

from __future__ import annotations

from ...model.scene import TONE_MAPS
from ..pipeline_state import PipelineSpec
from ..types import DrawPlan, PassPlan

NAME = "tone map"


def plan(context) -> PassPlan | None:
    """The pass, or None when the frame is drawn straight into the target."""
    if context.tone_map is None:
        return None
    operator, exposure = context.tone_map
    srgb = context.color == "srgb"
    encoding = "srgb out" if srgb else "linear out"
    state = PipelineSpec(
        "vs_tone_map",
        "fs_tone_map",
        constants=(
            ("exposure", exposure),
            ("tone_operator", TONE_MAPS.index(operator)),
            ("encode_srgb", int(srgb)),
        ),
    )
    return PassPlan(
        kind=NAME,
        pipeline=f"tone map ({operator}, {encoding})",
        features=(operator, f"exposure {exposure:g}", encoding, "rgba16float scene"),
        instances=1,
        per_frame=(),
        environment="flat",
        shader=("tonemap",),
        state=state,
        draws=(DrawPlan("fullscreen", 0, 1, None, "output"),),
        triangles=1,
    )
