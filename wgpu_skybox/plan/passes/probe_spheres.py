"""The spheres that reflect the scene, each drawn with its own probe's cube bound."""

from __future__ import annotations

from ..types import DrawPlan, PassPlan
from .context import sphere_shape

NAME = "sphere scene-reflection"


def plan(context) -> PassPlan | None:
    """The pass, or None when no sphere reflects the scene."""
    probes = context.probe_spheres
    if not probes:
        return None
    # A probe's own cube holds linear light already: nothing to decode.
    state = context.sphere_state(context.constants("cube", own=True))
    first = len(context.sky_spheres)
    # A probe sphere is never diffuse: the files after the sphere's irradiance.
    files = ("irradiance_none", *context.sphere_files[1:])
    return PassPlan(
        kind=NAME,
        pipeline=f"{context.sphere_pipeline} (probe)",
        features=("fresnel", "env-probe", *sphere_shape(state)),
        instances=len(probes),
        per_frame=context.sphere_per_frame,
        environment="cube",
        shader=context.shader("cube", *files, own=True),
        state=state,
        draws=tuple(
            DrawPlan("sphere", first + k, 1, f"probe {k}", "outside probes")
            for k in range(len(probes))
        ),
        triangles=len(probes) * context.sphere_triangles,
    )
