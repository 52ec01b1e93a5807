"""The sky's cube map on the GPU, from wherever it comes: given texels, the cache, or a bake."""

from __future__ import annotations

import time

from ..skies.bake import bake_faces
from ..skies.cache import load_faces, store_faces
from .cube_texture import as_srgb, upload_cube
from .sky_bake import GPUBaker


def create_sky_cube(device, cube, faces=None, use_cache: bool = True, harmonics=None):
    """The cube map a CubemapPlan describes, its prefiltered mips included; returns
    (texture, view, source, seconds). ``harmonics``: a buffer that gets the sky's
    irradiance (irradiance.py), for a plan whose cube asks for it."""
    if faces is None and cube.layout == "atmosphere":
        start = time.perf_counter()
        sky = AtmosphereSky(device, cube, harmonics)
        return sky.texture, sky.view, "atmosphere", time.perf_counter() - start
    texture, view, source, seconds = _level_zero(device, cube, faces, use_cache)
    start = time.perf_counter()
    if cube.mip_levels > 1:
        texture, view = _with_mips(device, cube, texture)
    if harmonics is not None:
        _project_irradiance(device, cube, texture, harmonics)
    return texture, view, source, seconds + time.perf_counter() - start


def _project_irradiance(device, cube, texture, harmonics, projection=None, sun_light=None):
    """Write the irradiance harmonics of level 0 of ``texture`` into ``harmonics``
    (by ``projection``, an IrradianceProjection, or a new one), ``sun_light`` (the
    atmosphere's sun) kept out of them."""
    from .irradiance import IrradianceProjection

    faces_view = texture.create_view(
        label="sky irradiance source",
        dimension="2d-array",
        base_mip_level=0,
        mip_level_count=1,
        array_layer_count=6,
    )
    encoder = device.create_command_encoder(label="sky irradiance encoder")
    projection = projection or IrradianceProjection(device)
    projection.encode(encoder, faces_view, cube.size, harmonics, sun_light)
    device.queue.submit([encoder.finish()])


class AtmosphereSky:
    """The atmosphere's cube map, kept with what re-bakes it: ``move_sun`` re-runs only
    the passes that depend on the sun (the faces' bake, then its mips and irradiance),
    into the same textures, so every bind group of them stays valid."""

    def __init__(self, device, cube, harmonics=None):
        from .atmosphere_bake import AtmosphereBaker
        from .cube_texture import create_cube_texture, cube_view

        self.device, self.cube, self.harmonics = device, cube, harmonics
        self.baker = AtmosphereBaker(device, cube)
        self.level_zero = create_cube_texture(device, cube.size, cube.format, "sky cube texture")
        self.baker.run(self.level_zero)  # in tiles: a signal ends a long bake at once
        self.texture = self.level_zero
        if cube.mip_levels > 1:
            self.texture = create_cube_texture(
                device, cube.size, cube.format, "sky cube texture", cube.mip_levels
            )
        self.view = cube_view(self.texture, "sky cube texture cube view")
        # Made once with the cube, as its bake is: a moved sun only runs them again.
        self.prefilter = self.projection = None
        if cube.mip_levels > 1:
            from .sky_bake import Prefilter

            self.prefilter = Prefilter(device, cube.format)
        if harmonics is not None:
            from .irradiance import IrradianceProjection

            self.projection = IrradianceProjection(device)
        self._derive()

    def _derive(self) -> None:
        """The mips and the irradiance of level 0, where the plan asks for them."""
        device, cube = self.device, self.cube
        if self.prefilter is not None:
            _with_mips(device, cube, self.level_zero, self.texture, self.prefilter)
        if self.projection is not None:
            _project_irradiance(
                device, cube, self.texture, self.harmonics, self.projection, self.baker.sun_light
            )

    def run_again(self, cube, passes: tuple) -> None:
        """Run the named passes of ``cube``'s plan (a CubemapPlan differing from the one
        this was built from only in its sun) into the same textures, then the mips and
        irradiance derived from them."""
        self.cube = cube
        self.baker.take(cube.atmosphere)
        self.baker.run(self.level_zero, passes)
        self._derive()


def _srgb_view(cube) -> bool:
    """True when the cube's 8-bit texels are display values, kept in the sRGB format."""
    return cube.srgb and cube.format == "rgba8unorm"


def _with_mips(device, cube, level_zero, texture=None, prefilter=None):
    """A texture with the plan's mip chain (``texture``, or a new one): level 0 copied,
    the rest prefiltered (by ``prefilter``, a gpu_bake.Prefilter, or a new one)."""
    from .cube_texture import create_cube_texture, cube_view
    from .sky_bake import Prefilter

    size = cube.size
    if texture is None:
        texture = create_cube_texture(
            device, size, cube.format, "sky cube texture", cube.mip_levels
        )
    encoder = device.create_command_encoder(label="sky mip chain encoder")
    encoder.copy_texture_to_texture(
        {"texture": level_zero, "mip_level": 0, "origin": (0, 0, 0)},
        {"texture": texture, "mip_level": 0, "origin": (0, 0, 0)},
        (size, size, 6),
    )
    srgb = _srgb_view(cube)
    # Under linear light the lobes read the sRGB copy of level 0 (decoded) and store
    # encoded texels, which the chain's own sRGB copy then decodes when sampled.
    prefilter = prefilter or Prefilter(device, cube.format, srgb)
    prefilter.encode(encoder, texture, cube.prefilter_samples, level_zero if srgb else None)
    device.queue.submit([encoder.finish()])
    if srgb:
        return as_srgb(device, texture)
    return texture, cube_view(texture, "sky cube texture cube view")


def _level_zero(device, cube, faces=None, use_cache: bool = True):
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
        texture, view = upload_cube(device, faces, srgb=_srgb_view(cube))
    elif cube.bake == "gpu":
        baker = GPUBaker(device, cube.format, cube.quantize, cube.sun_edge)
        texture, view = baker.bake(cube.size, cube.sun)
        if _srgb_view(cube):  # storage cannot write the sRGB format: copied into it
            texture, view = as_srgb(device, texture)
        source = "gpu"
    else:
        texels = bake_faces(cube.size, cube.sun, cube.quantize, cube.format, cube.sun_edge)
        texture, view = upload_cube(device, texels, srgb=_srgb_view(cube))
        if use_cache:  # only once the GPU has taken it: never cache what cannot load
            store_faces(cube, texels)
        source = "cpu"
    return texture, view, source, time.perf_counter() - start


def load_image_sky(device, cube):
    """The cube map of an image sky: faces and crosses read here, panoramas converted
    on the GPU; 8-bit, or float16 for HDR images; returns (texture, view)."""
    from ..skies import images as sky_images
    from .sky_bake import PanoramaConverter

    if cube.layout == "equirect":
        panorama = sky_images.read_image(cube.sources[0])
        return PanoramaConverter(device, cube.format, _srgb_view(cube)).convert(panorama, cube.size)
    if cube.layout == "faces":  # their sizes were checked from their headers (scene.Sky)
        faces = [sky_images.read_image(path) for path in cube.sources]
    else:
        faces = sky_images.cross_to_faces(sky_images.read_image(cube.sources[0]), cube.layout)
    paths = cube.sources if cube.layout == "faces" else cube.sources * 6  # a cross: one file
    for path, face in zip(paths, faces):
        if face.shape[:2] != (cube.size, cube.size):  # changed since it was planned
            raise sky_images.SkyImageError(
                f"{sky_images.shown(path)}: its size changed since the scene was read"
            )
    layers = sky_images.faces_to_layers(faces)
    return upload_cube(device, sky_images.texels_of(layers, cube.format), srgb=_srgb_view(cube))
