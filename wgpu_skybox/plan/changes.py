"""What a change of state runs again: two plans compared, the old one a renderer holds
and the one made from the changed model.

A change is a new plan. A renderer takes it in place when the plans differ only in the
atmosphere's sun: then the compute passes that read the sun (ComputePassPlan.sun) run
again and nothing else is rebuilt; any other difference needs a new renderer.
"""

from __future__ import annotations

from dataclasses import replace


def _sun_of(plan):
    """The parts of a plan that say where the sun is."""
    cube = plan.cubemap
    model = cube.atmosphere.model if cube is not None and cube.atmosphere is not None else None
    return (model, cube.sun if cube is not None else None, plan.frame_constants.sun)


def _without_sun(plan, like):
    """``plan`` with the sun of ``like``: what is left when only the sun differs."""
    model, sun, frame_sun = _sun_of(like)
    cube = plan.cubemap
    if cube is not None:
        atmosphere = cube.atmosphere
        if atmosphere is not None and model is not None:  # its sun's angles, nothing else
            angles = {"sun_elevation": model.sun_elevation, "sun_azimuth": model.sun_azimuth}
            atmosphere = replace(atmosphere, model=replace(atmosphere.model, **angles))
        cube = replace(cube, sun=sun, atmosphere=atmosphere)
    constants = replace(plan.frame_constants, sun=frame_sun)
    return replace(plan, cubemap=cube, frame_constants=constants, camera=like.camera)


def passes_to_run_again(old, new) -> tuple:
    """The names of the compute passes ``new`` runs again over what ``old`` built, in
    order (empty: nothing to compute again). Raises ValueError when the plans differ in
    more than the sun: that change needs a new renderer."""
    if _without_sun(new, old) != old:
        raise ValueError(
            "only the atmosphere's sun can change in a renderer: make a new renderer "
            "for another scene or other settings"
        )
    if _sun_of(new)[0] == _sun_of(old)[0]:
        return ()
    return tuple(p.name for p in new.cubemap.atmosphere.passes if p.sun)
