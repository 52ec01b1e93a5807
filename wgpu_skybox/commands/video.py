"""``wgpu-skybox video OUT.mp4``: the animation as an MP4 file."""

from __future__ import annotations

from .options import add_material, add_scene_options, add_size, finite, scene_and_settings

NAME = "video"


def add_parser(commands) -> None:
    """The video command's options."""
    video = commands.add_parser(
        "video", help="write the animation as an MP4 (needs the [video] extra)"
    )
    video.add_argument("out", metavar="OUT.mp4", help="the MP4 file to write")
    video.add_argument(
        "--seconds",
        type=finite,
        required=True,
        metavar="S",
        help="how long: frames 0 .. 60 S - 1 of the seed's 60 fps clock (no default)",
    )
    add_size(video, "frame size in pixels, even unless --lossless")
    add_material(video)
    video.add_argument(
        "--lossless",
        action="store_true",
        help="keep every RGB value exactly (libx264rgb, crf 0; default H.264 yuv420p)",
    )
    add_scene_options(video, "video")


def run(args) -> None:
    from ..outputs.video import write_video
    from ..runtime.atomic_file import check_output_path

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
