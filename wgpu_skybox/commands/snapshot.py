"""``wgpu-skybox snapshot OUT.png``: one frame (or a range of frames) to PNG files."""

from __future__ import annotations

import sys

from .options import (
    add_material,
    add_scene_options,
    add_size,
    camera_of,
    count,
    finite,
    scene_and_settings,
    vector,
)

NAME = "snapshot"


def add_parser(commands) -> None:
    """The snapshot command's options."""
    snap = commands.add_parser("snapshot", help="render one frame to a PNG file")
    snap.add_argument(
        "out", metavar="OUT.png", help="the PNG file to write (with --frames: a name pattern)"
    )
    add_size(snap, "image size in pixels")
    when = snap.add_mutually_exclusive_group()
    when.add_argument(
        "--time",
        type=finite,
        default=None,
        metavar="T",
        help="seconds since the start (default 0)",
    )
    when.add_argument(
        "--frame",
        type=count,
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
    add_material(snap)
    snap.add_argument(
        "--eye",
        type=vector,
        metavar="X,Y,Z",
        help="camera position (default: the scene's, the seed's orbit)",
    )
    snap.add_argument(
        "--target",
        type=vector,
        metavar="X,Y,Z",
        help="look-at point (default: the scene's, 0,0.9,0)",
    )
    snap.add_argument(
        "--fov", type=finite, metavar="DEG", help="vertical field of view in degrees (default 70)"
    )
    snap.add_argument("--near", type=finite, metavar="N", help="near plane (default 0.1)")
    snap.add_argument("--far", type=finite, metavar="F", help="far plane (default 50)")
    add_scene_options(snap, "snapshot")


def run(args) -> None:
    from ..gpu.offscreen import render
    from ..model.timeline import check_time, frame_time
    from ..outputs.png import check_output_path, write_png

    if args.frames is not None:
        return _frames(args)
    check_output_path(args.out)
    time = frame_time(args.frame) if args.frame is not None else (args.time or 0.0)
    time = check_time(time)
    scene, settings = scene_and_settings(args)
    image = render(
        time=time,
        size=args.size,
        camera=camera_of(args, scene)(time),
        material=args.material,
        scene=scene,
        settings=settings,
    )
    write_png(args.out, image)


def _frames(args) -> None:
    from ..outputs.frames import frame_paths, parse_frame_range, write_frames

    frames = parse_frame_range(args.frames)
    frame_paths(args.out, frames)  # the names are checked before anything renders
    scene, settings = scene_and_settings(args)
    write_frames(
        args.out,
        frames,
        progress=sys.stderr.isatty(),
        size=args.size,
        camera=camera_of(args, scene),
        material=args.material,
        scene=scene,
        settings=settings,
    )
