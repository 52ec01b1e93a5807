"""The command line: ``wgpu-skybox snapshot | window | plan | bench``.

A thin layer over the library: it parses and validates, builds a Scene and
RenderSettings, and calls the same render path the library and the tests use.
"""

from __future__ import annotations

import argparse
import math
import re
import sys

from .materials import MATERIAL_CHOICES
from .settings import (
    BAKE_MODES,
    MAX_SUPERSAMPLE,
    MSAA_COUNTS,
    QUANTIZE_MODES,
    SKY_MODES,
    SPHERE_MODES,
    TEXEL_FORMATS,
)

EXIT_USAGE = 2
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
    bands, segments = _pair(text, "48x64")
    if not (2 <= bands <= 4096 and 3 <= segments <= 4096):
        raise argparse.ArgumentTypeError(
            f"expected BANDSxSEGMENTS with 2..4096 bands and 3..4096 segments, got {text!r}"
        )
    return bands, segments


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


def _add_scene_options(parser, *, snapshot: bool) -> None:
    parser.add_argument(
        "--scene", metavar="FILE", help="a TOML scene file (default: the seed's scene)"
    )
    quality = parser.add_argument_group("quality (defaults are the seed's)")
    quality.add_argument(
        "--sky",
        choices=SKY_MODES,
        default="cube",
        help="cube map, or the sky formula per pixel (default cube)",
    )
    quality.add_argument(
        "--sphere",
        choices=SPHERE_MODES,
        default="mesh",
        help="UV-sphere mesh, or a per-pixel ray cast (default mesh)",
    )
    quality.add_argument(
        "--face-size",
        type=_positive_count,
        metavar="N",
        help="cube map face size (default the scene's, 256)",
    )
    quality.add_argument(
        "--texel-format",
        choices=TEXEL_FORMATS,
        default="rgba8unorm",
        help="cube map texel format (default rgba8unorm)",
    )
    quality.add_argument(
        "--quantize",
        choices=QUANTIZE_MODES,
        default="truncate",
        help="how the bake rounds to the format: floor(255 c) as the "
        "seed does (default), or to nearest",
    )
    quality.add_argument(
        "--bake",
        choices=BAKE_MODES,
        default="cpu",
        help="bake the cube map with numpy or a compute shader",
    )
    quality.add_argument(
        "--tessellation",
        type=_tessellation,
        default=(48, 64),
        metavar="BxS",
        help="sphere latitude bands x longitude segments",
    )
    quality.add_argument(
        "--msaa",
        type=_choice_int(MSAA_COUNTS),
        default=1,
        metavar="N",
        help="multisample count, 1 or 4",
    )
    if snapshot:
        quality.add_argument(
            "--supersample",
            type=_positive_count,
            default=1,
            metavar="K",
            help=f"render K x K samples per pixel and average (1..{MAX_SUPERSAMPLE})",
        )


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of every sub-command."""
    parser = argparse.ArgumentParser(
        prog="wgpu-skybox",
        description="A procedural cube-map sky and a mirror sphere, rendered with WebGPU.",
    )
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    snap = commands.add_parser("snapshot", help="render one frame to a PNG file")
    snap.add_argument("out", metavar="OUT.png", help="the PNG file to write")
    snap.add_argument(
        "--size",
        type=_size,
        default=(640, 480),
        metavar="WxH",
        help="image size in pixels (default 640x480)",
    )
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
        help="frame number of the seed's 60 fps clock (t = N / 60)",
    )
    snap.add_argument(
        "--material",
        choices=MATERIAL_CHOICES,
        default=None,
        help="every sphere's metal (default: the scene's; the seed cycles)",
    )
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

    win = commands.add_parser("window", help="open the animated scene in a window")
    win.add_argument(
        "--size",
        type=_size,
        default=(640, 480),
        metavar="WxH",
        help="window size in pixels (default 640x480)",
    )
    win.add_argument(
        "--max-frames", type=_positive_count, default=None, metavar="N", help="close after N frames"
    )
    win.add_argument("--material", choices=MATERIAL_CHOICES, default=None)
    win.add_argument(
        "--realtime", action="store_true", help="animate with the wall clock instead of frames / 60"
    )
    win.add_argument(
        "--screenshot",
        metavar="OUT.png",
        help="with --max-frames: grab the window's last frame from the "
        "screen into OUT.png before closing",
    )
    _add_scene_options(win, snapshot=False)

    plan = commands.add_parser("plan", help="print what the renderer builds for a scene")
    plan.add_argument("--json", action="store_true", help="print the plan as JSON")
    _add_scene_options(plan, snapshot=False)

    bench = commands.add_parser("bench", help="measure speed and accuracy")
    bench.add_argument("which", choices=("speed", "accuracy", "scenes"), nargs="?", default="speed")
    bench.add_argument(
        "--frames", type=_positive_count, default=200, help="frames per timing (speed, scenes)"
    )
    bench.add_argument(
        "--quick", action="store_true", help="accuracy: fewer values per knob (a couple of minutes)"
    )
    bench.add_argument("--json", metavar="OUT.json", help="accuracy: write the rows as JSON")
    bench.add_argument("--plot", metavar="OUT.png", help="accuracy: plot error against time")
    bench.add_argument(
        "--size",
        type=_size,
        default=None,
        metavar="WxH",
        help="accuracy: frame size (default 320x240)",
    )
    return parser


def scene_and_settings(args):
    """The Scene and RenderSettings that the parsed options describe."""
    from .scene import SEED_SCENE
    from .scene_file import load_scene
    from .settings import RenderSettings

    scene = load_scene(args.scene) if args.scene else SEED_SCENE
    if args.face_size is not None:
        if scene.sky is None:
            raise UsageError("--face-size needs a scene with a [sky]")
        scene = scene.with_sky(face_size=args.face_size)
    settings = RenderSettings(
        texel_format=args.texel_format,
        quantize=args.quantize,
        bake=args.bake,
        sphere_bands=args.tessellation[0],
        sphere_segments=args.tessellation[1],
        msaa=args.msaa,
        sky=args.sky,
        sphere=args.sphere,
        supersample=getattr(args, "supersample", 1),
    )
    return scene, settings


def _snapshot(args) -> None:
    from .camera import Camera
    from .offscreen import render
    from .png import check_output_path, write_png
    from .timeline import check_time, frame_time

    check_output_path(args.out)
    time = frame_time(args.frame) if args.frame is not None else (args.time or 0.0)
    time = check_time(time)
    scene, settings = scene_and_settings(args)
    base = scene.camera.at(time)
    camera = Camera(
        eye=args.eye if args.eye is not None else base.eye,
        target=args.target if args.target is not None else base.target,
        fov=args.fov if args.fov is not None else base.fov,
        near=args.near if args.near is not None else base.near,
        far=args.far if args.far is not None else base.far,
    )
    image = render(
        time=time,
        size=args.size,
        camera=camera,
        material=args.material,
        scene=scene,
        settings=settings,
    )
    write_png(args.out, image)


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


def _plan(args) -> None:
    import json

    from .plan import make_plan
    from .sky_cache import cache_path

    plan = make_plan(*scene_and_settings(args))
    data = plan.to_json()
    text = plan.describe()
    if plan.cubemap is not None and plan.cubemap.bake == "cpu":
        path = cache_path(plan.cubemap)
        cached = path is not None and path.is_file()
        data["cubemap"]["cached"] = cached
        if cached:
            text = text.replace("\n", f"\n  (cached: {path}, no bake needed)\n", 1)
    print(json.dumps(data, indent=2) if args.json else text)


def _bench(args) -> None:
    accuracy_only = {
        "--quick": args.quick,
        "--json": args.json,
        "--plot": args.plot,
        "--size": args.size,
    }
    given = [name for name, value in accuracy_only.items() if value]
    if given and args.which != "accuracy":
        verb = "applies" if len(given) == 1 else "apply"
        raise UsageError(f"{', '.join(given)} {verb} only to 'bench accuracy'")
    if args.which == "speed":
        from .bench import run_speed_bench

        run_speed_bench(frames=args.frames)
    elif args.which == "scenes":
        from .bench import run_scene_bench

        run_scene_bench(frames=args.frames)
    else:
        from .accuracy import run_accuracy_bench

        if args.plot is not None or args.json is not None:
            from pathlib import Path

            from .png import check_output_path

            if args.plot is not None:
                check_output_path(args.plot)
            if args.json is not None and not Path(args.json).parent.is_dir():
                raise UsageError(f"the folder of {args.json!r} does not exist")
        run_accuracy_bench(
            quick=args.quick,
            json_path=args.json,
            plot_path=args.plot,
            size=args.size or (320, 240),
        )


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit status (0, or 2 for bad input)."""
    from .gpu import NoGPUError

    parser = build_parser()
    args = parser.parse_args(join_signed_values(list(sys.argv[1:] if argv is None else argv)))
    handler = {"snapshot": _snapshot, "window": _window, "plan": _plan, "bench": _bench}
    try:
        handler[args.command](args)
    except (UsageError, ValueError, NoGPUError) as exc:
        print(f"{parser.prog} {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except OSError as exc:
        print(
            f"{parser.prog} {args.command}: error: {exc.strerror or exc}: "
            f"{exc.filename or ''} (check the path and its permissions)",
            file=sys.stderr,
        )
        return EXIT_USAGE
    except KeyboardInterrupt:
        return 130
    return 0
