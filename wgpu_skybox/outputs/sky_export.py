"""``wgpu-skybox export-sky``: any sky, the procedural one included, as images.

The cube map is made exactly as the renderer makes it (baked, read or converted on the
GPU) and read back, then written in three.js's orientation (skies/images.py): six face
images, one horizontal cross, or an equirectangular panorama. A float sky (HDR images,
or a float texel format) is written with its own values as OpenEXR (``.exr``, half or
full floats as the cube keeps them) or Radiance (``.hdr``); an 8-bit file of a float
sky only through a tone map, as the frame would show it. A set of faces is written into
a staging folder renamed into place, so it is whole or not there at all.

A physical sky's sun is kept apart, as the renderer keeps it: the images hold the sky
without its disc (``with_sun`` bakes it in), and the sun is recorded beside them, as
read back from the GPU's build: in the OpenEXR header (``sunDirection`` ...:
SUN_ATTRIBUTES) and in a JSON record, ``NAME.sun.json`` beside a file and ``sun.json``
inside a folder of faces, written together with the images.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import shutil
from dataclasses import replace
from pathlib import Path

import numpy as np

from ..model.choices import EXPORT_LAYOUTS, IMAGE_FORMATS
from ..runtime.arguments import check_choice
from ..runtime.atomic_file import (
    check_not_a_mount_point,
    check_output_path,
    probe_folder,
    temporary_name,
    write_atomically_together,
)
from ..skies.images import FACE_NAMES, faces_to_cross, layers_to_faces, layers_to_panorama
from .png import encode_png


def _float_sky(plan) -> bool:
    return plan.cubemap.format != "rgba8unorm"


def export_plan(scene, settings):
    """The render plan whose cube map an export reads back (refused when there is none)."""
    from ..model.scene import Scene
    from ..model.settings import resolve_settings
    from ..plan.make import make_plan
    from ..runtime.arguments import check_instance

    check_instance(scene, "scene", Scene)
    settings = resolve_settings(settings, scene)  # the scene's default, as render()'s
    if scene.sky is None:
        raise ValueError("this scene has no sky to export")
    if scene.sky.layout == "atmosphere" and settings.sky_march == "auto":
        # One sun is exported: marched exactly, on a path or not.
        settings = replace(settings, sky_march="exact")
    plan = make_plan(scene, settings)
    if plan.cubemap is None:
        raise ValueError("the sky is analytic here: export the cube map (leave out --sky analytic)")
    return plan


def export_allocations(plan, layout: str) -> list:
    """What an export makes in host memory beside the cube map (memory.scene_allocations):
    its read-back, the float copy and a panorama's sampling arrays (about twenty float64
    values a pixel)."""
    from ..plan.memory import Allocation
    from ..skies.texels import TEXEL_BYTES

    cube = plan.cubemap
    parts = []
    texels = 6 * cube.size**2
    parts.append(Allocation("exported cube read-back", 2 * texels * TEXEL_BYTES[cube.format]))
    parts.append(Allocation("exported cube as float", texels * 3 * 8))
    if layout == "equirect":
        pixels = 8 * cube.size**2  # 4N x 2N
        parts.append(Allocation("panorama sampling arrays", pixels * 20 * 8))
    elif layout == "cross":
        parts.append(Allocation("exported cross", 12 * cube.size**2 * 3 * 4))
    return parts


def sky_layers(scene, settings, device=None, layout: str = "faces"):
    """The scene's cube map as the renderer makes it, read back as (6, N, N, 3): uint8
    for an 8-bit sky, float32 for a float one. What cannot fit is refused first."""
    return _read_sky(export_plan(scene, settings), device, layout)[0]


def sky_layers_and_light(scene, settings, device=None, layout: str = "faces"):
    """``sky_layers``, and the sky's light read back (11 x 4 float32: the harmonics and
    the sun, skies.exposure's input) where the plan builds it, else None."""
    layers, _, harmonics = _read_sky(export_plan(scene, settings), device, layout)
    return layers, harmonics


def _read_sky(plan, device, layout: str):
    """The plan's cube map read back (sky_layers), the sun light its build wrote: (2, 4)
    float32, the direction towards the sun and its irradiance through the air
    (shaders/atmosphere_sky.wgsl), and the sky's light, (11, 4) float32, the harmonics
    and the sun (skies.exposure's input); each None where the build makes none."""
    from ..gpu.cube_texture import read_cube
    from ..gpu.device import get_device
    from ..gpu.sky_cube import SkyCube
    from ..plan.memory import check_allocations, check_sky_fits, scene_allocations

    device = device or get_device()
    check_sky_fits(plan, device)
    check_allocations(scene_allocations(plan), device, export_allocations(plan, layout))
    sky = SkyCube(device, plan.cubemap)
    layers = read_cube(device, sky.texture)[..., :3]
    layers = layers.astype(np.float32) if layers.dtype.kind == "f" else layers
    read = {"sun light": (2, 4), "irradiance": (11, 4)}
    found = {name: sky.builder.resources.get(name) for name in read}
    light, harmonics = (
        None if b is None else np.frombuffer(device.queue.read_buffer(b), np.float32).reshape(shape)
        for b, shape in zip(found.values(), read.values())
    )
    return layers, light, harmonics


def has_sun_record(plan) -> bool:
    """True where an export records the sun apart: a physical sky with its sun's disc."""
    cube = plan.cubemap
    return cube.layout == "atmosphere" and cube.atmosphere.model.has("sun_disc")


def sun_record(plan, light: np.ndarray, images) -> dict:
    """The sun of an exported physical sky, as its JSON record holds it (docs/cli.md):
    ``light`` is what the GPU's build wrote (_read_sky), the irradiance in the model's
    units (Atmosphere.sun_irradiance is the sun's above the air); ``images`` the names
    of the files it goes with."""
    from ..model.atmosphere import SUN_LIMB_ALPHA, sun_solid_angle

    model = plan.cubemap.atmosphere.model
    direction = [float(c) for c in light[0, :3]]
    irradiance = [float(c) for c in light[1, :3]]
    radius = float(model.sun_angular_radius)
    solid = sun_solid_angle(radius)
    # The limb law's mean over the disc is 2 / (alpha + 2): the centre is that much brighter.
    centre = [e / solid * (a + 2.0) / 2.0 for e, a in zip(irradiance, SUN_LIMB_ALPHA)]
    x, y, z = direction
    record = {
        "record": SUN_RECORD_KIND,
        "images": list(images),
        "in_pixels": bool(plan.cubemap.atmosphere.disc_in_cube),
        "direction": direction,
        "frame": "the images' world: +Y up; azimuth 0 along -Z, 90 along +X",
        "elevation_degrees": math.degrees(math.asin(max(-1.0, min(1.0, y)))),
        "azimuth_degrees": math.degrees(math.atan2(x, -z)) % 360.0,
        "angular_radius": radius,
        "angular_radius_degrees": math.degrees(radius),
        "solid_angle": solid,
        "irradiance": irradiance,
        "centre_radiance": centre,
        "limb_darkening": {
            "law": "power",
            "formula": "I(mu) / I(1) = mu ** alpha, mu = sqrt(1 - (angle / angular_radius) ** 2)",
            "alpha": list(SUN_LIMB_ALPHA),
            "fitted_to": "Neckel and Labs 1994",
        },
        "units": "the model's: the sun's irradiance above the air is Atmosphere.sun_irradiance; "
        "irradiance is the sun's through the air at the eye (0 where the ground hides it)",
    }
    if record["in_pixels"]:  # the bake's disc: the renderer's with sun_disc = "baked"
        record["pixels_disc"] = (
            "uniform: irradiance / solid_angle over each texel's share of the disc "
            "(no limb darkening)"
        )
    return record


SUN_RECORD_KIND = "wgpu-skybox sun"
# The OpenEXR header attributes of an exported physical sky's sun: name -> its key in the
# JSON record (a vector is a v3f, a number a float, the law a string, in_pixels an int).
SUN_ATTRIBUTES = {
    "sunDirection": "direction",
    "sunElevation": "elevation_degrees",
    "sunAzimuth": "azimuth_degrees",
    "sunAngularRadius": "angular_radius",
    "sunAngularRadiusDegrees": "angular_radius_degrees",
    "sunSolidAngle": "solid_angle",
    "sunIrradiance": "irradiance",
    "sunCentreRadiance": "centre_radiance",
    "sunLimbLaw": "limb_darkening",
    "sunLimbAlpha": "limb_darkening",
    "sunInPixels": "in_pixels",
}


def sun_attributes(record: dict) -> dict:
    """The sun's OpenEXR header attributes (SUN_ATTRIBUTES) from its record."""
    attributes = {
        name: record[key] for name, key in SUN_ATTRIBUTES.items() if key != "limb_darkening"
    }
    limb = record["limb_darkening"]
    attributes["sunLimbLaw"] = f"{limb['law']}: {limb['formula']}; fitted to {limb['fitted_to']}"
    attributes["sunLimbAlpha"] = tuple(limb["alpha"])
    attributes["sunInPixels"] = int(record["in_pixels"])
    return attributes


def sun_record_path(out, layout: str) -> Path:
    """Where an export to ``out`` records its sun: ``sun.json`` in a folder of faces,
    else ``NAME.sun.json`` beside the file (``sky.exr`` -> ``sky.exr.sun.json``)."""
    out = Path(out)
    return out / "sun.json" if layout == "faces" else out.with_name(out.name + ".sun.json")


def _remove_stale_record(path: Path) -> None:
    """A record of ours left beside a file now written without one (a sky with no sun
    record) describes the file that is gone: it is removed. Any other file is kept."""
    try:
        if path.is_symlink() or not path.is_file() or path.stat().st_size > 1 << 20:
            return
        if json.loads(path.read_text()).get("record") != SUN_RECORD_KIND:
            return
    except (OSError, ValueError, AttributeError):
        return
    with contextlib.suppress(OSError):
        path.unlink()


def image_format_of(out, layout: str, image_format: str | None, float_sky: bool) -> str:
    """The file format of an export: a file's by its suffix, a face set's as asked (PNG
    for an 8-bit sky, OpenEXR for a float one by default)."""
    if layout == "faces":
        if image_format is not None:
            return check_choice(image_format, "image format", IMAGE_FORMATS)
        return "exr" if float_sky else "png"
    suffix = Path(out).suffix.lower().lstrip(".")
    if suffix not in IMAGE_FORMATS:
        raise ValueError(f"the output file must end in .png, .exr or .hdr: {str(out)[:80]!r}")
    return suffix


def _encode(image: np.ndarray, image_format: str, half: bool, attributes=None) -> bytes:
    from ..skies.hdr_image import encode_exr, encode_radiance

    if image_format == "png":
        return encode_png(image)
    if image_format == "exr":
        return encode_exr(image, half=half, attributes=attributes)
    return encode_radiance(image)


def export_sky(
    out,
    layout: str,
    scene,
    settings,
    device=None,
    *,
    image_format: str | None = None,
    tone_map: str | None = None,
    exposure: float | str | None = None,
    with_sun: bool = False,
) -> list[Path]:
    """Write the scene's sky to ``out`` in ``layout``; returns the files written.

    ``faces``: ``out`` is a folder that gets px, nx, py, ny, pz and nz in
    ``image_format`` (png, exr or hdr); ``cross`` and ``equirect``: ``out`` is one
    file (a 4:3 cross, a 2:1 panorama four faces wide) whose suffix names its format.
    A float sky goes to .exr or .hdr as it is, or to PNG through ``tone_map`` (one of
    scene.TONE_MAPS) and ``exposure`` (None: the scene's, as the frame shows it; the
    one rule of scene.check_exposure; "auto": the frame's rule, from the harmonics the
    GPU computes), encoded by the scene's colour rule; an 8-bit sky goes to PNG only.
    An exposure given for a file that is not tone mapped is an error.

    A physical sky is written without its sun's disc (settings.sun_disc "drawn", the
    default) or with it (``with_sun``, which sets sun_disc "baked"; "baked" in the
    settings bakes it too), and its sun is recorded apart (sun_record): in each .exr's
    header (SUN_ATTRIBUTES) and in a JSON record, the last path returned
    (sun_record_path: ``NAME.sun.json`` beside the file, ``sun.json`` inside a folder of
    faces), written together with the images. Other skies have their sun, if any, in
    their pixels: they get no record, and ``with_sun`` is an error.
    """
    from ..model.scene import AUTO_EXPOSURE, TONE_MAPS, check_exposure
    from ..model.settings import resolve_settings, sky_kind
    from ..skies.colour import linear_to_srgb, tone_mapped
    from ..skies.exposure import auto_exposure

    check_choice(layout, "layout", EXPORT_LAYOUTS)
    if not isinstance(out, (str, os.PathLike)) or str(out) == "":
        raise TypeError(f"out must be a file or folder path, not {type(out).__name__}")
    if not isinstance(with_sun, bool):
        raise TypeError(f"with_sun must be True or False, not {type(with_sun).__name__}")
    plan_settings = settings
    plan = export_plan(scene, plan_settings)
    if with_sun:
        _check_with_sun(sky_kind(scene.sky), plan)
        plan_settings = replace(resolve_settings(settings, scene), sun_disc="baked")
        plan = export_plan(scene, plan_settings)
    float_sky = _float_sky(plan)
    image_format = image_format_of(out, layout, image_format, float_sky)
    if tone_map is not None:
        check_choice(tone_map, "tone map", TONE_MAPS)
        if not float_sky:
            raise ValueError(
                "--tone-map makes an 8-bit PNG of an HDR sky; this sky is 8-bit and is "
                "written as it is: leave out --tone-map"
            )
        if image_format != "png":
            raise ValueError(
                f"--tone-map makes an 8-bit PNG, and this export writes {image_format}: "
                "add --image-format png (faces) or name a .png, or leave out --tone-map"
            )
    if float_sky and image_format == "png" and tone_map is None:
        raise ValueError(
            "an HDR sky is written as .exr or .hdr; for an 8-bit PNG of it give "
            "--tone-map (aces, reinhard, agx, neutral, linear or none) and --exposure"
        )
    if not float_sky and image_format != "png":
        raise ValueError(
            f"an 8-bit sky is written as PNG, not .{image_format} (a float sky comes "
            "from HDR images or --texel-format rgba16float or rgba32float)"
        )
    if exposure is not None:
        exposure = check_exposure(exposure)
        if tone_map is None:  # nothing is exposed: it would be dropped without a word
            kept = f"an .{image_format} file keeps the sky's linear radiance as it is"
            if not float_sky:
                kept = "an 8-bit sky is written as it is"
            raise ValueError(
                f"--exposure applies to an 8-bit PNG of an HDR sky, with --tone-map; {kept}: "
                "leave out --exposure"
            )
    else:  # as the frame shows the sky: the scene's (the atmosphere's "auto" by default)
        exposure = scene.sky.exposure
    if tone_map is not None and exposure == AUTO_EXPOSURE:  # from the sky's harmonics
        scene = scene.with_sky(exposure=AUTO_EXPOSURE)
        plan = export_plan(scene, plan_settings)  # the harmonics built for it
    suffix = f".{image_format}"
    recorded = has_sun_record(plan)
    record_path = sun_record_path(out, layout)
    if layout == "faces":
        folder = check_faces_folder(out)
    else:
        check_output_path(out, suffix)
        if recorded:
            check_output_path(record_path, ".json")
    layers, light, harmonics = _read_sky(plan, device, layout)
    if tone_map is not None:  # as the frame shows it: mapped, then encoded or not
        if exposure == AUTO_EXPOSURE:  # the frame's rule, in float64 (skies/exposure.py)
            exposure = auto_exposure(harmonics)
        mapped = tone_mapped(tone_map, layers, exposure)
        if plan.color == "srgb":
            mapped = linear_to_srgb(mapped)
        layers = np.clip(np.rint(mapped * 255.0), 0, 255).astype(np.uint8)
    half = plan.cubemap.format == "rgba16float"
    faces = layers_to_faces(layers)
    names = [f"{name}{suffix}" for name in FACE_NAMES] if layout == "faces" else [Path(out).name]
    record = sun_record(plan, light, names) if recorded else None
    attributes = sun_attributes(record) if record is not None else None
    record_data = b""
    if record is not None:
        record_data = (json.dumps(record, indent=2) + "\n").encode()
    if layout == "faces":
        files = {n: _encode(f, image_format, half, attributes) for n, f in zip(names, faces)}
        if record is not None:
            files[record_path.name] = record_data
        write_face_set(folder, files)
        return [folder / name for name in files]
    if layout == "cross":
        image = faces_to_cross(faces)
    else:
        image = layers_to_panorama(layers, 4 * len(faces[0]))
    data = _encode(image, image_format, half, attributes)
    writes = [(out, lambda file: file.write(data))]
    if record is not None:
        writes.append((record_path, lambda file: file.write(record_data)))
    write_atomically_together(writes, through_links=True)
    if record is None:
        _remove_stale_record(record_path)
        return [Path(out)]
    return [Path(out), record_path]


def _check_with_sun(kind: str, plan) -> None:
    """``with_sun`` bakes a physical sky's sun disc; any other sky has none to bake, and
    a silent no-op would leave the user believing the sun was added."""
    if kind == "atmosphere" and has_sun_record(plan):
        return
    if kind == "atmosphere":
        raise ValueError(
            "--with-sun bakes the physical sky's sun disc into the images, and this "
            'atmosphere has none (its effects leave out "sun_disc"): add "sun_disc" to '
            "its effects, or leave out --with-sun"
        )
    where = "the procedural sky's disc is always in its pixels (its formula)"
    if kind == "image":
        where = "an image sky's sun is in its pixels"
    raise ValueError(
        f"--with-sun bakes the physical sky's sun disc into the images; {where}, and it "
        "gets no sun record: leave out --with-sun"
    )


# A face set's files: its images, and the sun's record of a physical sky.
_FACE_FILES = {f"{name}.{kind}" for name in FACE_NAMES for kind in IMAGE_FORMATS} | {"sun.json"}


def check_faces_folder(folder) -> Path:
    """A folder that may take six face images: new, empty, or holding only such faces."""
    folder = Path(folder)
    if folder.is_symlink() and not folder.is_dir():
        raise ValueError(f"the output path is a link to no folder: {str(folder)[:80]!r}")
    if folder.exists():
        if not folder.is_dir():
            raise ValueError(f"the output path exists and is not a folder: {str(folder)!r}")
        others = sorted(p.name for p in folder.iterdir() if p.name not in _FACE_FILES)
        if others:
            raise ValueError(
                f"the folder {str(folder)!r} holds other files ({others[0]!r}): give a new "
                "or empty folder, or one holding only face images (px.png ... nz.png) and "
                "sun.json"
            )
    elif not folder.parent.is_dir():
        raise ValueError(
            f"the folder that would hold the faces does not exist: {str(folder.parent)!r}"
        )
    # The set is staged beside the folder (beside its target, through a link).
    target = folder.resolve() if folder.is_symlink() else folder
    check_not_a_mount_point(target, "a face set")
    probe_folder(target)
    return folder


def write_face_set(folder: Path, files: dict) -> None:
    """Write a set of face files whole or not at all: into a staging folder beside
    ``folder``, then swapped into place; an older set stays as it was until then, and
    after a failure. A folder given as a link is written through (its target replaced
    in place, the link kept)."""
    target = folder.resolve() if folder.is_symlink() else folder
    staging = target.parent / temporary_name(target)
    os.mkdir(staging, 0o777)  # as a new folder, the umask applied
    old = None
    try:
        for name, data in files.items():
            with open(staging / name, "wb") as file:
                file.write(data)
                file.flush()
                os.fsync(file.fileno())
        if target.exists():
            old = target.parent / temporary_name(target)
            os.rename(target, old)
        os.rename(staging, target)
    except BaseException:
        if old is not None and not target.exists():
            with contextlib.suppress(OSError):
                os.rename(old, target)
            old = None
        shutil.rmtree(staging, ignore_errors=True)
        raise
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)
