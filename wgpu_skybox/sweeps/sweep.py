"""A sweep file: a base scene, axes over its keys, and what each job writes.

```toml
scene = "scenes/sunrise.toml"   # relative to the sweep file; left out: the seed's
size = [320, 240]               # each job's frame (an axis may change it)
time = 0.0
[outputs]
frame = "png"                   # a frame a job, as `snapshot` writes it
sky = "equirect.exr"            # the sky, as `export-sky --layout equirect` writes it
[settings]                      # as a scene file's [settings]: quality and knobs
quality = "fine"
[grid]                          # every combination of these values
"sky.sun_elevation" = [0, 10, 30]
"sky.sun_azimuth" = [0, 90]
```

Axes are ``[grid]`` (every combination), ``[list]`` (values taken together, one job a
position: equal lengths) or ``[hypercube]`` (``samples`` and ``seed``, each key a
``[low, high]`` range: a Latin hypercube, one sample a stratum of each axis). Any of the
three may be given; their jobs are the product of what is given. A key is a scene key
by the scene file's names (model/scene_keys.py: ``sky.sun_elevation``, ``camera.fov``,
``sphere.1.roughness``), ``settings.<knob>``, or ``time``, ``size``, ``material``.

Each job's key is the SHA-256 of what it resolves to (the scene, the settings, the
frame's time, size and metal, the outputs) and the package's version: the same job has
the same key in any run, and its files are named by it. A job whose values the scene or
settings refuse is kept, with its reason: it is recorded, and stops nothing else.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import tomllib
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ..model.choices import EXPORT_LAYOUTS
from ..model.scene import SEED_SCENE, Scene
from ..model.scene_file import SceneFileError, load_scene, parse_settings
from ..model.settings import QUALITY_PRESETS, RenderSettings, resolve_settings
from ..model.timeline import check_time
from ..runtime.arguments import check_size, excerpt

FRAME_KEYS = ("time", "size", "material")
TOP_LEVEL = ("scene", "size", "time", "material", "outputs", "settings")
TOP_LEVEL += ("grid", "list", "hypercube")
SKY_FORMATS = ("exr", "hdr")
MAX_JOBS = 1_000_000


class SweepError(ValueError):
    """A sweep file that cannot be read or does not describe a sweep."""


@dataclass(frozen=True)
class Job:
    """One job of a sweep: its values, what they resolve to, and its key; ``reason``
    says why it cannot run (None: it can)."""

    index: int
    values: tuple  # (axis key, value) pairs, in the sweep's order
    key: str
    scene: Scene | None = None
    settings: RenderSettings | None = None
    time: float = 0.0
    size: tuple = (640, 480)
    material: object = None
    reason: str | None = None

    @property
    def parameters(self) -> dict:
        """The job's axis values by key."""
        return dict(self.values)


@dataclass(frozen=True)
class Sweep:
    """The jobs of a sweep file and what each writes: ``frame`` ("png" or None) and
    ``sky`` ((layout, format) or None)."""

    jobs: tuple
    frame: str | None
    sky: tuple | None


def _version() -> str:
    from .. import __version__

    return __version__


def _plain(value):
    """A TOML value in a canonical JSON form (tuples as lists, numbers as they are)."""
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    return value


def job_key(scene, settings, time, size, material, frame, sky) -> str:
    """The SHA-256 (hex, first 20 digits) of everything a job resolves to."""
    text = json.dumps(
        {
            "scene": repr(scene),
            "settings": repr(settings),
            "time": time,
            "size": list(size),
            "material": _plain(material),
            "frame": frame,
            "sky": list(sky) if sky else None,
            "version": _version(),
        },
        sort_keys=True,
    )
    return hashlib.sha256(text.encode()).hexdigest()[:20]


def _axes(path, data) -> list:
    """[(key, values)] of the sweep's axes, and how they combine: a list of job value
    tuples in order."""
    grid = data.get("grid", {})
    listed = data.get("list", {})
    cube = data.get("hypercube", {})
    for name, table in (("grid", grid), ("list", listed), ("hypercube", cube)):
        if not isinstance(table, dict):
            raise SweepError(f"{path}: [{name}] must be a table")
    parts = []
    if grid:
        for key, values in grid.items():
            if not isinstance(values, list) or not values:
                raise SweepError(f"{path}: [grid] {key}: expected a list of values")
        keys = list(grid)
        parts.append([tuple(zip(keys, combo)) for combo in itertools.product(*grid.values())])
    if listed:
        lengths = {len(v) if isinstance(v, list) else -1 for v in listed.values()}
        if len(lengths) != 1 or -1 in lengths or 0 in lengths:
            raise SweepError(f"{path}: [list]: every key takes a list, all of one length")
        keys = list(listed)
        parts.append([tuple(zip(keys, row)) for row in zip(*listed.values())])
    if cube:
        parts.append(_hypercube(path, dict(cube)))
    if not parts:
        return [()]
    jobs = [sum(combo, ()) for combo in itertools.product(*parts)]
    if len(jobs) > MAX_JOBS:
        raise SweepError(f"{path}: {len(jobs):,} jobs; a sweep holds at most {MAX_JOBS:,}")
    return jobs


def _hypercube(path, table) -> list:
    samples, seed = table.pop("samples", None), table.pop("seed", 0)
    if not isinstance(samples, int) or isinstance(samples, bool) or not 1 <= samples <= MAX_JOBS:
        raise SweepError(f"{path}: [hypercube] samples: expected a whole number of samples")
    if not isinstance(seed, int) or isinstance(seed, bool):
        raise SweepError(f"{path}: [hypercube] seed: expected a whole number")
    rng = np.random.default_rng(seed)
    columns = []
    for key, bounds in table.items():
        ok = isinstance(bounds, list) and len(bounds) == 2
        ok = ok and all(isinstance(b, (int, float)) and not isinstance(b, bool) for b in bounds)
        if not ok or not bounds[0] <= bounds[1]:
            raise SweepError(f"{path}: [hypercube] {key}: expected [low, high]")
        # One sample in each of `samples` equal strata, the strata shuffled per axis.
        strata = (rng.permutation(samples) + rng.random(samples)) / samples
        columns.append([(key, float(bounds[0] + u * (bounds[1] - bounds[0]))) for u in strata])
    return [tuple(row) for row in zip(*columns)] if columns else [()] * samples


def _resolved(base: Scene, settings, frame: dict, values: tuple):
    """The job's scene, settings and frame after its values, or ValueError saying why."""
    scene_keys = {}
    for key, value in values:
        if key in FRAME_KEYS:
            frame[key] = value
        elif key.startswith("settings."):
            name = key.removeprefix("settings.")
            # Left out of the sweep, the settings are the base scene's default quality.
            start = settings if settings is not None else resolve_settings(None, base)
            try:
                settings = replace(start, **{name: value})
            except TypeError:
                raise ValueError(f"{key}: no such knob") from None
            except ValueError as exc:
                raise ValueError(f"{key}: {exc}") from None
        else:
            scene_keys[key] = value
    scene = base.with_(scene_keys) if scene_keys else base
    time = check_time(frame["time"])
    size = check_size(frame["size"], "size")
    material = frame.get("material")
    if isinstance(material, list):
        material = tuple(material)
    if material is not None:
        from ..model.materials import material_at

        material_at(material, 0.0)
    return scene, settings, time, size, material


def _outputs(path, table) -> tuple:
    if not isinstance(table, dict) or not table:
        raise SweepError(f'{path}: [outputs]: name what each job writes: frame = "png", sky = ...')
    for key in table:
        if key not in ("frame", "sky"):
            raise SweepError(
                f"{path}: [outputs]: unknown key {excerpt(key)}; expected frame or sky"
            )
    frame = table.get("frame")
    if frame not in (None, "png"):
        raise SweepError(f'{path}: [outputs] frame: expected "png", got {excerpt(frame)}')
    sky = table.get("sky")
    if sky is not None:
        layout, _, suffix = str(sky).partition(".")
        if layout not in EXPORT_LAYOUTS or layout == "faces" or suffix not in SKY_FORMATS:
            raise SweepError(
                f'{path}: [outputs] sky: expected "equirect.exr", "cross.exr", "equirect.hdr" '
                f'or "cross.hdr", got {excerpt(sky)}'
            )
        sky = (layout, suffix)
    return frame, sky


def read_sweep(path) -> Sweep:
    """The sweep file at ``path``, its jobs resolved; raises SweepError naming what is
    wrong with the file itself (a job's own bad value is that job's reason)."""
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise SweepError(f"{path}: no such sweep file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise SweepError(f"{path}: cannot be read ({exc})") from None
    except tomllib.TOMLDecodeError as exc:
        raise SweepError(f"{path}: not valid TOML: {exc}") from None
    for key in data:
        if key not in TOP_LEVEL:
            raise SweepError(
                f"{path}: unknown key {excerpt(key)}; expected one of {', '.join(TOP_LEVEL)}"
            )
    base = SEED_SCENE
    if "scene" in data:
        if not isinstance(data["scene"], str):
            raise SweepError(f"{path}: scene: expected a scene file's path")
        try:
            base = load_scene(path.parent / data["scene"])
        except SceneFileError as exc:
            raise SweepError(f"{path}: scene: {exc}") from None
    settings = None
    if "settings" in data:
        try:
            table = parse_settings(path.read_text(encoding="utf-8"), str(path))
        except SceneFileError as exc:
            raise SweepError(str(exc)) from None
        changes = {k: v for k, v in table.items() if k != "quality"}
        settings = replace(QUALITY_PRESETS[table.get("quality", "fine")], **changes)
    frame, sky = _outputs(path, data.get("outputs"))
    defaults = {"time": data.get("time", 0.0), "size": data.get("size", [640, 480])}
    if "material" in data:
        defaults["material"] = data["material"]
    jobs = []
    for index, values in enumerate(_axes(path, data)):
        try:
            resolved = _resolved(base, settings, dict(defaults), values)
        except (TypeError, ValueError) as exc:
            key = hashlib.sha256(json.dumps([_plain(values), _version()]).encode()).hexdigest()[:20]
            jobs.append(Job(index, values, key, reason=str(exc)))
            continue
        key = job_key(*resolved, frame, sky)
        jobs.append(Job(index, values, key, *resolved))
    return Sweep(tuple(jobs), frame, sky)
