"""One module a pass kind: each holds every decision about its pass (its WGSL files,
pipeline state, draws, features and triangles) in one function, ``plan(context)``,
which returns its PassPlan or None when the scene has nothing for it to draw.

``RENDER_PASSES`` is the one table make_plan walks, in drawing order. A new pass is a
module here, its line in the table, and its WGSL (docs/design.md).
"""

from . import (
    floor,
    floor_edges,
    probe_spheres,
    probes,
    skybox,
    sphere_edges,
    spheres,
    srgb_target,
    sun,
    tone_map,
)

RENDER_PASSES = (
    spheres,
    probes,
    probe_spheres,
    floor,
    skybox,
    sun,
    floor_edges,
    sphere_edges,
    tone_map,
    srgb_target,
)
