"""The floor's border drawn again after the sky: the pixels its silhouette crosses,
blended by their share (settings.edges = "analytic")."""

from __future__ import annotations

from dataclasses import replace

from ..pipeline_state import CORNER_LAYOUT, PipelineSpec
from ..types import DrawPlan
from . import floor
from .context import sky_binding

NAME = "floor edges"


def plan(context):
    """The pass, or None without a floor or without analytic edges."""
    base = floor.plan(context) if context.edges else None
    if base is None:
        return None
    state = PipelineSpec(
        "vs_floor_edge",
        "fs_floor_edge",
        (CORNER_LAYOUT,),
        overlay="edges",
        blend=True,
        constants=floor.constants(context, edged=False),
        depth_format=context.settings.depth_format,
    )
    return replace(
        base,
        kind=NAME,
        pipeline=f"{base.pipeline} edges",
        features=("coverage", "blend"),
        state=state,
        draws=(DrawPlan("floor border", 0, 1, sky_binding(base.environment)),),
        triangles=8,  # the ring along the border
    )
