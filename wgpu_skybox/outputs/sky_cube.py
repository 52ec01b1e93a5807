"""A scene's sky for other renderers: the baked cube in linear light, as three.js and
pygfx take a cube texture.

The cube is made as the renderer makes it (the export's path: outputs/sky_export.py)
and read back. An 8-bit sky's texels are sRGB-encoded display values (the procedural
formula, an image), decoded here to linear light; a float sky (HDR images, the
physical sky) is linear radiance already. Its six layers are put in three.js's
orientation (skies/images.py: the images px, nx, py, ny, pz, nz, layer 0 seen looking
along -X), which is pygfx's too: both sample a cube texture at the world direction with
x negated, since the cube map convention is left-handed and their worlds right-handed.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..model.scene import SEED_SCENE, Scene, check_exposure
from ..runtime.arguments import check_choice, check_instance
from ..skies.colour import srgb_to_linear
from ..skies.images import layers_to_faces

ENCODINGS = ("linear", "srgb")


def sky_cube(
    scene: Scene | None = None,
    size: int | None = None,
    settings=None,
    *,
    exposure: float | str = 1.0,
    with_sun: bool = False,
    encoding: str = "linear",
    device=None,
) -> np.ndarray:
    """The sky of ``scene`` (None: the seed's) as a (6, N, N, 4) float32 cube of linear
    light, alpha 1, in three.js's and pygfx's face order and orientation: what
    ``pygfx.Texture(cube, dim=2, size=(N, N, 6))`` or a three.js ``CubeTexture`` takes.

    ``size``: the face size N (None: the scene's ``sky.face_size``). ``exposure``
    scales the light (a number, or "auto": the frame's own rule, from the sky's light,
    for a renderer without an exposure of its own). ``with_sun``: a physical sky's sun
    disc baked in (else it is left out, as the renderer draws it apart: export_sky).
    ``encoding`` "srgb": the light sRGB-encoded, the curve extended above 1 (HDR light
    survives a decode): pygfx (0.17) reads a background's and an environment map's
    texels as encoded and decodes them itself, whatever the texture's colorspace. A
    three.js CubeTexture of floats takes "linear" (LinearSRGBColorSpace).
    """
    from ..model.settings import resolve_settings, sky_kind
    from ..skies.exposure import auto_exposure
    from .sky_export import _check_with_sun, _read_sky, export_plan

    scene = SEED_SCENE if scene is None else scene
    check_instance(scene, "scene", Scene)
    if not isinstance(with_sun, bool):
        raise TypeError(f"with_sun must be True or False, not {type(with_sun).__name__}")
    exposure = check_exposure(exposure)
    check_choice(encoding, "encoding", ENCODINGS)
    if size is not None:
        scene = scene.with_({"sky.face_size": size})
    plan = export_plan(scene, settings)
    if with_sun:
        _check_with_sun(sky_kind(scene.sky), plan)
        settings = replace(resolve_settings(settings, scene), sun_disc="baked")
        plan = export_plan(scene, settings)
    if exposure == "auto" and not plan.cubemap.irradiance:
        plan = export_plan(scene.with_sky(exposure="auto"), settings)  # builds the light
    layers, _, harmonics = _read_sky(plan, device, "faces")
    if layers.dtype == np.uint8:
        light = srgb_to_linear(layers.astype(np.float64) / 255.0)
    else:
        light = layers.astype(np.float64)
    if exposure == "auto":
        exposure = auto_exposure(harmonics)
    light = light * exposure
    if encoding == "srgb":
        curve = 1.055 * np.maximum(light, 0.0031308) ** (1 / 2.4) - 0.055
        light = np.where(light <= 0.0031308, light * 12.92, curve)
    faces = np.stack(layers_to_faces(light))
    alpha = np.ones((*faces.shape[:3], 1))
    return np.concatenate([faces, alpha], axis=-1).astype(np.float32)
