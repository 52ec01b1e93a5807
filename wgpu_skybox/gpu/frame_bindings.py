"""What one drawing of the scene binds.

The frame's own pass and each probe face draw the same passes with other bindings
(executor.draw_scene).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np


@dataclass
class FrameBindings:
    """What one drawing of the scene binds: its camera, its environment, its probes."""

    frame: object  # the group-0 bind group (camera and scene uniforms)
    environment: object | None  # the group-1 bind group of the sky's cube, if any
    probes: list = field(default_factory=list)
    inside_probe: int | None = None  # the sphere instance whose cube is being rendered
    # How the sphere mesh may be culled: "front" when the eye is outside every sphere
    # (the far sides go), "back" for the same in a probe's mirrored face views,
    # "none" when the eye is inside or on a sphere.
    sphere_cull: str = "none"


def outside_spheres(eye, spheres, skip=None) -> bool:
    """True when ``eye`` lies outside every sphere (``skip``: an index left out)."""
    others = [s for i, s in enumerate(spheres) if i != skip]
    if len(others) <= 8:  # a frame asks this: plain arithmetic beats numpy's overhead
        return all(math.dist(s.center, eye) > s.radius * (1 + 1e-6) for s in others)
    centres = np.array([s.center for s in others])
    radii = np.array([s.radius for s in others])
    # A margin of 1e-6 of the radius: on the surface counts as inside.
    return bool(np.all(np.linalg.norm(centres - eye, axis=1) > radii * (1 + 1e-6)))
