"""Reading scenes from TOML files (tomllib): every key checked, every error named.

background = [r, g, b]        # where no sky is (default black)
[sky]                         # absent: no sky at all
sun = [0.45, 0.55, 0.85]      # normalised by the program
face_size = 256
[camera]                      # no eye: the seed's orbit (radius, height, bob, speed)
eye = [x, y, z]
target = [0, 0.9, 0]
fov = 70                      # and near, far
[[sphere]]                    # any number; each key defaults to the seed's sphere
center = [0, 1.05, 0]
radius = 1.0
material = "cycle"            # chrome | gold | copper | steel | cycle | [r, g, b, refl]
reflects = "sky"              # or "scene": its own cube map of the scene around it
[floor]                       # absent: no floor
half_size = 9
reflection = 0.4              # and cell_size, light, dark, tint = [r, g, b]
"""

from __future__ import annotations

import math
from pathlib import Path

import tomllib

from .camera import is_finite_number
from .materials import MATERIAL_CHOICES
from .scene import CameraRig, Floor, Scene, Sky, Sphere


def _check_number(value):
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return "a number"
    if not math.isfinite(value):
        return "a finite number"
    return None


def _check_integer(value):
    if isinstance(value, bool) or not isinstance(value, int):
        return "a whole number"
    return None


def _check_vector(length):
    def check(value):
        if (
            not isinstance(value, list)
            or len(value) != length
            or not all(is_finite_number(v) for v in value)
        ):
            return f"a list of {length} finite numbers"
        return None

    return check


def _check_material(value):
    valid = value in MATERIAL_CHOICES if isinstance(value, str) else not _check_vector(4)(value)
    return None if valid else f"one of {', '.join(MATERIAL_CHOICES)} or [r, g, b, reflectivity]"


def _check_reflects(value):
    return None if value in ("sky", "scene") else '"sky" or "scene"'


# section -> key -> (check, dataclass field)
_SCHEMA = {
    "sky": {"sun": (_check_vector(3), "sun"), "face_size": (_check_integer, "face_size")},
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
    },
    "floor": {
        "half_size": (_check_number, "half_size"),
        "reflection": (_check_number, "reflection"),
        "cell_size": (_check_number, "cell_size"),
        "light": (_check_number, "light"),
        "dark": (_check_number, "dark"),
        "tint": (_check_vector(3), "tint"),
    },
}
_CLASSES = {"sky": Sky, "camera": CameraRig, "sphere": Sphere, "floor": Floor}
_TOP_LEVEL = ("background", "sky", "camera", "sphere", "floor")


class SceneFileError(ValueError):
    """A scene file that cannot be read or does not describe a valid scene."""


def _section(path, name: str, table, where: str):
    if not isinstance(table, dict):
        raise SceneFileError(f"{path}: {where} must be a table ([{name}])")
    schema = _SCHEMA[name]
    fields = {}
    for key, value in table.items():
        if key not in schema:
            raise SceneFileError(
                f"{path}: {where}: unknown key {key!r}; expected one of {', '.join(schema)}"
            )
        check, field_name = schema[key]
        expected = check(value)
        if expected:
            raise SceneFileError(f"{path}: {where} {key}: expected {expected}, got {value!r}")
        fields[field_name] = tuple(value) if isinstance(value, list) else value
    try:
        return _CLASSES[name](**fields)
    except ValueError as exc:
        raise SceneFileError(f"{path}: {where}: {exc}") from None


def parse_scene(text: str, path: str = "<scene>") -> Scene:
    """A Scene from TOML text; raises SceneFileError naming ``path`` and the key."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SceneFileError(f"{path}: not valid TOML: {exc}") from None
    for key in data:
        if key not in _TOP_LEVEL:
            raise SceneFileError(
                f"{path}: unknown key {key!r}; expected one of {', '.join(_TOP_LEVEL)}"
            )
    background = data.get("background", [0.0, 0.0, 0.0])
    expected = _check_vector(3)(background)
    if expected:
        raise SceneFileError(f"{path}: background: expected {expected}, got {background!r}")
    spheres = data.get("sphere", [])
    if not isinstance(spheres, list):
        raise SceneFileError(f"{path}: sphere must be an array of tables ([[sphere]])")
    try:
        return Scene(
            background=tuple(background),
            sky=_section(path, "sky", data["sky"], "[sky]") if "sky" in data else None,
            camera=_section(path, "camera", data.get("camera", {}), "[camera]"),
            spheres=tuple(
                _section(path, "sphere", s, f"[[sphere]] #{i + 1}") for i, s in enumerate(spheres)
            ),
            floor=_section(path, "floor", data["floor"], "[floor]") if "floor" in data else None,
        )
    except SceneFileError:
        raise
    except ValueError as exc:
        raise SceneFileError(f"{path}: {exc}") from None


def load_scene(path) -> Scene:
    """Read a scene file; raises SceneFileError (a ValueError) with a clear message."""
    path = Path(path)
    try:
        text = path.read_bytes().decode("utf-8")
    except FileNotFoundError:
        raise SceneFileError(f"{path}: no such scene file") from None
    except IsADirectoryError:
        raise SceneFileError(f"{path}: is a folder, not a scene file") from None
    except UnicodeDecodeError:
        raise SceneFileError(f"{path}: not UTF-8 text (scene files are TOML)") from None
    except OSError as exc:
        raise SceneFileError(f"{path}: cannot read: {exc.strerror}") from None
    return parse_scene(text, str(path))
