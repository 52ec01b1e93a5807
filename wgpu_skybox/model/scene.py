"""What a scene holds: sky, camera, spheres and floor. The seed's scene is the default.

Scenes are plain frozen dataclasses; ``scene_file.py`` reads them from TOML and
``plan/make.py`` derives from one what the renderer builds and runs.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field, replace

from ..runtime.arguments import (
    check_choice,
    check_instance,
    check_integer,
    check_number,
    check_vector,
    excerpt,
)
from ..skies.procedural import SUN_DIRECTION, normalize_sun
from .atmosphere import Atmosphere
from .camera import (
    DEFAULT_FAR,
    DEFAULT_FOV,
    DEFAULT_NEAR,
    MAX_COORDINATE,
    ORBIT_BOB,
    ORBIT_HEIGHT,
    ORBIT_RADIUS,
    ORBIT_SPEED,
    ORBIT_TARGET,
    Camera,
    orbit_eye,
)
from .choices import (
    DEFAULT_FACE_SIZE,
    IMAGE_LAYOUTS,
    MAX_EXPOSURE,
    MIN_EXPOSURE,
    OUTPUT_COLORS,
    SKY_MODELS,
    TONE_MAPS,
)
from .geometry import FLOOR_HALF_SIZE, SPHERE_CENTER, SPHERE_RADIUS
from .materials import material_at

MAX_FACE_SIZE = 65536  # the device may allow less: the renderer checks
# An exposure set from the sky's light on the GPU, by the rule of skies/exposure.py
# (docs/formulas.md, section 15), where the sky is built.
AUTO_EXPOSURE = "auto"
# The atmosphere's radiance is in units of the sun's irradiance, from noon's to a
# twilight's a million times less: its default exposure follows the light.
ATMOSPHERE_EXPOSURE = AUTO_EXPOSURE
DIFFUSE = "diffuse"  # a sphere material lit by the sky's irradiance, not a metal
FLOOR_LIGHTING = ("none", "sky")
MAX_PROBE_SIZE = 2048
MAX_SPHERES = 4096


def check_exposure(value, name: str = "exposure") -> float | str:
    """The one rule for exposure wherever it enters (a sky, an export): "auto" (set from
    the sky's light, AUTO_EXPOSURE), or a real number in MIN_EXPOSURE..MAX_EXPOSURE
    (choices.py says why the bound keeps every product finite)."""
    if isinstance(value, str):
        if value == AUTO_EXPOSURE:
            return AUTO_EXPOSURE
        raise TypeError(f'{name} must be "auto" or a number, not {excerpt(value)}')
    return check_number(value, name, MIN_EXPOSURE, MAX_EXPOSURE)


def _check_path(value, name: str):
    """A file or folder path given to a sky: a str or path-like, not empty."""
    if not isinstance(value, (str, os.PathLike)):
        kind = type(value).__name__
        raise TypeError(f"{name} must be a file path (str or os.PathLike), not {kind}")
    if str(value) == "":
        raise ValueError(f"{name} must not be an empty path")
    return value


class _ModelSun(tuple):
    """A sky's sun that its model chose (the seed's, or the atmosphere's), not one given:
    ``replace(sky, ...)`` hands it back, and it must not read as a sun asked for."""

    __slots__ = ()


class _SceneLit(str):
    """A floor's lighting its scene chose (``lit`` left unset: "sky" under a physical
    sky, else "none"), not one given: a scene with another sky chooses again."""

    __slots__ = ()


def _same_direction(a, b) -> bool:
    return all(abs(x - y) <= 1e-9 for x, y in zip(a, b))


@dataclass(frozen=True)
class Sky:
    """The sky: the procedural one (where the sun is), or one from images.

    ``faces``: six face image paths (+X, -X, +Y, -Y, +Z, -Z: px, nx, py, ny, pz, nz) or
    a folder holding them by a usual naming; ``image``: a cross (4:3 or 3:4) or an
    equirectangular panorama (2:1). The face size is the images' own, or for a
    panorama its width / 4 unless ``face_size`` is given (the procedural sky's: 256).
    """

    # None: the model's, SUN_DIRECTION or the atmosphere's own (a sun given to an
    # atmosphere's sky must be that one: it has no other).
    sun: tuple | None = None
    face_size: int | None = None
    faces: tuple | str | None = None
    image: str | None = None
    # HDR skies only (.hdr, .exr): the frame's exposure and tone map (TONE_MAPS).
    # "auto": set from the sky's light (AUTO_EXPOSURE). None: 1, or "auto" for the atmosphere.
    exposure: float | str | None = None
    tone_map: str | None = None
    # "cross", "panorama" or "faces": what the images are, overriding the guess by
    # aspect (a 4:3 or 3:4 image is taken as a cross only when its empty cells are).
    image_layout: str | None = None
    # "atmosphere": the physical sky of ``atmosphere`` (atmosphere.Atmosphere; its
    # defaults when None), HDR, baked on the GPU; it brings its own sun. None:
    # "atmosphere" when an atmosphere is given, else "procedural".
    model: str | None = None
    atmosphere: Atmosphere | None = None
    layout: str = field(default="procedural", init=False)  # how the cube map is made
    image_size: tuple = field(default=(), init=False)  # the panorama's (width, height)

    def __post_init__(self):
        from ..skies import images as sky_images

        self._check_model()
        size = self.face_size
        if size is not None:
            size = check_integer(size, "face_size", 1, MAX_FACE_SIZE)
        if self.faces is not None and self.image is not None:
            raise ValueError("a sky takes faces or an image, not both")
        if self.image_layout is not None:
            check_choice(self.image_layout, "layout", IMAGE_LAYOUTS)
            wanted = "faces" if self.image_layout == "faces" else "image"
            if (self.faces if wanted == "faces" else self.image) is None:
                raise ValueError(
                    f"layout {self.image_layout!r} names how {wanted} are laid out: give "
                    + ("faces" if wanted == "faces" else "an image")
                )
        if self.image is not None:
            _check_path(self.image, "image")
        if self.faces is not None:
            faces = self.faces
            if isinstance(faces, (str, os.PathLike)):
                faces = sky_images.find_faces(_check_path(faces, "faces"))
            elif isinstance(faces, (list, tuple)):
                if len(faces) != 6:
                    raise ValueError(
                        f"faces must be six image paths (+X, -X, +Y, -Y, +Z, -Z), not {len(faces)}"
                    )
                faces = tuple(_check_path(f, "each of faces") for f in faces)
            else:
                raise TypeError(
                    "faces must be six image paths (+X, -X, +Y, -Y, +Z, -Z) or a folder, "
                    f"not {type(faces).__name__}"
                )
            faces = tuple(str(f) for f in faces)
            image_size = sky_images.check_faces(faces)
            if size is not None and size != image_size:
                raise ValueError(f"face_size {size} is not the face images' size, {image_size}")
            object.__setattr__(self, "faces", faces)
            object.__setattr__(self, "layout", "faces")
            size = image_size
        elif self.image is not None:
            image = str(self.image)
            width, height = sky_images.image_size(image)
            try:
                layout = sky_images.layout_of(width, height, self.image_layout, image)
            except ValueError as exc:
                raise sky_images.SkyImageError(f"{sky_images.shown(image)}: {exc}") from None
            if layout == "equirect":
                object.__setattr__(self, "image_size", (width, height))
                size = size if size is not None else max(1, width // 4)
            else:
                cross_size = width // (4 if layout == "cross" else 3)
                if size is not None and size != cross_size:
                    raise ValueError(f"face_size {size} is not the cross's face size, {cross_size}")
                size = cross_size
            object.__setattr__(self, "image", image)
            object.__setattr__(self, "layout", layout)
        object.__setattr__(self, "face_size", DEFAULT_FACE_SIZE if size is None else size)
        exposure = self.exposure
        if exposure is None:
            exposure = ATMOSPHERE_EXPOSURE if self.layout == "atmosphere" else 1.0
        exposure = check_exposure(exposure)
        object.__setattr__(self, "exposure", exposure)
        if self.hdr:
            tone_map = "aces" if self.tone_map is None else self.tone_map
            check_instance(tone_map, "tone_map", str)
            object.__setattr__(self, "tone_map", check_choice(tone_map, "tone_map", TONE_MAPS))
        elif self.tone_map is not None or exposure != 1.0:
            raise ValueError(
                "exposure and tone_map apply to HDR skies (.hdr, .exr, the atmosphere); an "
                "8-bit sky is shown as it is"
            )

    def _check_model(self) -> None:
        """The model, its atmosphere and the sun agree; an atmosphere's sky is its own."""
        model = self.model
        if model is not None:
            check_instance(model, "model", str)
            check_choice(model, "model", SKY_MODELS)
        if self.atmosphere is not None:
            check_instance(self.atmosphere, "atmosphere", Atmosphere)
            if model == "procedural":
                raise ValueError(
                    'model "procedural" and an atmosphere contradict: an atmosphere is '
                    'model "atmosphere"\'s; leave out atmosphere, or model'
                )
            model = "atmosphere"
        model = model or "procedural"
        object.__setattr__(self, "model", model)
        given = None if self.sun is None or isinstance(self.sun, _ModelSun) else self.sun
        if given is not None:
            given = tuple(normalize_sun(given))
        if model != "atmosphere":
            sun = given if given is not None else _ModelSun(normalize_sun(SUN_DIRECTION))
            object.__setattr__(self, "sun", sun)
            return
        if self.faces is not None or self.image is not None:
            raise ValueError('model "atmosphere" makes its own sky: leave out faces and image')
        atmosphere = self.atmosphere if self.atmosphere is not None else Atmosphere()
        if given is not None and not _same_direction(given, atmosphere.sun):
            raise ValueError(
                f'sun {excerpt(self.sun)} contradicts the sky\'s model "atmosphere", whose sun '
                "is its atmosphere's (sun_elevation, sun_azimuth): leave out sun, or move "
                "the atmosphere's sun"
            )
        object.__setattr__(self, "atmosphere", atmosphere)
        object.__setattr__(self, "sun", _ModelSun(atmosphere.sun))
        object.__setattr__(self, "layout", "atmosphere")

    @property
    def hdr(self) -> bool:
        """True for a sky kept in a float cube, then tone mapped: from float images, or
        the atmosphere's radiance."""
        from ..skies.images import is_hdr

        return self.layout == "atmosphere" or any(is_hdr(path) for path in self.sources)

    @property
    def procedural(self) -> bool:
        """True for the procedural sky (no images)."""
        return self.layout == "procedural"

    @property
    def sources(self) -> tuple:
        """The image files the sky is made from (none for the procedural sky)."""
        return self.faces or ((self.image,) if self.image else ())


@dataclass(frozen=True)
class Sphere:
    """A mirror-metal sphere; ``reflects`` is "sky" (the seed) or "scene"."""

    center: tuple = SPHERE_CENTER
    radius: float = SPHERE_RADIUS
    material: object = "cycle"
    reflects: str = "sky"
    probe_size: int = 128  # face size of the cube map a "scene" sphere renders
    roughness: float = 0.0  # 0: the seed's mirror; above 0 the sky's prefiltered mips
    albedo: tuple = (0.8, 0.8, 0.8)  # a "diffuse" sphere's colour (a display value)

    def __post_init__(self):
        center = check_vector(self.center, "a sphere's center", limit=MAX_COORDINATE)
        object.__setattr__(self, "center", center)
        object.__setattr__(self, "radius", check_number(self.radius, "radius", 1e-4, 1e4))
        albedo = check_vector(self.albedo, "albedo")
        if any(not 0.0 <= c <= 1.0 for c in albedo):
            raise ValueError("albedo must have components in [0, 1]")
        object.__setattr__(self, "albedo", albedo)
        if self.material != DIFFUSE:
            material_at(self.material, 0.0)  # validates
        elif self.reflects != "sky":
            raise ValueError('a diffuse sphere reflects nothing: leave out reflects = "scene"')
        if not isinstance(self.material, str):
            object.__setattr__(self, "material", tuple(float(x) for x in self.material))
        check_choice(self.reflects, "reflects", ("sky", "scene"))
        object.__setattr__(
            self, "probe_size", check_integer(self.probe_size, "probe_size", 1, MAX_PROBE_SIZE)
        )
        object.__setattr__(self, "roughness", check_number(self.roughness, "roughness", 0.0, 1.0))

    @property
    def animated(self) -> bool:
        """True when the material changes with time."""
        return self.material == "cycle"

    @property
    def diffuse(self) -> bool:
        """True for a diffuse sphere, lit by the sky's irradiance."""
        return self.material == DIFFUSE


@dataclass(frozen=True)
class Floor:
    """The polished checker floor y = 0 over [-half_size, half_size]^2."""

    half_size: float = FLOOR_HALF_SIZE
    reflection: float = 0.4
    cell_size: float = 2.0
    light: float = 0.85
    dark: float = 0.28
    tint: tuple = (0.72, 0.74, 0.80)
    # "sky": the checker lit by the sky's irradiance; "none": the seed's. Left unset,
    # its scene's choice: "sky" under a physical sky (layout "atmosphere"), else "none".
    lit: str = _SceneLit("none")

    def __post_init__(self):
        check_choice(self.lit, "lit", FLOOR_LIGHTING)
        for name, low, high in (
            ("half_size", 1e-3, 1e5),
            ("reflection", 0.0, 1.0),
            ("cell_size", 1e-3, 1e5),
            ("light", 0.0, 1.0),
            ("dark", 0.0, 1.0),
        ):
            value = check_number(getattr(self, name), f"floor {name}", low, high)
            object.__setattr__(self, name, value)
        tint = check_vector(self.tint, "the floor tint")
        if any(not 0.0 <= c <= 1.0 for c in tint):
            raise ValueError("the floor tint must have components in [0, 1]")
        object.__setattr__(self, "tint", tint)
        # floor(x / cell + 100) must stay exact in float32 over the whole floor.
        if self.half_size / self.cell_size > 99:
            raise ValueError("the floor may span at most 99 cells from its centre")


@dataclass(frozen=True)
class CameraRig:
    """A fixed camera (``eye`` given) or a scripted orbit around ``target``."""

    eye: tuple | None = None
    target: tuple = ORBIT_TARGET
    fov: float = DEFAULT_FOV
    near: float = DEFAULT_NEAR
    far: float = DEFAULT_FAR
    orbit_radius: float = ORBIT_RADIUS
    orbit_height: float = ORBIT_HEIGHT
    orbit_bob: float = ORBIT_BOB
    orbit_speed: float = ORBIT_SPEED

    def __post_init__(self):
        for name in ("orbit_radius", "orbit_height", "orbit_bob", "orbit_speed"):
            object.__setattr__(self, name, check_number(getattr(self, name), name, -1e6, 1e6))
        if self.eye is not None:
            object.__setattr__(self, "eye", check_vector(self.eye, "eye", limit=MAX_COORDINATE))
        object.__setattr__(
            self, "target", check_vector(self.target, "target", limit=MAX_COORDINATE)
        )
        camera = self.at(0.0)  # validates the projection, and the eye against the target
        for name in ("fov", "near", "far"):
            object.__setattr__(self, name, getattr(camera, name))

    @property
    def fixed(self) -> bool:
        """True when the camera does not move with time."""
        return self.eye is not None or self.orbit_speed == 0.0

    def at(self, time: float) -> Camera:
        """The camera at ``time`` seconds."""
        eye = self.eye
        if eye is None:  # the seed's orbit circles the world's y axis
            eye = tuple(
                orbit_eye(
                    time, self.orbit_radius, self.orbit_height, self.orbit_bob, self.orbit_speed
                )
            )
        return Camera(eye=eye, target=self.target, fov=self.fov, near=self.near, far=self.far)


@dataclass(frozen=True)
class Scene:
    """Everything drawn: a sky (or none), a camera, any number of spheres, a floor (or none)."""

    background: tuple = (0.0, 0.0, 0.0)
    sky: Sky | None = field(default_factory=Sky)
    camera: CameraRig = field(default_factory=CameraRig)
    spheres: tuple = (Sphere(),)
    floor: Floor | None = field(default_factory=Floor)
    # OUTPUT_COLORS; None: "srgb" for a sky from images, else "seed" (the seed's bytes).
    color: str | None = None
    # The tone map's dither before the 8-bit write; None: on under "srgb", off under "seed".
    dither: bool | None = None

    def __post_init__(self):
        background = check_vector(self.background, "the background")
        if any(not 0.0 <= c <= 1.0 for c in background):
            raise ValueError("the background must have components in [0, 1]")
        object.__setattr__(self, "background", background)
        if self.sky is not None:
            check_instance(self.sky, "sky", Sky)
        check_instance(self.camera, "camera", CameraRig)
        if self.floor is not None:
            check_instance(self.floor, "floor", Floor)
            if isinstance(self.floor.lit, _SceneLit):  # not given: the sky's choice
                physical = self.sky is not None and self.sky.layout == "atmosphere"
                lit = _SceneLit("sky" if physical else "none")
                object.__setattr__(self, "floor", replace(self.floor, lit=lit))
        if isinstance(self.spheres, (str, bytes)) or not hasattr(self.spheres, "__iter__"):
            raise TypeError("spheres must be a sequence of Sphere")
        spheres = tuple(self.spheres)
        if len(spheres) > MAX_SPHERES:
            raise ValueError(f"a scene may hold at most {MAX_SPHERES} spheres")
        for sphere in spheres:
            check_instance(sphere, "each of spheres", Sphere)
        object.__setattr__(self, "spheres", spheres)
        if self.color is not None:
            check_choice(self.color, "color", OUTPUT_COLORS)
        if self.dither is not None and not isinstance(self.dither, bool):
            raise TypeError(
                "dither must be True, False or None (on under the srgb colour rule), "
                f"not {excerpt(self.dither)}"
            )

    @property
    def output_dither(self) -> bool:
        """Whether the tone map dithers before an 8-bit write: the scene's ``dither``, or
        by default under the "srgb" rule (the "seed" rule keeps the seed's bytes)."""
        return self.output_color == "srgb" if self.dither is None else self.dither

    @property
    def output_color(self) -> str:
        """How colours reach the frame: the scene's ``color``, or by default "srgb" for a
        sky from images and "seed" otherwise."""
        if self.color is not None:
            return self.color
        return "srgb" if self.sky is not None and not self.sky.procedural else "seed"

    @property
    def lit_by_sky(self) -> bool:
        """True when some surface takes diffuse light from the sky (its irradiance)."""
        floor = self.floor is not None and self.floor.lit == "sky"
        return floor or any(s.diffuse for s in self.spheres)

    @property
    def sun(self) -> tuple:
        """The sun direction (the seed's when there is no sky)."""
        return self.sky.sun if self.sky is not None else tuple(SUN_DIRECTION)

    def with_material(self, material) -> Scene:
        """The same scene with every metal sphere made of ``material``."""
        spheres = tuple(s if s.diffuse else replace(s, material=material) for s in self.spheres)
        return replace(self, spheres=spheres)

    def with_(self, changes: dict | None = None, /, **keys) -> Scene:
        """The same scene with keys changed by the scene file's names, each checked as
        the file checks it: ``scene.with_({"sky.sun_elevation": 10, "sphere.1.roughness":
        0.3})``; as keywords, ``__`` for the dot (``scene.with_(camera__fov=50)``).
        model/scene_keys.py lists the keys."""
        from .scene_keys import with_keys

        if changes is not None and not isinstance(changes, dict):
            raise TypeError("changes must be a dict of key: value, such as {'camera.fov': 50}")
        merged = dict(changes or {})
        merged.update({name.replace("__", "."): value for name, value in keys.items()})
        return with_keys(self, merged)

    def with_sky(self, **changes) -> Scene:
        """The same scene with sky fields replaced (no effect without a sky)."""
        return self if self.sky is None else replace(self, sky=replace(self.sky, **changes))


SEED_SCENE = Scene()
