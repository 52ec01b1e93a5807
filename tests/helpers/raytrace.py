"""A small numpy ray tracer of the seed scene, written for the tests from docs/formulas.md.

It shares no camera, geometry or shading code with the package (only ``sky``,
which test_sky.py checks against a scalar transcription of the formula).
"""

from __future__ import annotations

import math

import numpy as np

from wgpu_skybox import sky

CENTER = np.array([0.0, 1.05, 0.0])
RADIUS = 1.0
HALF = 9.0
SKY, SPHERE, FLOOR = 0, 1, 2


def camera_rays(eye, target, fov, width, height, jitter=(0.5, 0.5), view=None):
    """Unit world-space rays through the pixel centres (or jittered sample points).

    ``view`` (a 4x4 view matrix) gives the camera basis where the world up is
    degenerate (looking straight up or down); otherwise it is derived here.
    """
    eye, target = np.asarray(eye, float), np.asarray(target, float)
    forward = (target - eye) / np.linalg.norm(target - eye)
    if view is not None:
        right, up = view[0, :3], view[1, :3]
    else:
        right = np.cross(forward, [0.0, 1.0, 0.0])
        right /= np.linalg.norm(right)
        up = np.cross(right, forward)
    tan_half = math.tan(math.radians(fov) / 2)
    aspect = width / height
    px = ((np.arange(width) + jitter[0]) / width * 2 - 1) * tan_half * aspect
    py = (1 - (np.arange(height) + jitter[1]) / height * 2) * tan_half
    d = (
        px[None, :, None] * right
        + py[:, None, None] * up
        + forward[None, None, :] * np.ones((height, width, 1))
    )
    return d / np.linalg.norm(d, axis=-1, keepdims=True)


def hit_sphere(eye, rays, center=CENTER, radius=RADIUS):
    """Ray parameter of the first hit (inf on a miss) and the closest-approach distance."""
    oc = np.asarray(eye, float) - center
    b = rays @ oc
    c = oc @ oc - radius * radius
    disc = b * b - c
    root = np.sqrt(np.maximum(disc, 0.0))
    near, far = -b - root, -b + root
    # From inside the sphere the first hit is the far root.
    t = np.where(near > 0, near, far)
    t = np.where((disc >= 0) & (t > 0), t, np.inf)
    closest = np.sqrt(np.maximum(oc @ oc - b * b, 0.0))
    return t, closest


def hit_floor(eye, rays, half=HALF):
    """Ray parameter of the y = 0 plane inside |x|, |z| <= half (inf on a miss)."""
    eye = np.asarray(eye, float)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = -eye[1] / rays[..., 1]
        p = eye + rays * t[..., None]
    inside = (t > 0) & (np.abs(p[..., 0]) <= half) & (np.abs(p[..., 2]) <= half)
    return np.where(inside, t, np.inf), p


def clip_near(t, rays, near_plane):
    """``t`` where the hit lies beyond the camera's near plane, else inf (not drawn).

    ``near_plane`` is (view axis, near distance) or None: the near plane clips
    what is closer than ``near`` along the view axis, as the projection does.
    """
    if near_plane is None:
        return t
    forward, near = near_plane
    with np.errstate(invalid="ignore"):
        return np.where(t * (rays @ forward) >= near, t, np.inf)


def reflect(i, n):
    return i - 2.0 * np.sum(i * n, axis=-1, keepdims=True) * n


def shade(eye, rays, material, sun=None, near_plane=None):
    """Colours in [0, 1] (H, W, 3) and what each ray hit (SKY, SPHERE or FLOOR)."""
    sky_of = (lambda d: sky(d)) if sun is None else (lambda d: sky(d, sun=sun))
    eye = np.asarray(eye, float)
    t_sphere = clip_near(hit_sphere(eye, rays)[0], rays, near_plane)
    t_floor = clip_near(hit_floor(eye, rays)[0], rays, near_plane)
    kind = np.full(rays.shape[:-1], SKY)
    kind[t_floor < t_sphere] = FLOOR
    kind[t_sphere <= t_floor] = SPHERE
    kind[np.isinf(np.minimum(t_sphere, t_floor))] = SKY
    colour = sky_of(rays)

    v = -rays
    s = kind == SPHERE
    p = eye + rays[s] * t_sphere[s][:, None]
    n = (p - CENTER) / RADIUS
    c = np.clip(np.sum(n * v[s], axis=-1), 0.0, 1.0)
    env = sky_of(reflect(rays[s], n))
    f0 = np.asarray(material[:3]) * material[3]
    colour[s] = env * (f0 + (1 - f0) * ((1 - c) ** 5)[:, None])

    f = kind == FLOOR
    p = eye + rays[f] * t_floor[f][:, None]
    normal = np.array([0.0, 1.0, 0.0])
    gx = np.floor(0.5 * p[:, 0] + 100)
    gz = np.floor(0.5 * p[:, 2] + 100)
    checker = np.where((gx + gz) % 2 == 0, 0.85, 0.28)
    base = checker[:, None] * np.array([0.72, 0.74, 0.80])
    env = sky_of(reflect(rays[f], normal))
    w = 0.4 * (1 - np.clip(v[f][:, 1], 0.0, 1.0)) ** 4
    colour[f] = base + (env - base) * w[:, None]
    return colour, kind


def near_plane_of(eye, target, near):
    """(view axis, near) for ``clip_near``; None when ``near`` is None."""
    if near is None:
        return None
    forward = np.subtract(target, eye).astype(float)
    return forward / np.linalg.norm(forward), near


def trace(eye, target, fov, width, height, material, samples=1, sun=None, near=None):
    """The scene traced at ``samples`` x ``samples`` points per pixel, averaged.

    ``near`` clips hits closer than it along the view axis, as the renderer's near
    plane does (which matters only where the camera nearly touches the floor).
    """
    near_plane = near_plane_of(eye, target, near)
    total = np.zeros((height, width, 3))
    kind = None
    for i in range(samples):
        for j in range(samples):
            jitter = ((i + 0.5) / samples, (j + 0.5) / samples)
            rays = camera_rays(eye, target, fov, width, height, jitter)
            colour, k = shade(eye, rays, material, sun, near_plane)
            total += colour
            kind = k if kind is None else kind
    return total / samples**2, kind


# -- scenes: several spheres, floors and skies, probes -----------------------------


def first_hits(scene, eye, rays, skip=None, near_plane=None):
    """(ray parameter, what was hit) per ray: a sphere's index, len(spheres) for the
    floor, -1 for nothing."""
    nearest = np.full(len(rays), np.inf)
    hit_index = np.full(len(rays), -1)
    for i, s in enumerate(scene.spheres):
        if i == skip:
            continue
        t = clip_near(hit_sphere(eye, rays, np.array(s.center), s.radius)[0], rays, near_plane)
        closer = t < nearest
        nearest[closer], hit_index[closer] = t[closer], i
    if scene.floor is not None:
        t_floor = clip_near(hit_floor(eye, rays, scene.floor.half_size)[0], rays, near_plane)
        floor = t_floor < nearest
        nearest[floor], hit_index[floor] = t_floor[floor], len(scene.spheres)
    return nearest, hit_index


def scene_labels(scene, eye, rays, skip=None, near_plane=None) -> np.ndarray:
    """An integer per ray that changes wherever the traced colour may jump.

    What the ray hits (a sphere, a floor cell of one parity, the sky or the sun's
    disc), and on mirrors what the reflected ray hits in the same terms. Pixel tests
    leave the neighbourhood of every change out: at one sample a pixel such edges
    alias, which the accuracy study measures.
    """
    eye = np.asarray(eye, float)
    shape = rays.shape[:-1]
    rays = rays.reshape(-1, 3)
    nearest, hit_index = first_hits(scene, eye, rays, skip, near_plane)
    labels = np.where(hit_index < 0, -1, hit_index * 10).astype(np.int64)

    def disc(directions):
        if scene.sky is None:
            return np.zeros(len(directions), bool)
        return directions @ np.array(scene.sky.sun) > 0.998 * np.linalg.norm(directions, axis=-1)

    labels[(hit_index < 0) & disc(rays)] = -2
    for i, s in enumerate(scene.spheres):
        m = hit_index == i
        if not m.any():
            continue
        center = np.array(s.center)
        p = eye + rays[m] * nearest[m][:, None]
        r = reflect(rays[m], (p - center) / s.radius)
        if s.reflects == "scene" and skip is None:
            labels[m] = 10 * i + 1000 * (scene_labels(scene, center, r, skip=i) + 3)
        else:
            labels[m] = 10 * i + disc(r)
    f = hit_index == len(scene.spheres)
    if f.any():
        p = eye + rays[f] * nearest[f][:, None]
        cell = np.floor(p[:, [0, 2]] / scene.floor.cell_size + 100)
        parity = (cell[:, 0] + cell[:, 1]) % 2
        flipped = rays[f] * np.array([1.0, -1.0, 1.0])
        labels[f] = 10 * len(scene.spheres) + 1 + parity + 2 * disc(flipped)
    return labels.reshape(shape)


def seed_labels(eye, target, fov, width, height, near=None) -> np.ndarray:
    """``scene_labels`` of the seed's scene seen from a camera (``near`` as in trace)."""
    from wgpu_skybox.model.scene import SEED_SCENE

    rays = camera_rays(eye, target, fov, width, height)
    return scene_labels(SEED_SCENE, eye, rays, near_plane=near_plane_of(eye, target, near))


def trace_scene(scene, eye, rays, time=0.0, skip=None):
    """Colours in [0, 1] for rays from ``eye`` through a wgpu_skybox Scene.

    A sphere with reflects = "scene" shows what a ray from its centre along the
    reflected direction meets (its probe), with the other spheres reflecting the
    sky there: one bounce, as the renderer defines it. ``skip`` leaves a sphere out.
    """
    from wgpu_skybox.model.materials import material_at

    eye = np.asarray(eye, float)
    shape = rays.shape[:-1]
    rays = rays.reshape(-1, 3)
    if scene.sky is not None:
        colour = sky(rays, sun=np.array(scene.sky.sun))
    else:
        colour = np.broadcast_to(np.array(scene.background), rays.shape).copy()
    nearest, hit_index = first_hits(scene, eye, rays, skip)

    def environment(directions):
        if scene.sky is not None:
            return sky(directions, sun=np.array(scene.sky.sun))
        return np.broadcast_to(np.array(scene.background), directions.shape)

    for i, s in enumerate(scene.spheres):
        m = hit_index == i
        if not m.any():
            continue
        center = np.array(s.center)
        p = eye + rays[m] * nearest[m][:, None]
        n = (p - center) / s.radius
        v = -rays[m]
        c = np.clip(np.sum(n * v, axis=-1), 0.0, 1.0)
        r = reflect(rays[m], n)
        if s.reflects == "scene" and skip is None:
            env, _ = trace_scene(scene, center, r, time, skip=i)
        else:
            env = environment(r)
        material = material_at(s.material, time)
        f0 = material[:3] * material[3]
        colour[m] = env * (f0 + (1 - f0) * ((1 - c) ** 5)[:, None])
    f = hit_index == len(scene.spheres)
    if f.any():
        fl = scene.floor
        p = eye + rays[f] * nearest[f][:, None]
        cell = np.floor(p[:, [0, 2]] / fl.cell_size + 100)
        light = (cell[:, 0] + cell[:, 1]) % 2 == 0
        base = np.where(light, fl.light, fl.dark)[:, None] * np.array(fl.tint)
        v = eye - p
        v /= np.linalg.norm(v, axis=-1, keepdims=True)
        w = fl.reflection * (1 - np.clip(v[:, 1], 0.0, 1.0)) ** 4
        env = environment(reflect(-v, np.array([0.0, 1.0, 0.0])))
        colour[f] = base + (env - base) * w[:, None]
    return colour.reshape(*shape, 3), hit_index.reshape(shape)
