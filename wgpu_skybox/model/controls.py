"""What a user does to the scene, in one place for the window and the page: the orbit
control (drag and wheel), its constants and the key map.

Pure Python: ``wgpu-skybox web`` writes the constants and the key map into the page's
scene.json, and the page's own small orbit control (web/page/maths.js) is held to this one
by tests/web/test_page_mirrors.py.
"""

from __future__ import annotations

import math

import numpy as np

from .camera import Camera
from .scene import CameraRig

DRAG_RADIANS_PER_PIXEL = 0.01
WHEEL_ZOOM_PER_NOTCH = 1.1
WHEEL_UNITS_PER_NOTCH = 100.0  # one notch as rendercanvas and browsers report it
ZOOM_RANGE = (0.2, 5.0)  # of the scene's orbit distance
# Short of the poles, as three.js's OrbitControls: the view never turns upside down.
MAX_ELEVATION = math.radians(89.0)

# key -> action, for the window and the page alike (the window adds F12 and Esc).
KEYS = {
    "1": "metal chrome",
    "2": "metal gold",
    "3": "metal copper",
    "4": "metal steel",
    "c": "metal cycle",
    " ": "pause",
    "r": "reset camera",
    "h": "hide status",
    ",": "sun down",  # the atmosphere's sun, by SUN_STEP degrees
    ".": "sun up",
}
SUN_STEP = 1.0  # degrees of elevation a key press


def constants() -> dict:
    """The controls' constants and key map, as scene.json gives them to the page."""
    return {
        "drag_radians_per_pixel": DRAG_RADIANS_PER_PIXEL,
        "wheel_zoom_per_notch": WHEEL_ZOOM_PER_NOTCH,
        "wheel_units_per_notch": WHEEL_UNITS_PER_NOTCH,
        "max_elevation": MAX_ELEVATION,
        "zoom_range": list(ZOOM_RANGE),
        "keys": dict(KEYS),
        "sun_step": SUN_STEP,
    }


def stepped_elevation(elevation: float, action: str) -> float:
    """The sun's elevation after a "sun up" or "sun down" key, within -90..90."""
    step = SUN_STEP if action == "sun up" else -SUN_STEP
    return min(90.0, max(-90.0, elevation + step))


class OrbitControl:
    """The camera: the scene's (scripted) camera until the user drags, then a free orbit."""

    def __init__(self, rig: CameraRig | None = None):
        self.rig = rig or CameraRig()
        self.reset()

    def reset(self) -> None:
        """Back to the scripted orbit at its normal distance."""
        self.manual = False
        self.azimuth = self.elevation = self.radius = 0.0
        self.zoom = 1.0
        self.fixed = None  # a camera set from code (look_from), in the script's place

    def look_from(self, camera: Camera) -> None:
        """Look from ``camera`` until reset: a drag then orbits its target."""
        self.reset()
        self.fixed = camera

    def camera(self, time: float) -> Camera:
        """The camera at ``time``, with the user's orbit and zoom applied."""
        scripted = self.fixed or self.rig.at(time)
        if not self.manual and self.zoom == 1.0:
            return scripted  # the scene's own camera, as the snapshot has it
        target = np.array(scripted.target)
        if self.manual:
            offset = self.radius * np.array(
                [
                    math.cos(self.elevation) * math.cos(self.azimuth),
                    math.sin(self.elevation),
                    math.cos(self.elevation) * math.sin(self.azimuth),
                ]
            )
        else:
            offset = np.subtract(scripted.eye, target)
        return Camera(
            eye=tuple(target + offset * self.zoom),
            target=tuple(target),
            fov=scripted.fov,
            near=scripted.near,
            far=scripted.far,
        )

    def drag(self, dx: float, dy: float, current: Camera) -> None:
        """Orbit by a pointer movement of (dx, dy) pixels, taking over from the script."""
        if not self.manual:
            offset = np.subtract(current.eye, current.target)
            distance = np.linalg.norm(offset)
            self.azimuth = math.atan2(offset[2], offset[0])
            self.elevation = math.asin(offset[1] / distance)
            self.radius = distance / self.zoom  # take over where the script left off
            self.manual = True
        self.azimuth += dx * DRAG_RADIANS_PER_PIXEL
        self.elevation = min(
            MAX_ELEVATION, max(-MAX_ELEVATION, self.elevation + dy * DRAG_RADIANS_PER_PIXEL)
        )

    def wheel(self, dy: float) -> None:
        """Zoom in (dy < 0, scrolling up) or out, within 0.2x .. 5x of the orbit distance.

        rendercanvas reports dy > 0 for scrolling down, towards the user.
        """
        low, high = ZOOM_RANGE
        notches = dy / WHEEL_UNITS_PER_NOTCH
        self.zoom = min(high, max(low, self.zoom * WHEEL_ZOOM_PER_NOTCH**notches))
