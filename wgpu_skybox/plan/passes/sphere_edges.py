"""The ray-cast spheres drawn again after the sky: the pixels their silhouettes cross,
blended by their share (settings.edges = "analytic"; a mesh's silhouette is a polygon)."""

from __future__ import annotations

from dataclasses import replace

from ..pipeline_state import SPHERE_BUFFERS, PipelineSpec
from . import spheres

NAME = "sphere edges"


def plan(context):
    """The pass, or None without ray-cast sky spheres or without analytic edges."""
    base = spheres.plan(context) if context.edges and context.raycast else None
    if base is None:
        return None
    lit = "spheres" in context.lit
    # Blending sees each pixel once: one proxy polygon.
    state = PipelineSpec(
        "vs_sphere_raycast",
        "fs_sphere_raycast_edge",
        SPHERE_BUFFERS,
        overlay="edges",
        blend=True,
        constants=context.constants(base.environment, lit=lit, sky_mips=True),
        depth_format=context.settings.depth_format,
    )
    return replace(
        base,
        kind=NAME,
        pipeline="sphere raycast edges",
        features=("coverage", "blend"),
        state=state,
    )
