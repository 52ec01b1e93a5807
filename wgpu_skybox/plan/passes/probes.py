"""The cube maps of the spheres that reflect the scene: six face renders of the scene's
own passes from each sphere's centre, in which the other such spheres are drawn
reflecting the sky (one bounce)."""

from __future__ import annotations

from ..types import DrawPlan, PassPlan
from .context import sky_binding

NAME = "sphere probe"


def plan(context) -> PassPlan | None:
    """The pass, or None when no sphere reflects the scene."""
    probes = context.probe_spheres
    if not probes:
        return None
    scene, environment = context.scene, context.environment
    # What a probe sees moves only when another sphere's metal changes: the probe sits
    # at its sphere's centre, independent of the camera.
    sees_motion = any(
        other.animated for probe in probes for other in scene.spheres if other is not probe
    )
    # A probe's face views are mirrored (cube_faces.face_basis), which flips the
    # winding: the mesh's hidden half is its back there.
    state = context.sphere_state(context.constants(environment, sky_mips=True), cull="back")
    first = len(context.sky_spheres)
    binding = sky_binding(environment)
    # A probe's face leaves its own sphere out; it sees the floor and the sky.
    rest = (2 if scene.floor is not None else 0) + (12 if scene.sky is not None else 0)
    face = (len(scene.spheres) - 1) * context.sphere_triangles + rest
    seen = "background" if environment == "flat" else "sky"
    return PassPlan(
        kind=NAME,
        pipeline=context.sphere_pipeline,
        features=("cube-render", "6-faces", "floor", "spheres", seen),
        instances=len(probes),
        per_frame=("re-render",) if sees_motion else (),
        environment=environment,
        shader=context.shader(environment, *context.sphere_files),
        state=state,
        draws=tuple(
            DrawPlan("sphere", first + k, 1, binding, "inside probes") for k in range(len(probes))
        ),
        triangles=6 * len(probes) * face,
    )
