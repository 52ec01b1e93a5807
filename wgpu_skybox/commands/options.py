"""What the commands share: option types, option groups and the scene and settings the
options describe. The quality options are made from RenderSettings' field metadata
(settings.knob), so a knob declared there appears here, in --help and in the study.
"""

from __future__ import annotations

import argparse
import math
import re


class UsageError(Exception):
    """Bad input on the command line: reported as ``error: ...`` with exit status 2."""


_MAX_PIXELS_PER_SIDE = 65536


def finite(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return value


def exposure(text: str) -> float | str:
    """--exposure: "auto" (set from the sky's light) or a finite number in the one range
    of scene.check_exposure, said as it says it."""
    from ..model.choices import MAX_EXPOSURE, MIN_EXPOSURE

    if text.strip() == "auto":
        return "auto"
    try:
        value = finite(text)
    except argparse.ArgumentTypeError:
        raise argparse.ArgumentTypeError(
            f'expected "auto" or a finite number, got {text!r}'
        ) from None
    if not MIN_EXPOSURE <= value <= MAX_EXPOSURE:
        raise argparse.ArgumentTypeError(
            f'exposure must lie in {MIN_EXPOSURE:g}..{MAX_EXPOSURE:g} (or be "auto"), not {text!r}'
        )
    return value


def vector(text: str) -> tuple[float, float, float]:
    parts = text.split(",")
    if len(parts) != 3:
        raise argparse.ArgumentTypeError(f"expected X,Y,Z (three numbers), got {text!r}")
    return tuple(finite(p.strip()) for p in parts)


def _pair(text: str, example: str) -> tuple[int, int]:
    match = re.fullmatch(r"\s*(\d+)\s*[xX]\s*(\d+)\s*", text)
    if not match:
        raise argparse.ArgumentTypeError(f"expected two whole numbers like {example}, got {text!r}")
    return int(match[1]), int(match[2])


def size(text: str) -> tuple[int, int]:
    width, height = _pair(text, "640x480")
    if not (1 <= width <= _MAX_PIXELS_PER_SIDE and 1 <= height <= _MAX_PIXELS_PER_SIDE):
        raise argparse.ArgumentTypeError(
            f"width and height must lie in 1..{_MAX_PIXELS_PER_SIDE}, got {text!r}"
        )
    return width, height


def tessellation(text: str) -> tuple[int, int]:
    # The ranges are RenderSettings' to check, once.
    return _pair(text, "48x64")


def count(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected a number >= 0, got {text!r}")
    return value


def positive_count(text: str) -> int:
    value = count(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a number >= 1, got {text!r}")
    return value


def choice_int(choices):
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            value = None
        if value not in choices:
            raise argparse.ArgumentTypeError(
                f"expected one of {', '.join(map(str, choices))}, got {text!r}"
            )
        return value

    return parse


def add_size(parser, what: str, default=(640, 480)) -> None:
    default_text = f"{default[0]}x{default[1]}" if default else "none"
    parser.add_argument(
        "--size",
        type=size,
        default=default,
        metavar="WxH",
        help=f"{what} (default {default_text})",
    )


def add_material(parser, when: str = "") -> None:
    from ..model.choices import MATERIAL_CHOICES

    parser.add_argument(
        "--material",
        choices=MATERIAL_CHOICES,
        default=None,
        help=f"every sphere's metal{when} (default: the scene's; the seed cycles)",
    )


def add_device_options(parser) -> None:
    parser.add_argument(
        "--adapter",
        metavar="TEXT",
        help="the GPU adapter to use: part of its name, backend or type, any case, or "
        "#N, the N-th from 0 in the default order (default: $WGPU_SKYBOX_ADAPTER, else "
        "discrete, then integrated, then CPU)",
    )
    parser.add_argument(
        "--memory-budget",
        type=finite,
        metavar="MIB",
        help="GPU memory (and the host's for recorded draws) a run may use, in MiB "
        "(default: $WGPU_SKYBOX_MEMORY_BUDGET, else half the system memory on a CPU "
        "adapter, else 4096)",
    )


def add_sky_image(parser) -> None:
    parser.add_argument(
        "--sky-image",
        metavar="PATH",
        help="a sky from images instead of the scene's: a folder of six faces "
        "(px/nx/py/ny/pz/nz, posx/negx/..., right/left/top/bottom/front/back), a "
        "cross (4:3 or 3:4) or a panorama (2:1); PNG or JPEG, or HDR as Radiance .hdr "
        "or OpenEXR .exr (default: the scene's sky)",
    )
    atmosphere = parser.add_argument_group("the atmosphere (a physical sky)")
    atmosphere.add_argument(
        "--sky-model",
        choices=("procedural", "atmosphere"),
        help="procedural: the seed's sky; atmosphere: the physical sky, with its own sun "
        "and its defaults (docs/skies.md; default: the scene's)",
    )
    for name, what, default in (
        ("elevation", "degrees above the horizon, -90..90", 30.0),
        ("azimuth", "degrees from -Z towards +X", 0.0),
    ):
        atmosphere.add_argument(
            f"--sun-{name}",
            type=finite,
            metavar="DEG",
            help=f"the atmosphere's sun: {what} (default: the scene's, else {default:g})",
        )


def add_colour_options(parser, what: str, frame: bool = False) -> None:
    from ..model.choices import OUTPUT_COLORS, TONE_MAPS

    colour = parser.add_argument_group("colour")
    colour.add_argument(
        "--tone-map",
        choices=TONE_MAPS,
        help=f"HDR skies (.hdr, .exr) only: how {what} maps their light into [0, 1], "
        "by three.js's operators of these names (default: the scene's, else aces)",
    )
    colour.add_argument(
        "--exposure",
        type=exposure,
        metavar="X",
        help="HDR skies only: the light is multiplied by X (1e-06..1e+06) before the tone "
        "map, or auto: X set on the GPU from the sky's light, EV100 of its mean luminance "
        "(default: the scene's, else 1, and auto for the atmosphere)",
    )
    colour.add_argument(
        "--color",
        choices=OUTPUT_COLORS,
        help="srgb: light computed in linear light, encoded to sRGB on output, as "
        "three.js shows it; seed: the formula's values written as they are (default: "
        "the scene's [output] color, else srgb for image skies and seed otherwise)",
    )
    if frame:  # a frame drawn through the tone map (not export-sky's faces)
        colour.add_argument(
            "--dither",
            choices=("on", "off"),
            help="on: triangular noise of one level either way added before the tone "
            "map's 8-bit write, so smooth gradients show no bands (default: the scene's "
            "[output] dither, else on under --color srgb and off under seed)",
        )


def knobs(command: str | None = None, group=None) -> list:
    """RenderSettings' quality knobs ``command`` offers, of ``group`` when it is given
    (settings.knobs)."""
    from ..model.settings import knobs as declared

    return declared(group, command=command)


def add_knob_option(parser, knob, help: str | None = None) -> None:
    """The option of a quality knob (a RenderSettings field declared with settings.knob):
    ``--name``, typed by its field and choices, with its help (or ``help``) and the
    seed's default."""
    from ..model.settings import SEED_SETTINGS

    meta = knob.metadata
    option = "--" + knob.name.replace("_", "-")
    text = f"{help or meta['help']} (default {getattr(SEED_SETTINGS, knob.name)})"
    if knob.type in (int, "int") and meta["choices"]:
        parser.add_argument(
            option, type=choice_int(meta["choices"]), metavar=meta["metavar"], help=text
        )
    elif knob.type in (int, "int"):
        parser.add_argument(option, type=positive_count, metavar=meta["metavar"], help=text)
    else:
        parser.add_argument(option, choices=meta["choices"], help=text)


def add_quality_options(parser, command: str) -> None:
    """--quality, each knob of RenderSettings as an option, and --face-size and
    --tessellation (which the knobs' fields do not say alone)."""
    from ..model.choices import DEFAULT_FACE_SIZE
    from ..model.settings import QUALITY_PRESETS, SEED_SETTINGS

    quality = parser.add_argument_group("quality (the defaults shown are the seed preset's)")
    quality.add_argument(
        "--quality",
        choices=tuple(QUALITY_PRESETS),
        help="a preset the options below then change: seed (the seed's look) or fine "
        "(antialiased by analysis: filtered checker, covered sun edge, analytic edges "
        "on a ray-cast sphere, rounded texels, reflections at their footprint, rough "
        "metals by the split sum with specular antialiasing; default: seed for the "
        "seed's own scene, fine for every other)",
    )
    for knob in knobs(command):
        add_knob_option(quality, knob)
    quality.add_argument(
        "--face-size",
        type=positive_count,
        metavar="N",
        help=f"cube map face size (default the scene's, {DEFAULT_FACE_SIZE})",
    )
    quality.add_argument(
        "--tessellation",
        type=tessellation,
        metavar="BxS",
        help="the mesh sphere's latitude bands x longitude segments; implies --sphere mesh "
        f"(default {SEED_SETTINGS.sphere_bands}x{SEED_SETTINGS.sphere_segments})",
    )


def add_scene_options(parser, command: str) -> None:
    """The scene, its sky and colour, and the quality options of a command that draws."""
    if command not in ("web", "serve"):  # the page runs on the browser's own adapter
        add_device_options(parser)
    parser.add_argument(
        "--scene", metavar="FILE", help="a TOML scene file (default: the seed's scene)"
    )
    add_sky_image(parser)
    add_colour_options(parser, "the frame shows", frame=True)
    add_quality_options(parser, command)


def scene_and_settings(args):
    """The Scene and RenderSettings that the parsed options describe."""
    from dataclasses import replace

    from ..model.scene import SEED_SCENE
    from ..model.scene_file import load_scene, load_settings
    from ..model.settings import QUALITY_PRESETS, default_quality

    scene = load_scene(args.scene) if args.scene is not None else SEED_SCENE
    file_settings = load_settings(args.scene) if args.scene is not None else {}
    if getattr(args, "sky_image", None) is not None:
        scene = with_sky_image(scene, args.sky_image)
    scene = with_atmosphere_options(scene, args)
    if getattr(args, "color", None) is not None:
        scene = replace(scene, color=args.color)
    if getattr(args, "dither", None) is not None:
        scene = replace(scene, dither=args.dither == "on")
    if getattr(args, "command", None) != "export-sky":  # there it makes the 8-bit file
        sky_changes = {
            key: getattr(args, key)
            for key in ("tone_map", "exposure")
            if getattr(args, key, None) is not None
        }
        if sky_changes:
            if scene.sky is None or not scene.sky.hdr:
                raise UsageError(
                    "--tone-map and --exposure apply to HDR skies (.hdr, .exr, the atmosphere)"
                )
            scene = scene.with_sky(**sky_changes)
    if getattr(args, "face_size", None) is not None:
        if scene.sky is None:
            raise UsageError("--face-size needs a scene with a [sky]")
        scene = scene.with_sky(face_size=args.face_size)
    # An option not given keeps the preset's value (the seed's by default).
    changes = {
        knob.name: getattr(args, knob.name)
        for knob in knobs()
        if getattr(args, knob.name, None) is not None
    }
    if getattr(args, "tessellation", None) is not None:  # a tessellation is the mesh's
        if changes.get("sphere", "mesh") != "mesh":
            raise UsageError("--tessellation is the mesh sphere's: leave out --sphere analytic")
        changes["sphere"] = "mesh"
        changes["sphere_bands"], changes["sphere_segments"] = args.tessellation
    # The preset (the option's, else the file's), then the file's knobs, then the options.
    preset = getattr(args, "quality", None) or file_settings.pop("quality", None)
    preset = preset or default_quality(scene)  # "fine" for every scene but the seed's
    file_settings.pop("quality", None)
    base = replace(QUALITY_PRESETS[preset], **file_settings)
    settings = replace(base, **changes)
    check_given_knobs(scene, settings, changes, file_settings, args.scene)
    return scene, settings


def check_given_knobs(scene, settings, options: dict, file_keys, path) -> None:
    """A knob given (as an option, else in the scene's [settings]) that does not apply to
    the scene's sky is an error, even at its default: here what was given is known. A
    preset's values are not given (settings.check_knobs_apply takes them)."""
    import json

    from ..model.settings import SKY_KNOBS, knob_applies_to, knob_conflict, sky_kind

    kind = sky_kind(scene.sky)
    for name in SKY_KNOBS:
        if name not in options and name not in file_keys:
            continue
        value = getattr(settings, name)
        conflict = knob_conflict(kind, name, value)
        if conflict is None:
            continue
        taken, why = conflict
        if name in options:
            option = "--" + name.replace("_", "-")
            asked, fix = f"{option} {value}", f"leave out {option}"
            if len(taken) > 1:
                fix = f"give {option} {' or '.join(map(str, taken))}, or {fix}"
            elif knob_applies_to(name) == "the atmosphere" and kind != "image":
                fix += ", or add --sky-model atmosphere"
        else:
            asked = f"{path}: [settings] {name} = {json.dumps(value)}"
            fix = "leave it out of [settings]"
            if len(taken) > 1:
                fix = f"give {' or '.join(map(json.dumps, taken))}, or {fix}"
        raise UsageError(f"{asked} applies to {knob_applies_to(name)}; {why}: {fix}")


def with_atmosphere_options(scene, args):
    """The scene with --sky-model, --sun-elevation and --sun-azimuth applied."""
    from dataclasses import replace

    from ..model.scene import Sky

    model = getattr(args, "sky_model", None)
    if model is not None and (scene.sky is None or scene.sky.model != model):
        if getattr(args, "sky_image", None) is not None:
            raise UsageError("--sky-model makes the sky: leave out --sky-image")
        face_size = scene.sky.face_size if scene.sky is not None else None
        scene = replace(scene, sky=Sky(model=model, face_size=face_size))
    sun = {
        f"sun_{name}": getattr(args, f"sun_{name}")
        for name in ("elevation", "azimuth")
        if getattr(args, f"sun_{name}", None) is not None
    }
    if sun:
        if scene.sky is None or scene.sky.model != "atmosphere":
            option = "--" + next(iter(sun)).replace("_", "-")
            raise UsageError(
                f"{option} moves the atmosphere's sun: add --sky-model atmosphere, or use a "
                'scene whose [sky] has model = "atmosphere"'
            )
        scene = scene.with_sky(atmosphere=scene.sky.atmosphere.with_sun_at(**sun))
    return scene


def with_sky_image(scene, path: str):
    """The scene with its sky made from the images at ``path`` (a folder or a file)."""
    from dataclasses import replace
    from pathlib import Path

    from ..model.scene import Sky

    if path == "":
        raise UsageError("--sky-image needs a path: a folder of six faces, a cross or a panorama")
    sky = Sky(faces=path) if Path(path).is_dir() else Sky(image=path)
    return replace(scene, sky=sky)


def camera_of(args, scene):
    """The camera at a time: the scene's, with the options' eye, target and projection."""
    from ..model.camera import Camera

    def at(time: float) -> Camera:
        base = scene.camera.at(time)
        return Camera(
            eye=args.eye if args.eye is not None else base.eye,
            target=args.target if args.target is not None else base.target,
            fov=args.fov if args.fov is not None else base.fov,
            near=args.near if args.near is not None else base.near,
            far=args.far if args.far is not None else base.far,
        )

    at(0.0)  # a bad combination fails before any frame renders
    return at
