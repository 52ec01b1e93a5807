"""Reading scenes from TOML files (tomllib): every key checked, every error named.

background = [r, g, b]        # where no sky is (default black)
[sky]                         # absent: no sky at all
sun = [0.45, 0.55, 0.85]      # normalised by the program
face_size = 256
faces = "folder"              # or six images [+X, -X, +Y, -Y, +Z, -Z], or instead
image = "sky.png"             # a cross (4:3, 3:4) or a panorama (2:1); paths from the file
layout = "cross"              # or "panorama" | "faces": overrides the guess by aspect
exposure = 1.0                # HDR skies only, or "auto" (the atmosphere's default), and
                              # tone_map = "aces" | "reinhard" | "agx" | "neutral" |
                              # "linear" | "none"
model = "atmosphere"          # the physical sky (default "procedural", the seed's), with
sun_elevation = 30.0          # its keys (docs/skies.md): sun_azimuth, altitude, effects =
                              # ["rayleigh", "mie", "ozone", "multiple", "sun_disc"], ...
[camera]                      # no eye: the seed's orbit (radius, height, bob, speed)
eye = [x, y, z]
target = [0, 0.9, 0]
fov = 70                      # and near, far
[[sphere]]                    # any number; each key defaults to the seed's sphere
center = [0, 1.05, 0]
radius = 1.0
material = "cycle"            # chrome | gold | copper | steel | cycle | [r, g, b, refl]
                              # or "diffuse": lit by the sky, of albedo = [r, g, b]
reflects = "sky"              # or "scene": its own cube map of the scene around it
roughness = 0                 # 0: a mirror; up to 1: the sky's GGX-prefiltered mips
[floor]                       # absent: no floor
half_size = 9
reflection = 0.4              # and cell_size, light, dark, tint = [r, g, b]
lit = "sky"                   # the checker lit by the sky's irradiance, or "none" (the
                              # default: "sky" under model = "atmosphere", else "none")
[output]
color = "srgb"                # or "seed"; default "srgb" for image skies, else "seed"
dither = false                # the tone map's dither before the 8-bit write (default:
                              # on under "srgb", off under "seed")
[settings]                    # RenderSettings' quality knobs by field name, and quality
quality = "fine"              # = "seed" | "fine" (a preset they change); load_settings
"""

from __future__ import annotations

import os
import re
import stat
import tomllib
from pathlib import Path

from ..runtime.arguments import check_integer, check_number, check_vector, excerpt
from .atmosphere import EFFECTS, Atmosphere
from .materials import MATERIAL_CHOICES
from .scene import (
    DIFFUSE,
    FLOOR_LIGHTING,
    IMAGE_LAYOUTS,
    OUTPUT_COLORS,
    SKY_MODELS,
    TONE_MAPS,
    CameraRig,
    Floor,
    Scene,
    Sky,
    Sphere,
)

MAX_SCENE_BYTES = 1 << 20  # 1 MiB: a scene is a few lines; anything larger is a mistake
# Python refuses to convert integers of more digits than this (sys.int_info).
_LONG_INTEGER = re.compile(r"^\s*([^=\s]+)\s*=\s*[+-]?[0-9_]{4301,}", re.MULTILINE)


def _expecting(check, wrong_kind: str, wrong_value: str | None = None):
    """A TOML value check from an argument check: None, or what was expected."""

    def expect(value):
        try:
            check(value, "value")
        except TypeError:
            return wrong_kind
        except ValueError:
            return wrong_value or wrong_kind
        return None

    return expect


_check_number = _expecting(check_number, "a number", "a finite number")
_check_integer = _expecting(check_integer, "a whole number")


def _check_exposure(value):
    # Its range is the Sky's to check, and to name.
    expected = None if value == "auto" else _check_number(value)
    return expected and f'"auto" or {expected}'


def _check_vector(length):
    what = f"a list of {length} finite numbers"
    expect = _expecting(lambda value, name: check_vector(value, name, length), what)

    def check(value):
        return expect(value) if isinstance(value, list) else what

    return check


def _check_material(value):
    if isinstance(value, str):
        valid = value in (*MATERIAL_CHOICES, DIFFUSE)
    else:
        valid = not _check_vector(4)(value)
    choices = ", ".join((*MATERIAL_CHOICES, DIFFUSE))
    return None if valid else f"one of {choices} or [r, g, b, reflectivity]"


def _one_of(choices):
    def check(value):
        return None if value in choices else " or ".join(f'"{c}"' for c in choices)

    return check


def _check_bool(value):
    return None if isinstance(value, bool) else "true or false"


def _check_faces(value):
    if isinstance(value, str) and value:
        return None
    if isinstance(value, list) and len(value) == 6 and all(isinstance(v, str) and v for v in value):
        return None
    return "a folder, or six image paths (+X, -X, +Y, -Y, +Z, -Z)"


def _check_effects(value):
    if isinstance(value, list) and all(isinstance(v, str) for v in value):
        return None
    return f"a list of effect names ({', '.join(EFFECTS)})"


def _check_reflects(value):
    return None if value in ("sky", "scene") else '"sky" or "scene"'


# section -> key -> (check, dataclass field)
_SCHEMA = {
    "sky": {
        "sun": (_check_vector(3), "sun"),
        "face_size": (_check_integer, "face_size"),
        "faces": (lambda v: _check_faces(v), "faces"),
        "image": (lambda v: None if isinstance(v, str) and v else "a file path", "image"),
        "exposure": (_check_exposure, "exposure"),
        "tone_map": (_one_of(TONE_MAPS), "tone_map"),
        "layout": (_one_of(IMAGE_LAYOUTS), "image_layout"),
        "model": (_one_of(SKY_MODELS), "model"),
    },
    # model = "atmosphere"'s keys, in [sky] beside it (atmosphere.Atmosphere's fields).
    "atmosphere": {
        **{
            name: (_check_number, name)
            for name in (
                "sun_elevation",
                "sun_azimuth",
                "altitude",
                "planet_radius",
                "atmosphere_height",
                "rayleigh_scale_height",
                "mie_scattering",
                "mie_extinction",
                "mie_scale_height",
                "mie_g",
                "ground_albedo",
                "sun_irradiance",
                "sun_angular_radius",
                "sun_path_seconds",
            )
        },
        "sun_path_to": (_check_vector(2), "sun_path_to"),
        "rayleigh_scattering": (_check_vector(3), "rayleigh_scattering"),
        "ozone_absorption": (_check_vector(3), "ozone_absorption"),
        "effects": (_check_effects, "effects"),
    },
    "camera": {
        "eye": (_check_vector(3), "eye"),
        "target": (_check_vector(3), "target"),
        "fov": (_check_number, "fov"),
        "near": (_check_number, "near"),
        "far": (_check_number, "far"),
        "radius": (_check_number, "orbit_radius"),
        "height": (_check_number, "orbit_height"),
        "bob": (_check_number, "orbit_bob"),
        "speed": (_check_number, "orbit_speed"),
    },
    "sphere": {
        "center": (_check_vector(3), "center"),
        "radius": (_check_number, "radius"),
        "material": (_check_material, "material"),
        "reflects": (_check_reflects, "reflects"),
        "probe_size": (_check_integer, "probe_size"),
        "roughness": (_check_number, "roughness"),
        "albedo": (_check_vector(3), "albedo"),
    },
    "floor": {
        "half_size": (_check_number, "half_size"),
        "reflection": (_check_number, "reflection"),
        "cell_size": (_check_number, "cell_size"),
        "light": (_check_number, "light"),
        "dark": (_check_number, "dark"),
        "tint": (_check_vector(3), "tint"),
        "lit": (_one_of(FLOOR_LIGHTING), "lit"),
    },
    "output": {
        "color": (_one_of(OUTPUT_COLORS), "color"),
        "dither": (_check_bool, "dither"),
    },
}
_CLASSES = {
    "sky": Sky,
    "camera": CameraRig,
    "sphere": Sphere,
    "floor": Floor,
    "atmosphere": Atmosphere,
}
_TOP_LEVEL = ("background", "sky", "camera", "sphere", "floor", "output", "settings")


def _sky_paths(table, folder):
    """The [sky] table with its image paths taken relative to the scene's folder."""
    if not isinstance(table, dict) or folder is None:
        return table

    def resolve(value):
        return os.path.normpath(Path(folder) / value) if isinstance(value, str) and value else value

    table = dict(table)
    if "image" in table:
        table["image"] = resolve(table["image"])
    if "faces" in table:
        faces = table["faces"]
        table["faces"] = [resolve(f) for f in faces] if isinstance(faces, list) else resolve(faces)
    return table


class SceneFileError(ValueError):
    """A scene file that cannot be read or does not describe a valid scene."""


def _sky(path, table):
    """The [sky] table as a Sky, its atmosphere's keys read into an Atmosphere."""
    if not isinstance(table, dict):
        raise SceneFileError(f"{path}: [sky] must be a table ([sky])")
    if "model" in table:  # what the other keys mean hangs on it: its own error first
        expected = _SCHEMA["sky"]["model"][0](table["model"])
        if expected:
            raise SceneFileError(
                f"{path}: [sky] model: expected {expected}, got {excerpt(table['model'])}"
            )
    keys = _SCHEMA["atmosphere"]
    physical = {k: v for k, v in table.items() if k in keys}
    rest = {k: v for k, v in table.items() if k not in keys}
    if rest.get("model") != "atmosphere":
        if physical:
            first = next(iter(physical))
            raise SceneFileError(
                f'{path}: [sky] {first}: a key of model = "atmosphere"; add that line to [sky]'
            )
        return _section(path, "sky", rest, "[sky]")
    if "sun" in rest:
        raise SceneFileError(
            f"{path}: [sky] sun: the atmosphere's sun is sun_elevation and sun_azimuth "
            "(degrees); leave out sun"
        )
    atmosphere = _section(path, "atmosphere", physical, "[sky]")
    return _section(path, "sky", rest, "[sky]", atmosphere=atmosphere)


def _section(path, name: str, table, where: str, **given):
    if not isinstance(table, dict):
        raise SceneFileError(f"{path}: {where} must be a table ([{name}])")
    schema = _SCHEMA[name]
    fields = dict(given)
    for key, value in table.items():
        if key not in schema:
            raise SceneFileError(
                f"{path}: {where}: unknown key {excerpt(key)}; expected one of {', '.join(schema)}"
            )
        check, field_name = schema[key]
        expected = check(value)
        if expected:
            raise SceneFileError(
                f"{path}: {where} {key}: expected {expected}, got {excerpt(value)}"
            )
        fields[field_name] = tuple(value) if isinstance(value, list) else value
    try:
        return _CLASSES[name](**fields)
    except ValueError as exc:
        raise SceneFileError(f"{path}: {where}: {exc}") from None


def _output(path, table):
    """The [output] table's colour rule and dither, as Scene's fields (those left out
    take the defaults: the sky's colour rule, the dither under "srgb")."""
    if not isinstance(table, dict):
        raise SceneFileError(f"{path}: [output] must be a table ([output])")
    for key, value in table.items():
        if key not in _SCHEMA["output"]:
            raise SceneFileError(
                f"{path}: [output]: unknown key {excerpt(key)}; expected one of "
                f"{', '.join(_SCHEMA['output'])}"
            )
        expected = _SCHEMA["output"][key][0](value)
        if expected:
            raise SceneFileError(
                f"{path}: [output] {key}: expected {expected}, got {excerpt(value)}"
            )
    return {key: table[key] for key in _SCHEMA["output"] if key in table}


def parse_scene(text: str, path: str = "<scene>", folder=None) -> Scene:
    """A Scene from TOML text; raises SceneFileError naming ``path`` and the key.

    Relative sky image paths are taken from ``folder`` (the working folder if None).
    """
    if not isinstance(text, str):
        raise TypeError(f"text must be a str of TOML, not {excerpt(text)}")
    if not isinstance(path, str):
        raise TypeError(f"path must be a str naming the scene in messages, not {excerpt(path)}")
    if folder is not None and not isinstance(folder, (str, os.PathLike)):
        raise TypeError(f"folder must be a folder path or None, not {excerpt(folder)}")
    if len(text) > MAX_SCENE_BYTES:
        raise SceneFileError(f"{path}: larger than {MAX_SCENE_BYTES // 1024} KiB; not a scene")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SceneFileError(f"{path}: not valid TOML: {exc}") from None
    except RecursionError:
        raise SceneFileError(f"{path}: nested too deeply to be a scene") from None
    except ValueError as exc:  # tomllib lets int()'s digit limit through
        long = _LONG_INTEGER.search(text)
        where = (
            f" key {long[1]!r} (line {text.count(chr(10), 0, long.start()) + 1})" if long else ""
        )
        raise SceneFileError(f"{path}:{where}: not a usable number ({exc})") from None
    for key in data:
        if key not in _TOP_LEVEL:
            raise SceneFileError(
                f"{path}: unknown key {excerpt(key)}; expected one of {', '.join(_TOP_LEVEL)}"
            )
    background = data.get("background", [0.0, 0.0, 0.0])
    expected = _check_vector(3)(background)
    if expected:
        raise SceneFileError(f"{path}: background: expected {expected}, got {excerpt(background)}")
    spheres = data.get("sphere", [])
    if not isinstance(spheres, list):
        raise SceneFileError(f"{path}: sphere must be an array of tables ([[sphere]])")
    try:
        return Scene(
            background=tuple(background),
            sky=_sky(path, _sky_paths(data["sky"], folder)) if "sky" in data else None,
            camera=_section(path, "camera", data.get("camera", {}), "[camera]"),
            spheres=tuple(
                _section(path, "sphere", s, f"[[sphere]] #{i + 1}") for i, s in enumerate(spheres)
            ),
            floor=_section(path, "floor", data["floor"], "[floor]") if "floor" in data else None,
            **_output(path, data.get("output", {})),
        )
    except SceneFileError:
        raise
    except ValueError as exc:
        raise SceneFileError(f"{path}: {exc}") from None


def parse_settings(text: str, path: str = "<scene>") -> dict:
    """The [settings] table of a scene's TOML text: RenderSettings' quality knobs by their
    field names (and ``quality``, a preset), checked; {} without the table."""
    from dataclasses import replace

    from .settings import QUALITY_PRESETS, quality_knobs

    if not isinstance(text, str):
        raise TypeError(f"text must be a str of TOML, not {excerpt(text)}")
    try:
        table = tomllib.loads(text).get("settings", {})
    except (tomllib.TOMLDecodeError, RecursionError, ValueError):
        return {}  # parse_scene names what is wrong with the text itself
    if not isinstance(table, dict):
        raise SceneFileError(f"{path}: [settings] must be a table ([settings])")
    names = [k.name for k in quality_knobs()]
    for key in table:
        if key != "quality" and key not in names:
            raise SceneFileError(
                f"{path}: [settings]: unknown key {excerpt(key)}; expected quality or one "
                f"of {', '.join(names)}"
            )
    quality = table.get("quality", "seed")
    if quality not in QUALITY_PRESETS:
        raise SceneFileError(
            f"{path}: [settings] quality: expected one of {', '.join(QUALITY_PRESETS)}, "
            f"got {excerpt(quality)}"
        )
    changes = {k: v for k, v in table.items() if k != "quality"}
    try:
        replace(QUALITY_PRESETS[quality], **changes)  # checks every value
    except (TypeError, ValueError) as exc:
        raise SceneFileError(f"{path}: [settings]: {exc}") from None
    return dict(table)


def load_settings(path) -> dict:
    """The [settings] of a scene file (see parse_settings), read as load_scene reads it."""
    return parse_settings(_read_scene_text(path), str(path))


def load_scene(path) -> Scene:
    """Read a scene file; raises SceneFileError (a ValueError) with a clear message.

    Only a regular file of at most MAX_SCENE_BYTES is read: a FIFO, a device such
    as /dev/zero or a huge file is refused before any of it is read.
    """
    text = _read_scene_text(path)
    return parse_scene(text, str(path), Path(path).parent)


def _read_scene_text(path) -> str:
    """A scene file's text: a regular file of at most MAX_SCENE_BYTES, UTF-8."""
    if not isinstance(path, (str, os.PathLike)):
        raise TypeError(f"path must be a file path, not {excerpt(path)}")
    if str(path) == "":
        raise SceneFileError("the scene file name is empty: give the path of a .toml file")
    path = Path(path)
    try:
        info = path.stat()
        if stat.S_ISDIR(info.st_mode):
            raise SceneFileError(f"{path}: is a folder, not a scene file")
        if not stat.S_ISREG(info.st_mode):
            raise SceneFileError(f"{path}: not a regular file (a scene is a .toml file)")
        if info.st_size > MAX_SCENE_BYTES:
            raise SceneFileError(
                f"{path}: {info.st_size} bytes; a scene file may be at most "
                f"{MAX_SCENE_BYTES // 1024} KiB"
            )
        # O_NONBLOCK: should the file be swapped for a FIFO after the check, the
        # open does not hang on it.
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK)
        with os.fdopen(fd, "rb") as file:
            data = file.read(MAX_SCENE_BYTES + 1)
    except FileNotFoundError:
        raise SceneFileError(f"{path}: no such scene file") from None
    except OSError as exc:
        raise SceneFileError(f"{path}: cannot read: {exc.strerror}") from None
    if len(data) > MAX_SCENE_BYTES:
        raise SceneFileError(f"{path}: a scene file may be at most {MAX_SCENE_BYTES // 1024} KiB")
    try:
        # utf-8-sig: a byte-order mark (Windows editors write one) is not TOML's, so
        # it goes, rather than fail as "Invalid statement at line 1, column 1".
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise SceneFileError(f"{path}: not UTF-8 text (scene files are TOML)") from None
    return text
