"""The command line: ``wgpu-skybox snapshot | window | video | web | serve | export-sky |
plan | bench``.

A thin layer over the library: it parses and validates, builds a Scene and
RenderSettings, and calls the same render path the library and the tests use.
This module imports only the standard library at the top, so that an interrupt
during start-up (numpy, wgpu) is handled like any other: exit 130, no traceback.
"""

from __future__ import annotations

import argparse
import math
import os
import re
import sys

from .interrupts import Interrupted, ignore_late_signals, install_signal_handlers, settle
from .messages import shown_path

EXIT_USAGE = 2
EXIT_BROKEN_PIPE = 128 + 13  # what a shell reports for a tool killed by SIGPIPE
_MAX_PIXELS_PER_SIDE = 65536
# Options whose value may begin with a minus sign (``--eye -3,1,2``).
_SIGNED_OPTIONS = {"--eye", "--target", "--time", "--near", "--far", "--fov", "--frame"}
_NUMBER_LIST = re.compile(r"^-[\d.]")


class UsageError(Exception):
    """Bad input on the command line: reported as ``error: ...`` with exit status 2."""


def _finite(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return value


def _vector(text: str) -> tuple[float, float, float]:
    parts = text.split(",")
    if len(parts) != 3:
        raise argparse.ArgumentTypeError(f"expected X,Y,Z (three numbers), got {text!r}")
    return tuple(_finite(p.strip()) for p in parts)


def _pair(text: str, example: str) -> tuple[int, int]:
    match = re.fullmatch(r"\s*(\d+)\s*[xX]\s*(\d+)\s*", text)
    if not match:
        raise argparse.ArgumentTypeError(f"expected two whole numbers like {example}, got {text!r}")
    return int(match[1]), int(match[2])


def _size(text: str) -> tuple[int, int]:
    width, height = _pair(text, "640x480")
    if not (1 <= width <= _MAX_PIXELS_PER_SIDE and 1 <= height <= _MAX_PIXELS_PER_SIDE):
        raise argparse.ArgumentTypeError(f"width and height must be at least 1, got {text!r}")
    return width, height


def _tessellation(text: str) -> tuple[int, int]:
    # The ranges are RenderSettings' to check, once.
    return _pair(text, "48x64")


def _count(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected a number >= 0, got {text!r}")
    return value


def _positive_count(text: str) -> int:
    value = _count(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a number >= 1, got {text!r}")
    return value


def _choice_int(choices):
    def parse(text: str) -> int:
        value = _count(text)
        if value not in choices:
            raise argparse.ArgumentTypeError(
                f"expected one of {', '.join(map(str, choices))}, got {text!r}"
            )
        return value

    return parse


def join_signed_values(argv: list[str]) -> list[str]:
    """Turn ``--eye -3,1,2`` into ``--eye=-3,1,2`` so argparse does not read an option."""
    out: list[str] = []
    i = 0
    while i < len(argv):
        token = argv[i]
        if token in _SIGNED_OPTIONS and i + 1 < len(argv) and _NUMBER_LIST.match(argv[i + 1]):
            out.append(f"{token}={argv[i + 1]}")
            i += 2
        else:
            out.append(token)
            i += 1
    return out


def _add_size(parser, what: str, default=(640, 480)) -> None:
    default_text = f"{default[0]}x{default[1]}" if default else "none"
    parser.add_argument(
        "--size",
        type=_size,
        default=default,
        metavar="WxH",
        help=f"{what} (default {default_text})",
    )


def _add_material(parser, when: str = "") -> None:
    from .materials import MATERIAL_CHOICES

    parser.add_argument(
        "--material",
        choices=MATERIAL_CHOICES,
        default=None,
        help=f"every sphere's metal{when} (default: the scene's; the seed cycles)",
    )


def _add_device_options(parser) -> None:
    parser.add_argument(
        "--adapter",
        metavar="TEXT",
        help="the GPU adapter to use: part of its name, backend or type, any case "
        "(default: $WGPU_SKYBOX_ADAPTER, else discrete, then integrated, then CPU)",
    )
    parser.add_argument(
        "--memory-budget",
        type=_finite,
        metavar="MIB",
        help="GPU memory a run may use, in MiB (default: $WGPU_SKYBOX_MEMORY_BUDGET, "
        "else half the system memory on a CPU adapter, else 4096)",
    )


def _add_sky_image(parser) -> None:
    parser.add_argument(
        "--sky-image",
        metavar="PATH",
        help="a sky from images instead of the scene's: a folder of six faces "
        "(px/nx/py/ny/pz/nz, posx/negx/..., right/left/top/bottom/front/back), a "
        "cross (4:3 or 3:4) or a panorama (2:1); PNG or JPEG, or HDR as Radiance .hdr "
        "or OpenEXR .exr (default: the scene's sky)",
    )


def _add_colour_options(parser, what: str) -> None:
    from .scene import OUTPUT_COLORS, TONE_MAPS

    colour = parser.add_argument_group("colour")
    colour.add_argument(
        "--tone-map",
        choices=TONE_MAPS,
        help=f"HDR skies (.hdr, .exr) only: how {what} maps their light into [0, 1], "
        "by three.js's operators of these names (default: the scene's, else aces)",
    )
    colour.add_argument(
        "--exposure",
        type=_finite,
        metavar="X",
        help="HDR skies only: the light is multiplied by X before the tone map "
        "(default: the scene's, else 1)",
    )
    colour.add_argument(
        "--color",
        choices=OUTPUT_COLORS,
        help="srgb: light computed in linear light, encoded to sRGB on output, as "
        "three.js shows it; seed: the formula's values written as they are (default: "
        "the scene's [output] color, else srgb for image skies and seed otherwise)",
    )


def _add_export_options(parser) -> None:
    """What changes an exported sky: where it comes from and how it is made, and the
    tone map of an 8-bit file of an HDR sky; nothing about the frame."""
    from .settings import BAKE_MODES, QUANTIZE_MODES, SEED_SETTINGS, SUN_EDGE_MODES, TEXEL_FORMATS
    from .sky_export import IMAGE_FORMATS

    seed = SEED_SETTINGS
    _add_device_options(parser)
    parser.add_argument("--scene", metavar="FILE", help="a TOML scene file (default: the seed's)")
    _add_sky_image(parser)
    parser.add_argument(
        "--image-format",
        choices=IMAGE_FORMATS,
        help="--layout faces: the face files' format (default png for an 8-bit sky, exr "
        "for a float one); a cross or panorama takes OUT's suffix",
    )
    _add_colour_options(parser, "an 8-bit PNG of the sky")
    sky = parser.add_argument_group("the procedural sky's bake (defaults are the seed's)")
    sky.add_argument(
        "--texel-format",
        choices=TEXEL_FORMATS,
        help="the cube's texel format; a float one exports as .exr or .hdr, and for "
        f"HDR images rgba32float keeps values beyond half floats (default {seed.texel_format})",
    )
    sky.add_argument(
        "--quantize",
        choices=QUANTIZE_MODES,
        help=f"how the bake rounds to the format (default {seed.quantize})",
    )
    sky.add_argument(
        "--bake",
        choices=BAKE_MODES,
        help=f"bake with numpy or a compute shader (default {seed.bake})",
    )
    sky.add_argument(
        "--sun-edge",
        choices=SUN_EDGE_MODES,
        help=f"the sun disc's edge as a step, or its share of each texel (default {seed.sun_edge})",
    )


def _add_scene_options(parser, *, snapshot: bool, web: bool = False) -> None:
    from .scene import SEED_SCENE
    from .settings import (
        BAKE_MODES,
        CHECKER_MODES,
        EDGE_MODES,
        MAX_SUPERSAMPLE,
        MSAA_COUNTS,
        MSAA_SHADING_MODES,
        QUALITY_PRESETS,
        QUANTIZE_MODES,
        SEED_SETTINGS,
        SKY_MODES,
        SPHERE_MODES,
        SUN_EDGE_MODES,
        TEXEL_FORMATS,
    )

    seed = SEED_SETTINGS
    if not web:  # the page runs on the browser's own adapter
        _add_device_options(parser)
    parser.add_argument(
        "--scene", metavar="FILE", help="a TOML scene file (default: the seed's scene)"
    )
    if not web:  # the page bakes the procedural sky
        _add_sky_image(parser)
        _add_colour_options(parser, "the frame shows")
    quality = parser.add_argument_group("quality (defaults are the seed's)")
    quality.add_argument(
        "--quality",
        choices=tuple(QUALITY_PRESETS),
        help="a preset the options below then change: seed (the default look) or fine "
        "(antialiased by analysis: filtered checker, covered sun edge, analytic edges "
        "on a ray-cast sphere, rounded texels; default seed)",
    )
    quality.add_argument(
        "--checker",
        choices=CHECKER_MODES,
        help=f"the floor's cells at the pixel centre, or averaged over the pixel "
        f"(default {seed.checker})",
    )
    quality.add_argument(
        "--sun-edge",
        choices=SUN_EDGE_MODES,
        help=f"the sun disc's edge as a step, or its share of each texel or pixel "
        f"(default {seed.sun_edge})",
    )
    quality.add_argument(
        "--edges",
        choices=EDGE_MODES,
        help="silhouettes (the floor's border, ray-cast spheres) as they fall on pixel "
        f"centres, or by their share of each pixel (default {seed.edges})",
    )
    quality.add_argument(
        "--prefilter-samples",
        type=_positive_count,
        metavar="N",
        help="GGX samples a texel of the sky's mips for rough metals "
        f"(default {seed.prefilter_samples})",
    )
    quality.add_argument(
        "--msaa-shading",
        choices=MSAA_SHADING_MODES,
        help=f"with --msaa 4: shade the floor per sample, or once a pixel "
        f"(default {seed.msaa_shading})",
    )
    quality.add_argument(
        "--sky",
        choices=SKY_MODES,
        help=f"cube map, or the sky formula per pixel (default {seed.sky})",
    )
    quality.add_argument(
        "--sphere",
        choices=SPHERE_MODES,
        help="a per-pixel ray cast of the exact sphere, or the seed's UV-sphere mesh "
        f"(default {seed.sphere})",
    )
    quality.add_argument(
        "--face-size",
        type=_positive_count,
        metavar="N",
        help=f"cube map face size (default the scene's, {SEED_SCENE.sky.face_size})",
    )
    quality.add_argument(
        "--texel-format",
        choices=TEXEL_FORMATS,
        help=f"cube map texel format (default {seed.texel_format})",
    )
    quality.add_argument(
        "--quantize",
        choices=QUANTIZE_MODES,
        help="how the bake rounds to the format: floor(255 c) as the seed does, or to "
        f"nearest (default {seed.quantize})",
    )
    if not web:  # the page always bakes with the compute shader
        quality.add_argument(
            "--bake",
            choices=BAKE_MODES,
            help=f"bake the cube map with numpy or a compute shader (default {seed.bake})",
        )
    quality.add_argument(
        "--tessellation",
        type=_tessellation,
        metavar="BxS",
        help="the mesh sphere's latitude bands x longitude segments; implies --sphere mesh "
        f"(default {seed.sphere_bands}x{seed.sphere_segments})",
    )
    quality.add_argument(
        "--msaa",
        type=_choice_int(MSAA_COUNTS),
        metavar="N",
        help=f"multisample count, 1 or 4 (default {seed.msaa})",
    )
    if snapshot:
        quality.add_argument(
            "--supersample",
            type=_positive_count,
            metavar="K",
            help=f"render K x K samples per pixel and average (1..{MAX_SUPERSAMPLE}, "
            f"default {seed.supersample})",
        )


WINDOW_CONTROLS = """\
keys and mouse in the window:
  1 2 3 4     chrome, gold, copper, steel
  C           back to the metal cycle
  Space       pause or resume (the title says "paused"; a still scene's says "still")
  R           reset the camera to the scene's
  F12         save the current frame as wgpu-skybox-frame-NNNNNN.png in the working folder
              (the same frame saved again: -2, -3, ... before .png)
  Esc         quit (as does closing the window)
  left-drag   orbit the camera around its target
  wheel       zoom: up (away from you) zooms in, down zooms out
"""


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of every sub-command."""

    parser = argparse.ArgumentParser(
        prog="wgpu-skybox",
        description="A procedural cube-map sky and a mirror sphere, rendered with WebGPU.",
    )
    parser.add_argument(
        "--version",
        action="store_true",
        help="print the version of wgpu-skybox and wgpu, and the adapter that would be used",
    )
    parser.add_argument(
        "--adapter",
        metavar="TEXT",
        help="with --version: the adapter choice to report (as on every command)",
    )
    commands = parser.add_subparsers(dest="command", metavar="COMMAND")

    snap = commands.add_parser("snapshot", help="render one frame to a PNG file")
    snap.add_argument(
        "out", metavar="OUT.png", help="the PNG file to write (with --frames: a name pattern)"
    )
    _add_size(snap, "image size in pixels")
    when = snap.add_mutually_exclusive_group()
    when.add_argument(
        "--time",
        type=_finite,
        default=None,
        metavar="T",
        help="seconds since the start (default 0)",
    )
    when.add_argument(
        "--frame",
        type=_count,
        default=None,
        metavar="N",
        help="frame number of the seed's 60 fps clock, t = N / 60 (default: --time)",
    )
    when.add_argument(
        "--frames",
        metavar="A:B",
        help="render frames A to B - 1 in one run into OUT, a name with one frame-number "
        "field such as out_%%04d.png (default: one frame)",
    )
    _add_material(snap)
    snap.add_argument(
        "--eye",
        type=_vector,
        metavar="X,Y,Z",
        help="camera position (default: the scene's, the seed's orbit)",
    )
    snap.add_argument(
        "--target",
        type=_vector,
        metavar="X,Y,Z",
        help="look-at point (default: the scene's, 0,0.9,0)",
    )
    snap.add_argument(
        "--fov", type=_finite, metavar="DEG", help="vertical field of view in degrees (default 70)"
    )
    snap.add_argument("--near", type=_finite, metavar="N", help="near plane (default 0.1)")
    snap.add_argument("--far", type=_finite, metavar="F", help="far plane (default 50)")
    _add_scene_options(snap, snapshot=True)

    win = commands.add_parser(
        "window",
        help="open the animated scene in a window",
        epilog=WINDOW_CONTROLS,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    _add_size(win, "window size in pixels")
    win.add_argument(
        "--max-frames",
        type=_positive_count,
        default=None,
        metavar="N",
        help="close after N frames (default: run until closed)",
    )
    _add_material(win, " at the start")
    win.add_argument(
        "--realtime", action="store_true", help="animate with the wall clock instead of frames / 60"
    )
    win.add_argument(
        "--screenshot",
        metavar="OUT.png",
        help="with --max-frames: grab the window's last frame from the "
        "screen into OUT.png before closing (default: none)",
    )
    _add_scene_options(win, snapshot=False)

    video = commands.add_parser(
        "video", help="write the animation as an MP4 (needs the [video] extra)"
    )
    video.add_argument("out", metavar="OUT.mp4", help="the MP4 file to write")
    video.add_argument(
        "--seconds",
        type=_finite,
        required=True,
        metavar="S",
        help="how long: frames 0 .. 60 S - 1 of the seed's 60 fps clock (no default)",
    )
    _add_size(video, "frame size in pixels, even unless --lossless")
    _add_material(video)
    video.add_argument(
        "--lossless",
        action="store_true",
        help="keep every RGB value exactly (libx264rgb, crf 0; default H.264 yuv420p)",
    )
    _add_scene_options(video, snapshot=False)

    web = commands.add_parser(
        "web",
        help="write the scene as a static web site (WebGPU in the browser)",
        description="Write a static site drawing the scene with the same WGSL in a browser "
        "with WebGPU: index.html, skybox.js, shaders/*.wgsl and scene.json. Serve the "
        "folder with any static web server, or use 'wgpu-skybox serve'.",
    )
    web.add_argument(
        "outdir", metavar="OUTDIR", help="a new or empty folder, or a site written before"
    )
    _add_scene_options(web, snapshot=False, web=True)

    serve = commands.add_parser(
        "serve",
        help="serve the scene's web site on 127.0.0.1 until Ctrl-C",
        description="Write the scene's site into a temporary folder and serve it on "
        "127.0.0.1 only; Ctrl-C stops the server and removes the folder.",
    )
    serve.add_argument(
        "--port",
        type=_count,
        default=None,
        metavar="N",
        help="the port (default 8765; 0 takes any free port)",
    )
    _add_scene_options(serve, snapshot=False, web=True)

    from .sky_export import EXPORT_LAYOUTS

    export = commands.add_parser(
        "export-sky",
        help="write the sky as images (six faces, a cross or a panorama)",
        description="Write the scene's sky, the procedural one included, as images in "
        "three.js's orientation, so it can be used in other tools and loaded back.",
    )
    export.add_argument(
        "out",
        metavar="OUT",
        help="a folder for faces, else a .png, .exr or .hdr file (cross, equirect)",
    )
    export.add_argument(
        "--layout",
        choices=EXPORT_LAYOUTS,
        required=True,
        help="six face images, a 4:3 cross, or a 2:1 panorama four faces wide (no default)",
    )
    export.add_argument(
        "--size",
        type=_positive_count,
        metavar="N",
        help="the face size (default the sky's own; a panorama is 4N x 2N)",
    )
    _add_export_options(export)

    plan = commands.add_parser("plan", help="print what the renderer builds for a scene")
    plan.add_argument("--json", action="store_true", help="print the plan as JSON (default text)")
    _add_size(plan, "the frame size the memory estimate is for")
    _add_scene_options(plan, snapshot=False)

    bench = commands.add_parser("bench", help="measure speed and accuracy")
    bench.add_argument(
        "which",
        choices=("speed", "accuracy", "scenes"),
        nargs="?",
        default="speed",
        help="speed (the default when none is named): frame, bake and start-up times; "
        "scenes: the cost of each scene effect; accuracy: error against time per setting",
    )
    bench.add_argument(
        "--frames",
        type=_positive_count,
        default=200,
        help="frames per timing (speed, scenes; default 200)",
    )
    bench.add_argument(
        "--quick",
        action="store_true",
        help="accuracy: fewer values per knob (about 5 s here, against 12 s for the full study)",
    )
    bench.add_argument("--json", metavar="OUT.json", help="write the rows as JSON (default: none)")
    bench.add_argument(
        "--peer",
        action="store_true",
        help="speed: pygfx drawing the same scene shape, side by side (needs the [peer] extra)",
    )
    bench.add_argument(
        "--plot", metavar="OUT.png", help="accuracy: plot error against time (default: none)"
    )
    bench.add_argument(
        "--size",
        type=_size,
        default=None,
        metavar="WxH",
        help="accuracy: frame size (default 320x240)",
    )
    _add_device_options(bench)
    return parser


# option -> RenderSettings field; an option not given keeps SEED_SETTINGS' value.
_SETTING_OPTIONS = {
    "texel_format": "texel_format",
    "quantize": "quantize",
    "bake": "bake",
    "msaa": "msaa",
    "sky": "sky",
    "sphere": "sphere",
    "supersample": "supersample",
    "checker": "checker",
    "sun_edge": "sun_edge",
    "msaa_shading": "msaa_shading",
    "edges": "edges",
    "prefilter_samples": "prefilter_samples",
}


def scene_and_settings(args):
    """The Scene and RenderSettings that the parsed options describe."""
    from dataclasses import replace

    from .scene import SEED_SCENE
    from .scene_file import load_scene
    from .settings import QUALITY_PRESETS

    scene = load_scene(args.scene) if args.scene is not None else SEED_SCENE
    if getattr(args, "sky_image", None) is not None:
        scene = _with_sky_image(scene, args.sky_image)
    if getattr(args, "color", None) is not None:
        scene = replace(scene, color=args.color)
    if getattr(args, "command", None) != "export-sky":  # there it makes the 8-bit file
        sky_changes = {
            key: getattr(args, key)
            for key in ("tone_map", "exposure")
            if getattr(args, key, None) is not None
        }
        if sky_changes:
            if scene.sky is None or not scene.sky.hdr:
                raise UsageError("--tone-map and --exposure apply to HDR skies (.hdr, .exr)")
            scene = scene.with_sky(**sky_changes)
    if getattr(args, "face_size", None) is not None:
        if scene.sky is None:
            raise UsageError("--face-size needs a scene with a [sky]")
        scene = scene.with_sky(face_size=args.face_size)
    changes = {
        field: getattr(args, option)
        for option, field in _SETTING_OPTIONS.items()
        if getattr(args, option, None) is not None
    }
    if getattr(args, "tessellation", None) is not None:  # a tessellation is the mesh's
        if changes.get("sphere", "mesh") != "mesh":
            raise UsageError("--tessellation is the mesh sphere's: leave out --sphere analytic")
        changes["sphere"] = "mesh"
        changes["sphere_bands"], changes["sphere_segments"] = args.tessellation
    base = QUALITY_PRESETS[getattr(args, "quality", None) or "seed"]
    return scene, replace(base, **changes)


def _with_sky_image(scene, path: str):
    """The scene with its sky made from the images at ``path`` (a folder or a file)."""
    from dataclasses import replace
    from pathlib import Path

    from .scene import Sky

    if path == "":
        raise UsageError("--sky-image needs a path: a folder of six faces, a cross or a panorama")
    sky = Sky(faces=path) if Path(path).is_dir() else Sky(image=path)
    return replace(scene, sky=sky)


def _export_sky(args) -> None:
    from .sky_export import export_sky

    scene, settings = scene_and_settings(args)
    if args.size is not None:
        if scene.sky is None:
            raise UsageError("--size needs a scene with a sky")
        scene = scene.with_sky(face_size=args.size)
    written = export_sky(
        args.out,
        args.layout,
        scene,
        settings,
        image_format=args.image_format,
        tone_map=args.tone_map,
        exposure=1.0 if args.exposure is None else args.exposure,
    )
    print(f"wrote {', '.join(map(shown_path, written))}")


def _snapshot(args) -> None:
    from .offscreen import render
    from .png import check_output_path, write_png
    from .timeline import check_time, frame_time

    if args.frames is not None:
        return _snapshot_frames(args)
    check_output_path(args.out)
    time = frame_time(args.frame) if args.frame is not None else (args.time or 0.0)
    time = check_time(time)
    scene, settings = scene_and_settings(args)
    image = render(
        time=time,
        size=args.size,
        camera=_camera_of(args, scene)(time),
        material=args.material,
        scene=scene,
        settings=settings,
    )
    write_png(args.out, image)


def _camera_of(args, scene):
    """The camera at a time: the scene's, with the options' eye, target and projection."""
    from .camera import Camera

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


def _snapshot_frames(args) -> None:
    from .frames import frame_paths, parse_frame_range, write_frames

    frames = parse_frame_range(args.frames)
    frame_paths(args.out, frames)  # the names are checked before anything renders
    scene, settings = scene_and_settings(args)
    write_frames(
        args.out,
        frames,
        progress=sys.stderr.isatty(),
        size=args.size,
        camera=_camera_of(args, scene),
        material=args.material,
        scene=scene,
        settings=settings,
    )


def _video(args) -> None:
    from .atomic_file import check_output_path
    from .video import write_video

    check_output_path(args.out, ".mp4")
    scene, settings = scene_and_settings(args)
    write_video(
        args.out,
        args.seconds,
        args.size,
        lossless=args.lossless,
        material=args.material,
        scene=scene,
        settings=settings,
    )


def _window(args) -> None:
    from .window import run_window

    if args.screenshot is not None:
        from .png import check_output_path

        if args.max_frames is None:
            raise UsageError("--screenshot needs --max-frames N")
        check_output_path(args.screenshot)
    scene, settings = scene_and_settings(args)
    run_window(
        size=args.size,
        material=args.material,
        max_frames=args.max_frames,
        realtime=args.realtime,
        screenshot=args.screenshot,
        scene=scene,
        settings=settings,
    )


def _web(args) -> None:
    from .web import write_site

    folder = write_site(args.outdir, *scene_and_settings(args))
    print(f"wrote the site to {shown_path(folder)}: serve that folder and open index.html")


def _serve(args) -> None:
    import tempfile

    from .web import write_site
    from .web_server import DEFAULT_PORT, check_port, serve_site

    port = check_port(DEFAULT_PORT if args.port is None else args.port)
    scene, settings = scene_and_settings(args)
    with tempfile.TemporaryDirectory(prefix="wgpu-skybox-site-") as folder:
        site = write_site(f"{folder}/site", scene, settings)
        serve_site(site, port, announce=lambda line: print(line, flush=True))


def _plan(args) -> None:
    import json

    from .plan import make_plan
    from .sky_cache import cache_path, is_cached

    plan = make_plan(*scene_and_settings(args))
    data = plan.to_json()
    data["memory_bytes"] = plan.memory_bytes(args.size)
    text = plan.describe() + "\n" + plan.describe_memory(args.size)
    if plan.cubemap is not None and plan.cubemap.bake == "cpu":
        cached = is_cached(plan.cubemap)
        data["cubemap"]["cached"] = cached
        if cached:
            path = cache_path(plan.cubemap)
            text = text.replace("\n", f"\n  (cached: {path}, no bake needed)\n", 1)
    print(json.dumps(data, indent=2) if args.json else text)


def _bench(args) -> None:
    from .atomic_file import check_output_path

    accuracy_only = {"--quick": args.quick, "--plot": args.plot, "--size": args.size}
    given = [name for name, value in accuracy_only.items() if value]
    if given and args.which != "accuracy":
        verb = "applies" if len(given) == 1 else "apply"
        raise UsageError(f"{', '.join(given)} {verb} only to 'bench accuracy'")
    if args.peer and args.which != "speed":
        raise UsageError("--peer applies only to 'bench speed'")
    # Outputs are checked before any work, not after it.
    if args.plot is not None:
        check_output_path(args.plot, ".png")
    if args.json is not None:
        check_output_path(args.json, ".json")
    if args.which == "speed":
        from .bench.speed import run_speed_bench

        run_speed_bench(frames=args.frames, json_path=args.json, peer=args.peer)
    elif args.which == "scenes":
        from .bench.scenes import run_scene_bench

        run_scene_bench(frames=args.frames, json_path=args.json)
    else:
        from .bench.accuracy import run_accuracy_bench

        run_accuracy_bench(
            quick=args.quick,
            json_path=args.json,
            plot_path=args.plot,
            size=args.size or (320, 240),
        )


def _version(args) -> None:
    import wgpu

    from . import __version__
    from .gpu import adapter_name, choose_adapter, list_adapters, wanted_adapter

    wanted = args.adapter if args.adapter is not None else wanted_adapter()
    adapter = adapter_name(choose_adapter(list_adapters(), wanted))
    print(f"wgpu-skybox {__version__}\nwgpu {wgpu.__version__}\nadapter: {adapter}")


def _gpu_failure(exc: Exception) -> str | None:
    """The message for an allocation or device failure, or None for anything else."""
    if isinstance(exc, MemoryError):
        return "not enough memory: use smaller sizes (--size, --face-size, probe sizes)"
    wgpu = sys.modules.get("wgpu")
    if wgpu is not None and isinstance(exc, wgpu.GPUError):
        first = str(exc).strip().splitlines()[-1].strip() if str(exc).strip() else ""
        return (
            f"the GPU refused the work ({first or type(exc).__name__}): use smaller "
            "sizes, a lower --msaa or --memory-budget, or another --adapter"
        )
    return None


def _report(prog: str, command: str | None, message: str) -> int:
    from .messages import printable

    where = f"{prog} {command}" if command else prog
    # One line, whatever the message quotes (a path holding a newline, bytes that are
    # not UTF-8): escaped here, as a last guard behind the messages' own quoting.
    print(f"{where}: error: {printable(message)}", file=sys.stderr)
    return EXIT_USAGE


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit status (0, or 2 for bad input).

    Ctrl-C exits with 130, SIGTERM and SIGHUP with 128 + the signal, a closed
    standard output (``| head``) with 141, each without a traceback.
    """
    command = None
    try:
        install_signal_handlers()
        parser = build_parser()
        args = parser.parse_args(join_signed_values(list(sys.argv[1:] if argv is None else argv)))
        command = args.command
        status = _run(parser, args)
    except KeyboardInterrupt:
        status = 130
    except Interrupted as stop:
        status = 128 + stop.signum
    except BrokenPipeError:
        # The reader has gone: say nothing more, and keep Python's exit-time flush
        # of stdout from raising again.
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        status = EXIT_BROKEN_PIPE
    except (UsageError, ValueError) as exc:
        status = _report("wgpu-skybox", command, str(exc))
    held = settle()  # a signal that came inside a wgpu callback and is still held
    if argv is None:  # the program itself (not a call from Python): only teardown is left
        ignore_late_signals()
    return 128 + held if held is not None else status


def _run(parser, args) -> int:
    from .gpu import NoGPUError, prefer_adapter
    from .memory import set_budget

    if args.version:
        try:
            _version(args)
        except NoGPUError as exc:
            return _report(parser.prog, None, str(exc))
        return 0
    if args.command is None:
        parser.print_help()
        return 0
    if args.adapter is not None:
        prefer_adapter(args.adapter)
    if getattr(args, "memory_budget", None) is not None:
        set_budget(args.memory_budget)
    handler = {
        "snapshot": _snapshot,
        "window": _window,
        "video": _video,
        "plan": _plan,
        "bench": _bench,
        "web": _web,
        "serve": _serve,
        "export-sky": _export_sky,
    }
    try:
        handler[args.command](args)
    except (UsageError, ValueError, NoGPUError) as exc:
        return _report(parser.prog, args.command, str(exc))
    except OSError as exc:
        if isinstance(exc, BrokenPipeError):
            raise
        name = f": {shown_path(exc.filename)}" if exc.filename else ""
        return _report(
            parser.prog,
            args.command,
            f"{exc.strerror or exc}{name} (check the path, its permissions and free space)",
        )
    except Exception as exc:
        message = _gpu_failure(exc)
        if message is None:
            raise
        return _report(parser.prog, args.command, message)
    return 0
