"""A scene changed one key at a time, by the scene file's own names.

``"sky.sun_elevation"``, ``"camera.fov"``, ``"sphere.2.roughness"`` (spheres counted
from 1, as the file's messages count its ``[[sphere]]`` tables), ``"floor.reflection"``,
``"output.dither"``, ``"background"``: each value is checked as the file checks it
(scene_file's schema) and then by the dataclass it lands in, so a bad one is a
ValueError (or TypeError) naming the key. ``SHORTCUTS`` are the keys people change most,
as ``render()``'s keyword arguments.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..runtime.arguments import excerpt
from .scene import Scene

# render(sun_elevation=10) and the like: the keyword and the key it changes.
SHORTCUTS = {
    "sun": "sky.sun",
    "sun_elevation": "sky.sun_elevation",
    "sun_azimuth": "sky.sun_azimuth",
    "face_size": "sky.face_size",
    "exposure": "sky.exposure",
    "tone_map": "sky.tone_map",
    "fov": "camera.fov",
}


def _file_value(value):
    """A Python value as TOML would give it: tuples and arrays as lists."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, tuple):
        return list(value)
    if isinstance(value, np.generic):
        return value.item()
    return value


def key_names() -> list[str]:
    """Every key ``with_keys`` takes (a sphere's with ``N`` for its number)."""
    from .scene_file import _SCHEMA

    names = ["background"]
    for section in ("sky", "atmosphere", "camera", "sphere", "floor", "output"):
        prefix = {"atmosphere": "sky", "sphere": "sphere.N"}.get(section, section)
        names += [f"{prefix}.{key}" for key in _SCHEMA[section]]
    return names


def _checked(key: str, section: str, name: str, value):
    from .scene_file import _SCHEMA

    schema = _SCHEMA[section]
    if name not in schema:
        raise ValueError(f"unknown key {excerpt(key)}; expected one of {', '.join(key_names())}")
    check, field = schema[name]
    value = _file_value(value)
    expected = check(value)
    if expected:
        raise ValueError(f"{key}: expected {expected}, got {excerpt(value)}")
    return field, tuple(value) if isinstance(value, list) else value


def _sphere_index(scene: Scene, key: str, number: str) -> int:
    count = len(scene.spheres)
    if not number.isdigit() or not 1 <= int(number) <= count:
        spheres = f"1 to {count}" if count else "none: the scene has no sphere"
        raise ValueError(f"{key}: no sphere {excerpt(number)}; the spheres are {spheres}")
    return int(number) - 1


def _with_key(scene: Scene, key: str, value) -> Scene:
    parts = key.split(".")
    section = parts[0]
    if key == "background":
        from .scene_file import _check_vector

        value = _file_value(value)
        expected = _check_vector(3)(value)
        if expected:
            raise ValueError(f"{key}: expected {expected}, got {excerpt(value)}")
        return replace(scene, background=tuple(value))
    if section == "sphere" and len(parts) == 3:
        index = _sphere_index(scene, key, parts[1])
        field, value = _checked(key, "sphere", parts[2], value)
        spheres = list(scene.spheres)
        spheres[index] = replace(spheres[index], **{field: value})
        return replace(scene, spheres=tuple(spheres))
    if len(parts) != 2 or section not in ("sky", "camera", "floor", "output"):
        raise ValueError(f"unknown key {excerpt(key)}; expected one of {', '.join(key_names())}")
    name = parts[1]
    if section == "sky":
        from .scene_file import _SCHEMA

        if scene.sky is None:
            raise ValueError(f"{key}: the scene has no sky (sky=None): give it one first")
        if name in _SCHEMA["atmosphere"]:
            if scene.sky.atmosphere is None:
                raise ValueError(f'{key}: a key of model = "atmosphere"; this sky is not one')
            field, value = _checked(key, "atmosphere", name, value)
            model = scene.sky.atmosphere
            if field in ("sun_elevation", "sun_azimuth"):  # a path starts there, as in a file
                return scene.with_sky(atmosphere=model.with_sun_at(**{field: value}))
            return scene.with_sky(atmosphere=replace(model, **{field: value}))
        field, value = _checked(key, "sky", name, value)
        return scene.with_sky(**{field: value})
    if section == "output":
        field, value = _checked(key, "output", name, value)
        return replace(scene, **{field: value})
    if section == "floor" and scene.floor is None:
        raise ValueError(f"{key}: the scene has no floor (floor=None)")
    field, value = _checked(key, section, name, value)
    target = scene.camera if section == "camera" else scene.floor
    return replace(scene, **{section: replace(target, **{field: value})})


def with_keys(scene: Scene, changes: dict) -> Scene:
    """``scene`` with each key of ``changes`` set (the module's text), in order."""
    if not isinstance(changes, dict):
        raise TypeError(f"changes must be a dict of key: value, not {excerpt(changes)}")
    for key, value in changes.items():
        if not isinstance(key, str):
            raise TypeError(f"a key must be a str such as 'sky.sun_elevation', not {excerpt(key)}")
        try:
            scene = _with_key(scene, key, value)
        except ValueError as exc:
            message = str(exc)
            raise ValueError(message if message.startswith(key) else f"{key}: {message}") from None
    return scene


def with_shortcuts(scene: Scene, shortcuts: dict, where: str) -> Scene:
    """``scene`` with ``render()``-style keywords (SHORTCUTS) applied; ``where`` names
    the function in the TypeError for a keyword it does not take."""
    for name in shortcuts:
        if name not in SHORTCUTS:
            raise TypeError(
                f"{where} got an unexpected keyword argument {name!r}; the scene's "
                f"shortcuts are {', '.join(SHORTCUTS)} (any key: scene.with_(...))"
            )
    sky = [f"{name}=" for name in shortcuts if SHORTCUTS[name].startswith("sky.")]
    if sky and scene.sky is None:
        raise ValueError(
            f"{', '.join(sky)} change the sky, and this scene has none (sky=None): "
            "give it one (Scene(sky=Sky(...))) or leave them out"
        )
    return with_keys(scene, {SHORTCUTS[name]: value for name, value in shortcuts.items()})
