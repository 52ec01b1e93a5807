"""The spheres that reflect the sky: one instanced draw (mirrors, rough metals,
diffuse spheres)."""

from __future__ import annotations

from ..types import DrawPlan, PassPlan
from .context import environment_feature, sky_binding, sphere_shape

NAME = "sphere"


def plan(context) -> PassPlan | None:
    """The pass, or None when no sphere reflects the sky."""
    count = len(context.sky_spheres)
    if not count:
        return None
    environment = context.environment
    # An edge pass follows a ray-cast silhouette only (a mesh's is a polygon).
    constants = context.constants(
        environment,
        edged=context.edges and context.raycast,
        lit="spheres" in context.lit,
        sky_mips=True,
    )
    state = context.sphere_state(constants)
    return PassPlan(
        kind=NAME,
        pipeline=context.sphere_pipeline,
        features=features(environment, state),
        instances=count,
        per_frame=context.sphere_per_frame,
        environment=environment,
        shader=context.shader(environment, *context.sphere_files),
        state=state,
        draws=(DrawPlan("sphere", 0, count, sky_binding(environment)),),
        triangles=count * context.sphere_triangles,
    )


def features(environment: str, state) -> tuple:
    """What ``plan`` prints of a sphere pass reflecting the sky."""
    rough = ("rough",) if state.constant("sky_mip_levels") else ()
    diffuse = ("diffuse",) if state.constant("sky_lit") else ()
    sky = environment_feature(environment, state)
    return ("fresnel", sky, "instanced", *sphere_shape(state), *rough, *diffuse)
