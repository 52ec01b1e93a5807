"""The command line: ``wgpu-skybox snapshot | window | bench``, a thin layer over the library."""

from __future__ import annotations

import argparse
import math
import re
import sys

from .camera import DEFAULT_FAR, DEFAULT_FOV, DEFAULT_NEAR, ORBIT_TARGET, Camera
from .materials import MATERIAL_CHOICES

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


def _size(text: str) -> tuple[int, int]:
    match = re.fullmatch(r"\s*(\d+)\s*[xX]\s*(\d+)\s*", text)
    if not match:
        raise argparse.ArgumentTypeError(f"expected WIDTHxHEIGHT like 640x480, got {text!r}")
    width, height = int(match[1]), int(match[2])
    if not (1 <= width <= _MAX_PIXELS_PER_SIDE and 1 <= height <= _MAX_PIXELS_PER_SIDE):
        raise argparse.ArgumentTypeError(f"width and height must be at least 1, got {text!r}")
    return width, height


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


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of every sub-command."""
    parser = argparse.ArgumentParser(
        prog="wgpu-skybox",
        description="A procedural cube-map sky and a mirror sphere, rendered with WebGPU.",
    )
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    snap = commands.add_parser("snapshot", help="render one frame to a PNG file")
    snap.add_argument("out", metavar="OUT.png", help="the PNG file to write")
    snap.add_argument("--size", type=_size, default=(640, 480), metavar="WxH")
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
    snap.add_argument("--material", choices=MATERIAL_CHOICES, default="cycle")
    snap.add_argument(
        "--eye",
        type=_vector,
        metavar="X,Y,Z",
        help="camera position (default: the scripted orbit)",
    )
    snap.add_argument(
        "--target",
        type=_vector,
        metavar="X,Y,Z",
        help=f"look-at point (default {','.join(map(str, ORBIT_TARGET))})",
    )
    snap.add_argument(
        "--fov",
        type=_finite,
        default=DEFAULT_FOV,
        metavar="DEG",
        help="vertical field of view in degrees (default 70)",
    )
    snap.add_argument("--near", type=_finite, default=DEFAULT_NEAR, metavar="N")
    snap.add_argument("--far", type=_finite, default=DEFAULT_FAR, metavar="F")

    win = commands.add_parser("window", help="open the animated scene in a window")
    win.add_argument("--size", type=_size, default=(640, 480), metavar="WxH")
    win.add_argument(
        "--max-frames",
        type=_positive_count,
        default=None,
        metavar="N",
        help="close after N frames",
    )
    win.add_argument("--material", choices=MATERIAL_CHOICES, default="cycle")
    win.add_argument(
        "--realtime",
        action="store_true",
        help="animate with the wall clock instead of frames / 60",
    )
    win.add_argument(
        "--screenshot",
        metavar="OUT.png",
        help="with --max-frames: grab the window's last frame from the "
        "screen into OUT.png before closing",
    )

    bench = commands.add_parser("bench", help="measure speed")
    bench.add_argument("which", choices=("speed",), nargs="?", default="speed")
    bench.add_argument("--frames", type=_positive_count, default=200)
    return parser


def _snapshot(args) -> None:
    from .offscreen import render
    from .png import check_output_path, write_png
    from .timeline import check_time, frame_time, scene_at

    check_output_path(args.out)
    time = frame_time(args.frame) if args.frame is not None else (args.time or 0.0)
    time = check_time(time)
    camera = None
    if args.eye is not None or args.target is not None or _projection_given(args):
        orbit, _ = scene_at(time)
        camera = Camera(
            eye=args.eye if args.eye is not None else orbit.eye,
            target=args.target if args.target is not None else ORBIT_TARGET,
            fov=args.fov,
            near=args.near,
            far=args.far,
        )
    image = render(time=time, size=args.size, camera=camera, material=args.material)
    write_png(args.out, image)


def _projection_given(args) -> bool:
    return (args.fov, args.near, args.far) != (DEFAULT_FOV, DEFAULT_NEAR, DEFAULT_FAR)


def _window(args) -> None:
    from .window import run_window

    if args.screenshot is not None:
        from .png import check_output_path

        if args.max_frames is None:
            raise UsageError("--screenshot needs --max-frames N")
        check_output_path(args.screenshot)
    run_window(
        size=args.size,
        material=args.material,
        max_frames=args.max_frames,
        realtime=args.realtime,
        screenshot=args.screenshot,
    )


def _bench(args) -> None:
    from .bench import run_speed_bench

    run_speed_bench(frames=args.frames)


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit status (0, or 2 for bad input)."""
    from .gpu import NoGPUError

    parser = build_parser()
    args = parser.parse_args(join_signed_values(list(sys.argv[1:] if argv is None else argv)))
    handler = {"snapshot": _snapshot, "window": _window, "bench": _bench}[args.command]
    try:
        handler(args)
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
