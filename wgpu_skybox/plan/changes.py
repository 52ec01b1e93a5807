"""What a change of state runs again: the plan a renderer holds against the plan made
from the changed model.

A change is a new plan. A renderer takes it in place when the two differ only in the
data the sky's steps read (a uniform's words: the atmosphere's sun): the steps that read
a changed resource run again, and those that read what they rewrite; nothing is rebuilt.
Any other difference needs a new renderer.
"""

from __future__ import annotations

from dataclasses import replace


def _sun_of(plan):
    """The parts of a plan that say where the sun is, beside its sky's build."""
    cube = plan.cubemap
    model = cube.atmosphere.model if cube is not None and cube.atmosphere is not None else None
    return (model, cube.sun if cube is not None else None, plan.frame_constants.sun)


def _without_sun(plan, like):
    """``plan`` with the sun (and so the build's data) of ``like``."""
    model, sun, frame_sun = _sun_of(like)
    cube = plan.cubemap
    if cube is not None:
        atmosphere = cube.atmosphere
        if atmosphere is not None and model is not None:  # its sun's angles, nothing else
            angles = {"sun_elevation": model.sun_elevation, "sun_azimuth": model.sun_azimuth}
            atmosphere = replace(atmosphere, model=replace(atmosphere.model, **angles))
        cube = replace(cube, sun=sun, atmosphere=atmosphere, build=like.cubemap.build)
    constants = replace(plan.frame_constants, sun=frame_sun)
    return replace(plan, cubemap=cube, frame_constants=constants, camera=like.camera)


def steps_to_run_again(old_build, new_build) -> tuple:
    """The names of the steps of ``new_build`` that read a resource whose data differs
    from ``old_build``'s, or what such a step writes, in order. Raises ValueError when
    the two differ in more than their resources' data."""
    same_steps = old_build.steps == new_build.steps
    names = [r.name for r in old_build.resources] == [r.name for r in new_build.resources]
    if not (same_steps and names):
        raise ValueError("the sky's steps changed: make a new renderer")
    pairs = zip(old_build.resources, new_build.resources)
    return steps_reading(new_build.steps, [new.name for old, new in pairs if old != new])


def steps_reading(steps, changed) -> tuple:
    """The names of the ``steps`` that read a resource of ``changed``, or what such a
    step writes, in order, but for those planned to run once (a LUT reads the
    atmosphere's parameters, and not their sun); the page does the same (packing.js
    ``stepsReading``)."""
    changed, again = set(changed), []
    for step in steps:
        if step.again != "once" and changed.intersection(step.reads):
            again.append(step.name)
            changed.update(step.writes)
    return tuple(again)


def passes_to_run_again(old, new) -> tuple:
    """The names of the steps ``new`` runs again over what ``old`` built, in order
    (empty: nothing to compute again). Raises ValueError when the plans differ in more
    than the sun: that change needs a new renderer."""
    if _without_sun(new, old) != old:
        raise ValueError(
            "only the atmosphere's sun can change in a renderer: make a new renderer "
            "for another scene or other settings"
        )
    if old.cubemap is None:
        return ()
    return steps_to_run_again(old.cubemap.build, new.cubemap.build)
