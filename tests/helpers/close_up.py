"""A scene held against its own converged self, and what the eye counts up close.

A frame is compared with the renderer's own render at 4 times its width and height,
box-downsampled: what is left is aliasing and noise, not a difference of models. The
counts here are those of issue 29: the error over a region (a sphere, the far floor),
sparkles on a silhouette, isolated bright pixels, and bands in a smooth gradient.

Brightness is luma (Rec. 709 weights on the 8-bit encoded values): a sparkle or a bright
dot is what the eye sees as brighter, and on gold or a tinted sky one channel alone
would count a change of hue as one of brightness. Geometry (which pixels a sphere or the
floor covers) comes from the library's own camera (model/camera.py) and the scene's
spheres and floor, cast through the pixel centres, so a mask does not depend on the
colours a render happens to have.
"""

from __future__ import annotations

import math

import numpy as np

import wgpu_skybox as ws
from wgpu_skybox.model.scene import Scene

SCALE = 4  # the converged self: 4 x 4 samples a pixel
LUMA = np.array([0.2126, 0.7152, 0.0722])


def _render(scene: Scene, settings, size, camera=None, time: float = 0.0) -> np.ndarray:
    return ws.render(time, size, camera, scene=scene, settings=settings)


def _light(encoded):
    """sRGB-encoded values in [0, 1] as light (IEC 61966-2-1)."""
    return np.where(encoded <= 0.04045, encoded / 12.92, ((encoded + 0.055) / 1.055) ** 2.4)


def _encoded(light):
    light = np.clip(light, 0.0, 1.0)
    return np.where(light <= 0.0031308, light * 12.92, 1.055 * light ** (1 / 2.4) - 0.055)


def box_downsample(image: np.ndarray, factor: int, linear: bool = False) -> np.ndarray:
    """An HxWxC uint8 image averaged over factor x factor blocks, rounded half up
    (the renderer's own rounding for ``supersample``, gpu/offscreen.downsample).
    ``linear``: the colours are sRGB-encoded light (a scene of color = "srgb"), and a
    pixel's mean is the mean of its light, encoded again to the nearest code."""
    h, w, c = image.shape[0] // factor, image.shape[1] // factor, image.shape[2]
    n = factor * factor
    if linear:
        light = _light(image[..., :3] / 255.0).reshape(h, factor, w, factor, 3).mean(axis=(1, 3))
        rgb = np.floor(255.0 * _encoded(light) + 0.5)
        rest = box_downsample(image[..., 3:], factor) if c > 3 else np.zeros((h, w, 0))
        return np.concatenate([rgb, rest], axis=-1).astype(np.uint8)
    blocks = image.reshape(h, factor, w, factor, c).astype(np.uint32).sum(axis=(1, 3))
    return ((blocks + n // 2) // n).astype(np.uint8)


def against_own_4x(scene: Scene, settings=None, size=(640, 480), camera=None, time=0.0):
    """(frame, its 4x self): the scene rendered at ``size`` and at 4 times its width
    and height, box-downsampled to ``size``.

    The 4x self is rendered at the larger size with the same settings and the box
    average is taken here, not through ``supersample=4``: the two give the same pixels
    (the supersampled path renders that larger frame and averages it the same way),
    but this one needs no copy of the settings to change, so ``settings=None`` (the
    library's default for the scene, whatever it is) is held against itself. Under
    color = "srgb" a pixel's mean is that of its light (a thin bright line averaged as
    encoded values comes out darker than the light it sends).
    """
    width, height = size
    frame = _render(scene, settings, (width, height), camera, time)
    big = _render(scene, settings, (SCALE * width, SCALE * height), camera, time)
    return frame, box_downsample(big, SCALE, scene.output_color == "srgb")


def region_errors(a: np.ndarray, b: np.ndarray, mask: np.ndarray) -> dict:
    """Mean, 99th percentile and max of |a - b| in 8-bit levels over ``mask``.

    Each of R, G and B of every masked pixel is one value (as bench accuracy's
    image_error counts them): the mean is how far the region is off as a whole, the
    p99 and max how bright its worst dots and broken lines are.
    """
    mask = np.asarray(mask, bool)
    if not mask.any():
        raise ValueError("the mask covers no pixel")
    diff = np.abs(a[..., :3].astype(np.float64) - b[..., :3].astype(np.float64))[mask]
    return {
        "mean": float(diff.mean()),
        "p99": float(np.percentile(diff, 99)),
        "max": float(diff.max()),
        "pixels": int(mask.sum()),
    }


def _camera_of(scene: Scene, camera=None, time: float = 0.0):
    return scene.camera.at(time) if camera is None else camera


def pixel_rays(camera, size) -> np.ndarray:
    """HxWx3 unit world directions through the pixel centres, row 0 at the top, from
    the camera's own view matrix and vertical field of view."""
    width, height = size
    tan_half = math.tan(math.radians(camera.fov) / 2.0)
    x = ((np.arange(width) + 0.5) / width * 2.0 - 1.0) * tan_half * width / height
    y = (1.0 - (np.arange(height) + 0.5) / height * 2.0) * tan_half
    view = np.stack(np.broadcast_arrays(x[None, :], y[:, None], -1.0), axis=-1)
    rotation = camera.view()[:3, :3]  # rows: right, up, back
    rays = view @ rotation
    return rays / np.linalg.norm(rays, axis=-1, keepdims=True)


def first_hits(scene: Scene, size, camera=None, time: float = 0.0):
    """(what each pixel centre's ray hits first, at what distance): a sphere's index,
    len(scene.spheres) for the floor, -1 for the sky."""
    camera = _camera_of(scene, camera, time)
    rays = pixel_rays(camera, size)
    eye = np.asarray(camera.eye, float)
    nearest = np.full(rays.shape[:2], np.inf)
    hit = np.full(rays.shape[:2], -1)
    for index, sphere in enumerate(scene.spheres):
        oc = eye - np.asarray(sphere.center, float)
        b = rays @ oc
        disc = b * b - (oc @ oc - sphere.radius**2)
        root = np.sqrt(np.maximum(disc, 0.0))
        t = np.where(-b - root > 0, -b - root, -b + root)
        t = np.where((disc >= 0) & (t > 0), t, np.inf)
        closer = t < nearest
        nearest[closer], hit[closer] = t[closer], index
    if scene.floor is not None and eye[1] != 0.0:
        with np.errstate(divide="ignore", invalid="ignore"):
            t = -eye[1] / rays[..., 1]
        p = eye + rays * np.where(np.isfinite(t), t, 0.0)[..., None]
        half = scene.floor.half_size
        inside = (t > 0) & (np.abs(p[..., 0]) <= half) & (np.abs(p[..., 2]) <= half)
        closer = inside & (t < nearest)
        nearest[closer], hit[closer] = t[closer], len(scene.spheres)
    return hit, nearest


def sphere_mask(scene: Scene, size=(640, 480), index: int = 0, camera=None, time=0.0):
    """The pixels whose centre sees sphere ``index`` (nearer than any other sphere and
    the floor): the sphere as the eye sees it in the frame."""
    if not 0 <= index < len(scene.spheres):
        raise ValueError(f"index must be a sphere of the scene (0..{len(scene.spheres) - 1})")
    return first_hits(scene, size, camera, time)[0] == index


def floor_mask(scene: Scene, size=(640, 480), camera=None, time=0.0, beyond: float = 0.0):
    """The pixels whose centre sees the floor, at a distance from the eye over
    ``beyond`` (the far floor, where a cell spans a few pixels and a checker aliases)."""
    hit, distance = first_hits(scene, size, camera, time)
    return (hit == len(scene.spheres)) & (distance > beyond)


def _neighbours_outside(mask: np.ndarray) -> np.ndarray:
    """Mask pixels with one of their 4 neighbours outside the mask (or the frame)."""
    padded = np.pad(mask, 1, constant_values=False)
    inner = padded[:-2, 1:-1] & padded[2:, 1:-1] & padded[1:-1, :-2] & padded[1:-1, 2:]
    return mask & ~inner


def silhouette_pixels(mask: np.ndarray, width: int = 2, against=None) -> np.ndarray:
    """The ring along the inside of ``mask``'s boundary, ``width`` pixels wide: where
    a rim is drawn and where a silhouette sparkles or breaks into steps.

    ``against`` (a mask) keeps only the ring's part that borders it, within ``width``
    pixels (the floor's border against the sky, not against the spheres in front).
    """
    mask = np.asarray(mask, bool)
    ring = np.zeros_like(mask)
    left = mask.copy()
    for _ in range(width):
        edge = _neighbours_outside(left)
        ring |= edge
        left &= ~edge
    if against is not None:
        near = np.asarray(against, bool).copy()
        for _ in range(width):
            grown = near.copy()
            grown[1:] |= near[:-1]
            grown[:-1] |= near[1:]
            grown[:, 1:] |= near[:, :-1]
            grown[:, :-1] |= near[:, 1:]
            near = grown
        ring &= near
    return ring


def luma(frame: np.ndarray) -> np.ndarray:
    """HxW brightness in 8-bit levels: Rec. 709 luma of the encoded R, G, B."""
    return frame[..., :3].astype(np.float64) @ LUMA


def sparkles(frame: np.ndarray, ring: np.ndarray, threshold: float = 64) -> np.ndarray:
    """The pixels of ``ring`` brighter (in luma) than both their neighbours along x,
    or than both along y, by more than ``threshold`` levels: the single bright dots a
    rim breaks into, which twinkle as the sphere or the camera moves. A rim drawn as an
    even line is brighter than the pixels across it only where it is one pixel thin
    and the pixels along it are as bright, so those count too: against the 4x self it
    is the surplus that matters. Returns a mask (``.sum()`` is the count)."""
    y = np.pad(luma(frame), 1, mode="edge")
    centre = y[1:-1, 1:-1]
    along_x = (centre - y[1:-1, :-2] > threshold) & (centre - y[1:-1, 2:] > threshold)
    along_y = (centre - y[:-2, 1:-1] > threshold) & (centre - y[2:, 1:-1] > threshold)
    return np.asarray(ring, bool) & (along_x | along_y)


def isolated_bright(frame: np.ndarray, mask: np.ndarray, threshold: float = 64) -> np.ndarray:
    """The pixels of ``mask`` brighter (in luma) than all 8 neighbours by more than
    ``threshold`` levels: the dots a mirror's lines break into when the reflection is
    read one sample a pixel. Returns a mask (``.sum()`` is the count)."""
    y = np.pad(luma(frame), 1, mode="edge")
    h, w = frame.shape[:2]
    centre = y[1:-1, 1:-1]
    isolated = np.asarray(mask, bool).copy()
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            if dy or dx:
                isolated &= centre - y[1 + dy : 1 + dy + h, 1 + dx : 1 + dx + w] > threshold
    return isolated


def longest_equal_run(frame: np.ndarray, columns=None, rows=None) -> int:
    """The longest run of vertically adjacent pixels with R, G and B all equal, down
    any of ``columns`` (all when None) within ``rows`` (a slice; all when None): a band
    of a smooth gradient, whose edges the eye sees as contours. A frame whose gradient
    is dithered has short runs even where it changes by less than a level a row."""
    rgb = frame[..., :3]
    if rows is not None:
        rgb = rgb[rows]
    if columns is not None:
        rgb = rgb[:, np.asarray(columns, dtype=np.intp)]
    if rgb.shape[0] == 0 or rgb.shape[1] == 0:
        raise ValueError("the rows and columns select no pixel")
    same = np.all(rgb[1:] == rgb[:-1], axis=-1)  # (rows - 1) x columns
    longest, run = 1, np.ones(same.shape[1], int)
    for step in same:
        run = np.where(step, run + 1, 1)
        longest = max(longest, int(run.max()))
    return longest


# -- the scenes issue 29 measures --------------------------------------------------

SIZE = (640, 480)
SPHERE_SCENES = ("compass", "sunrise", "sunset")
FAR_FLOOR = 10.0  # scene units from the eye: where compass.toml's cells span a few pixels
GOLD = {"sun 60": 1, "sunset": 1}  # the rough gold sphere's index in each
GLOW_SCENE = "sunrise"
GLOW_FOV = 5.0
GLOW_OFFSET = 3.0  # degrees above the sun: its glow fills the frame, its disc just below
# 40 vertical lines through the glow, 16 pixels apart: a band is as long on any of them,
# while a dithered run's longest grows with the pixels looked at (a white dither's
# longest of 640 x 480 is a few pixels longer than of 40 lines).
GLOW_COLUMNS = range(8, 640, 16)


def load(name: str) -> Scene:
    """docs/scenes/NAME.toml."""
    from helpers import REPO

    return ws.load_scene(REPO / "docs" / "scenes" / f"{name}.toml")


def sun_at_60() -> Scene:
    """sunrise.toml with its sun 60 degrees up (the physical sky's bright, high sun)."""
    from dataclasses import replace

    scene = load("sunrise")
    atmosphere = replace(scene.sky.atmosphere, sun_elevation=60.0)
    return replace(scene, sky=replace(scene.sky, atmosphere=atmosphere, sun=None))


def prefilter(scene: Scene, samples: int):
    """The settings ``scene`` is drawn with by default, its rough metals' mips
    prefiltered with ``samples`` samples: only the prefilter differs."""
    from dataclasses import replace

    from wgpu_skybox.model.settings import resolve_settings

    return replace(resolve_settings(None, scene), prefilter_samples=samples)


def glow_camera():
    """A 5 degree camera at sunrise.toml's eye, aimed 3 degrees above its sun (2 degrees
    up): the frame (2.5 degrees either side of its centre vertically) holds the sun's
    glow alone, the disc half a degree below it, the horizon further down."""
    from wgpu_skybox.model.atmosphere import sun_direction

    scene = load(GLOW_SCENE)
    atmosphere = scene.sky.atmosphere
    direction = sun_direction(atmosphere.sun_elevation + GLOW_OFFSET, atmosphere.sun_azimuth)
    eye = scene.camera.at(0.0).eye
    target = tuple(e + d for e, d in zip(eye, direction))
    return ws.Camera(eye=eye, target=target, fov=GLOW_FOV)
