"""The accuracy study's close-up rows: what the "fine" preset's reflections cost and buy.

Each row renders a scene made for it (320x240 in the study) and holds the frame against
the same settings at 4 x 4 samples a pixel, averaged as light: what is left is aliasing
and noise, not a difference of models (docs/formulas.md, section 17). The prefilter's
rows are held against 16,384 samples instead, on a sun of about 10^4 in the cube. The
frames are undithered, so the dither's own level of noise does not hide what is left.
"""

from __future__ import annotations

import tempfile
from dataclasses import replace
from pathlib import Path

import numpy as np

from ..gpu.offscreen import OffscreenRenderer
from ..model.atmosphere import Atmosphere
from ..model.scene import CameraRig, Floor, Scene, Sky, Sphere
from ..model.settings import QUALITY_PRESETS, SEED_SETTINGS, study_values

# The mirror rows' sky: a panorama of thin lines (every 10 degrees of latitude and
# longitude, 2 of 2048 pixels wide) over a blue-to-white gradient and a green ground, the
# kind of detail a mirror's pixel spans many texels of. Written by grid_panorama.
GRID_SIZE = (2048, 1024)
# A mirror and a rough gold sphere on a floor, seen from above the mirror's equator.
MIRROR_CAMERA = CameraRig(eye=(3.6, 1.7, 3.2), target=(0.0, 0.9, 0.0))
MIRROR_SPHERES = (
    Sphere(material="chrome"),
    Sphere(center=(-1.9, 0.55, 1.1), radius=0.55, material="gold", roughness=0.35),
)
# The rough metals' rows: the physical sky's low sun behind a rough gold sphere, whose
# rim the sun's light grazes, and the rough metal's flecks there.
RIM_SCENE = Scene(
    sky=Sky(atmosphere=Atmosphere(sun_elevation=8.0, sun_azimuth=0.0), face_size=128),
    camera=CameraRig(eye=(0.0, 1.2, 4.8), target=(0.0, 1.0, -1.0), fov=40),
    spheres=(Sphere(center=(0.0, 1.0, 0.0), radius=1.0, material="gold", roughness=0.3),),
    floor=Floor(lit="sky"),
    dither=False,
)
PREFILTER_REFERENCE_SAMPLES = 16384
# The rows' names: each has a reference of its own (not on the seed frame's frontier).
CLOSE_UP_ROWS = (
    "reflections",
    "quality (mirrors)",
    "metal_fresnel",
    "specular_aa",
    "prefilter (bright sun)",
)


def grid_panorama(path: Path) -> Path:
    """Write the mirror rows' panorama (GRID_SIZE, 8-bit sRGB) to ``path``."""
    from ..outputs.png import write_png

    width, height = GRID_SIZE
    v = (np.arange(height) + 0.5) / height  # 0 at the zenith
    u = (np.arange(width) + 0.5) / width
    sky = np.array([0.18, 0.35, 0.75])[None, :] * (1 - v[:, None]) * 2 + np.array(
        [0.85, 0.88, 0.92]
    )[None, :] * (1 - (1 - v[:, None]) * 2)
    ground = np.array([0.25, 0.35, 0.2])
    rows = np.where((v < 0.5)[:, None], sky, ground)
    image = np.repeat(rows[:, None, :], width, axis=1)
    lines = (np.abs(((u * 36.0) % 1.0) - 0.5) > 0.5 - 36.0 / width)[None, :] | (
        np.abs(((v * 18.0) % 1.0) - 0.5) > 0.5 - 18.0 / height
    )[:, None]
    image[lines] = 1.0
    rgba = np.concatenate([image, np.ones((height, width, 1))], axis=-1)
    write_png(path, (255 * rgba + 0.5).astype(np.uint8))
    return path


def mirror_scene(folder: Path) -> Scene:
    """The mirror rows' scene, its panorama written into ``folder``."""
    panorama = grid_panorama(folder / "grid.png")
    sky = Sky(image=str(panorama), face_size=512)
    return Scene(sky=sky, camera=MIRROR_CAMERA, spheres=MIRROR_SPHERES, floor=Floor(), dither=False)


def against_own_4x(device, scene, settings, size, frames: int, measure) -> dict:
    """``measure``'s figures of ``scene`` under ``settings`` against its 4 x 4 self."""
    truth = OffscreenRenderer(device, scene, replace(settings, supersample=4)).render(1.0, size)
    measured = measure(device, scene, settings, size, truth, frames)
    return measured | {"interior_mean": measured["mean"], "interior_max": measured["max"]}


def close_up_rows(device, quick: bool, size, frames: int, measure, row) -> list:
    """The rows: mirrors at their footprint or not, the rough metals' Fresnel and
    specular antialiasing, the quality presets, each against its own 4x self; the
    prefilter's samples on a bright sun against 16,384. ``measure`` and ``row`` are the
    study's (accuracy.measure, accuracy.Row)."""
    from .timers import prefilter_seconds

    rows = []
    seed, fine = SEED_SETTINGS, QUALITY_PRESETS["fine"]
    with tempfile.TemporaryDirectory() as folder:
        mirrors = mirror_scene(Path(folder))
        for value in study_values("reflections", quick):
            settings = replace(fine, reflections=value)
            measured = against_own_4x(device, mirrors, settings, size, frames, measure)
            default = value == fine.reflections
            rows.append(row("reflections", value, default, None, **measured))
        for name, settings in (("seed", seed), ("fine", fine)):
            measured = against_own_4x(device, mirrors, settings, size, frames, measure)
            rows.append(row("quality (mirrors)", name, name == "fine", None, **measured))
    for knob in ("metal_fresnel", "specular_aa"):
        for value in study_values(knob, quick):
            settings = replace(fine, **{knob: value})
            measured = against_own_4x(device, RIM_SCENE, settings, size, frames, measure)
            rows.append(row(knob, value, value == getattr(fine, knob), None, **measured))
    # The prefilter on a sun of 10^4 in the cube (the physical sky's disc baked in).
    baked = replace(fine, sun_disc="baked")
    reference = replace(baked, prefilter_samples=PREFILTER_REFERENCE_SAMPLES)
    truth = OffscreenRenderer(device, RIM_SCENE, reference).render(1.0, size)
    for samples in study_values("prefilter_samples", quick):
        settings = replace(baked, prefilter_samples=samples)
        measured = measure(device, RIM_SCENE, settings, size, truth, frames)
        measured |= {"interior_mean": measured["mean"], "interior_max": measured["max"]}
        bake_ms = 1000 * prefilter_seconds(device, RIM_SCENE.sky.face_size, samples)
        default = samples == fine.prefilter_samples
        label = f"{samples} samples"
        rows.append(row("prefilter (bright sun)", label, default, bake_ms, **measured))
    return rows
