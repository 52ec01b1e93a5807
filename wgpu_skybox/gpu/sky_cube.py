"""The sky's cube map on the GPU, built by its plan's steps (plan/compute.py) from
wherever its texels come: given, the cache, the CPU's bake, image files, or the GPU."""

from __future__ import annotations

import time
from dataclasses import replace

from ..plan.compute import sky_build
from ..skies.bake import bake_faces
from ..skies.cache import load_faces, store_faces
from ..skies.images import image_texels
from .compute import SkyBuilder
from .cube_texture import cube_view


class SkyCube:
    """The cube a CubemapPlan describes, its mips and irradiance included, kept with its
    builder: a new plan of the same steps (a moved sun) runs only what changed, into
    the same textures, so every bind group of them stays valid.

    ``faces``: texels (already checked against the plan) uploaded instead of the
    plan's own level 0. ``harmonics``: the renderer's buffer for the irradiance.
    ``source`` says where level 0 came from: "given", "cache", "cpu", "gpu", "images"
    or "atmosphere"; ``seconds`` how long the build took.
    """

    def __init__(self, device, cube, faces=None, use_cache: bool = True, harmonics=None):
        start = time.perf_counter()
        build = cube.build
        if faces is not None:  # the given texels are level 0: no step makes it
            build = sky_build(replace(cube, layout="faces", bake="cpu", atmosphere=None))
        given = {} if harmonics is None else {"irradiance": harmonics}
        self.builder = SkyBuilder(device, build, given)
        texels, self.source = _host_texels(cube, faces, use_cache)
        self.builder.run(texels=texels)
        if self.source == "cpu" and use_cache:  # only once the GPU has taken it
            store_faces(cube, texels["sky texels"])
        self.texture = self.builder.texture()
        self.view = cube_view(self.texture, "sky cube texture cube view")
        self.seconds = time.perf_counter() - start

    def run_again(self, cube, steps: tuple) -> None:
        """Run the named steps of ``cube``'s build, a CubemapPlan whose steps are this
        one's (plan/changes.py), with its resources' data."""
        self.builder.take(cube.build)
        self.builder.run(steps)


def create_sky_cube(device, cube, faces=None, use_cache: bool = True, harmonics=None):
    """The cube map a CubemapPlan describes (SkyCube); returns (texture, view, source,
    seconds)."""
    sky = SkyCube(device, cube, faces, use_cache, harmonics)
    return sky.texture, sky.view, sky.source, sky.seconds


def _host_texels(cube, faces, use_cache: bool) -> tuple[dict, str]:
    """What the host gives the build's uploads (source -> texels), and where level 0
    comes from."""
    if faces is not None:
        return {"sky texels": faces}, "given"
    if cube.layout == "atmosphere":
        return {}, "atmosphere"
    if cube.layout != "procedural":
        return image_texels(cube), "images"
    if cube.bake == "gpu":
        return {}, "gpu"
    if use_cache:
        cached = load_faces(cube)
        if cached is not None:
            return {"sky texels": cached}, "cache"
    texels = bake_faces(cube.size, cube.sun, cube.quantize, cube.format, cube.sun_edge)
    return {"sky texels": texels}, "cpu"


def baked_on_gpu(
    device, size: int, sun, texel_format="rgba8unorm", quantize="truncate", sun_edge="step"
):
    """The procedural sky of ``sun`` baked by the GPU's step alone, into a cube of face
    ``size`` (a CubemapPlan of its own, any size): its texture."""
    from ..plan.types import CubemapPlan

    cube = CubemapPlan(size, texel_format, "gpu", quantize, tuple(sun), sun_edge)
    return SkyCube(device, replace(cube, build=sky_build(cube)), use_cache=False).texture
