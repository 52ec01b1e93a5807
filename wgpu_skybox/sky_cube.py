"""The sky's cube map on the GPU, from wherever it comes: given texels, the cache, or a bake."""

from __future__ import annotations

import time

import numpy as np

from .bake import bake_faces
from .cube_texture import upload_cube
from .gpu_bake import GPUBaker
from .sky_cache import load_faces, store_faces


def create_sky_cube(device, cube, faces=None, use_cache: bool = True):
    """The cube map a CubemapPlan describes; returns (texture, view, source, seconds).

    ``faces`` (already checked against the plan) are uploaded as they are; otherwise
    a CPU bake comes from the cache when it holds it, and is stored there once the
    GPU has taken it; ``source`` is "given", "cache", "gpu" or "cpu".
    """
    start = time.perf_counter()
    if faces is None and cube.layout != "procedural":
        texture, view = load_image_sky(device, cube)
        return texture, view, "images", time.perf_counter() - start
    source = "given"
    if faces is None and use_cache and cube.bake == "cpu":
        faces = load_faces(cube)
        source = "cache"
    if faces is not None:
        texture, view = upload_cube(device, faces)
    elif cube.bake == "gpu":
        baker = GPUBaker(device, cube.format, cube.quantize, cube.sun_edge)
        texture, view = baker.bake(cube.size, cube.sun)
        source = "gpu"
    else:
        texels = bake_faces(cube.size, cube.sun, cube.quantize, cube.format, cube.sun_edge)
        texture, view = upload_cube(device, texels)
        if use_cache:  # only once the GPU has taken it: never cache what cannot load
            store_faces(cube, texels)
        source = "cpu"
    return texture, view, source, time.perf_counter() - start


def load_image_sky(device, cube):
    """The cube map of an image sky: faces and crosses read here, panoramas converted
    on the GPU; 8-bit, or float16 for HDR images; returns (texture, view)."""
    from . import sky_images
    from .gpu_bake import PanoramaConverter

    if cube.layout == "equirect":
        panorama = sky_images.read_image(cube.sources[0])
        return PanoramaConverter(device, cube.format).convert(panorama, cube.size)
    if cube.layout == "faces":
        sky_images.check_faces(cube.sources)
        faces = [sky_images.read_image(path) for path in cube.sources]
    else:
        faces = sky_images.cross_to_faces(sky_images.read_image(cube.sources[0]), cube.layout)
    layers = sky_images.faces_to_layers(faces)
    if cube.format == "rgba16float":
        texels = np.ones((*layers.shape[:3], 4), np.float16)
    else:
        texels = np.full((*layers.shape[:3], 4), 255, np.uint8)
    texels[..., :3] = layers
    return upload_cube(device, texels)
