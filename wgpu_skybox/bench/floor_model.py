"""The floor of a frame: what it would cost if every pixel were shaded once by its own
shader and nothing else were done.

Each shader's cost a pixel is measured alone, on a frame it fills (timestamps, frames
taken in turn): the sky, the floor, the ray-cast sphere, and a fragment the depth test
rejects (the skybox behind a floor that fills the frame). The seed frame's pixels are
counted by casting its rays in numpy (sphere, floor, sky, and the floor behind the
sphere, which is drawn after it and rejected). The floor is the cleared pass's own time
plus each count times its cost; the seed frame's GPU time is then compared with it.
"""

from __future__ import annotations

import math

import numpy as np

from ..model.scene import SEED_SCENE, CameraRig, Floor, Scene, Sphere
from .timers import interleaved_gpu_ms

MODEL_TIME = 1.0  # the seed frame the model counts and times


def pixel_classes(scene, camera, size) -> dict:
    """How many of the frame's pixel centres see the sphere, the floor (in front of
    anything else), the sky, and the floor behind the sphere."""
    width, height = size
    eye = np.asarray(camera.eye, float)
    forward = np.subtract(camera.target, eye)
    forward /= np.linalg.norm(forward)
    right = np.cross(forward, camera.up)
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    tan = math.tan(math.radians(camera.fov) / 2)
    x = ((np.arange(width) + 0.5) / width * 2 - 1) * tan * width / height
    y = (1 - (np.arange(height) + 0.5) / height * 2) * tan
    d = forward + x[None, :, None] * right + y[:, None, None] * up
    d /= np.linalg.norm(d, axis=-1, keepdims=True)
    sphere_t = np.full((height, width), np.inf)
    for sphere in scene.spheres:
        oc = eye - np.asarray(sphere.center)
        b = d @ oc
        disc = b * b - (oc @ oc - sphere.radius**2)
        t = -b - np.sqrt(np.maximum(disc, 0.0))
        sphere_t = np.where((disc >= 0) & (t > 0) & (t < sphere_t), t, sphere_t)
    floor_t = np.full((height, width), np.inf)
    if scene.floor is not None:
        with np.errstate(divide="ignore", invalid="ignore"):
            t = -eye[1] / d[..., 1]
        point = eye + np.nan_to_num(t, posinf=0.0, neginf=0.0)[..., None] * d
        inside = (np.abs(point[..., 0]) <= scene.floor.half_size) & (
            np.abs(point[..., 2]) <= scene.floor.half_size
        )
        floor_t = np.where((t > 0) & inside, t, np.inf)
    sphere = np.isfinite(sphere_t) & (sphere_t <= floor_t)
    floor = np.isfinite(floor_t) & ~sphere
    return {
        "sphere": int(sphere.sum()),
        "floor": int(floor.sum()),
        "sky": int((~sphere & ~floor).sum()),
        "floor behind the sphere": int((sphere & np.isfinite(floor_t)).sum()),
    }


def _filling_scenes() -> dict:
    """Scenes in which one shader covers every pixel (or none, for the clear)."""
    down = CameraRig(eye=(0.0, 1.0, 0.0), target=(0.0, 0.0, -1e-3))
    big_floor = Floor(half_size=50.0)  # the frustum from 1 unit up: under 2 units across
    return {
        "clear": Scene(camera=down, sky=None, spheres=(), floor=None),
        "sky": Scene(camera=down, spheres=(), floor=None),
        "floor": Scene(camera=down, sky=None, spheres=(), floor=big_floor),
        "floor + rejected sky": Scene(camera=down, spheres=(), floor=big_floor),
        # The eye 1.2 radii from the centre, looking at it through a 30-degree frustum
        # that the sphere (seen 112 degrees wide) fills.
        "sphere": Scene(
            camera=CameraRig(eye=(0.0, 1.05, 1.2), target=(0.0, 1.05, 0.0), fov=30.0),
            sky=None,
            spheres=(Sphere(material="chrome"),),
            floor=None,
        ),
    }


def floor_model(device, size, frames: int) -> dict:
    """The seed frame's GPU time, its floor, their ratio, and what the floor is made of."""
    from ..gpu.offscreen import OffscreenRenderer

    scenes = _filling_scenes()
    seed = SEED_SCENE
    renderers = [OffscreenRenderer(device, scene=s) for s in (seed, *scenes.values())]
    times = interleaved_gpu_ms(renderers, frames, size, time=MODEL_TIME)
    seed_ms, measured = times[0], dict(zip(scenes, times[1:]))
    pixels = size[0] * size[1]
    clear = measured["clear"]
    cost = {
        "sky": (measured["sky"] - clear) / pixels,
        "floor": (measured["floor"] - clear) / pixels,
        "sphere": (measured["sphere"] - clear) / pixels,
        "rejected": (measured["floor + rejected sky"] - measured["floor"]) / pixels,
    }
    counts = pixel_classes(seed, SEED_SCENE.camera.at(MODEL_TIME), size)
    covered = counts["sphere"] + counts["floor"]
    floor_ms = clear + sum(cost[k] * counts[k] for k in ("sky", "floor", "sphere"))
    floor_ms += cost["rejected"] * (covered + counts["floor behind the sphere"])
    return {
        "seed_ms": seed_ms,
        "floor_ms": floor_ms,
        "ratio": seed_ms / floor_ms,
        "clear_ms": clear,
        "ns_per_pixel": {k: 1e6 * v for k, v in cost.items()},
        "pixels": counts,
    }
