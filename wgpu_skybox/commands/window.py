"""``wgpu-skybox window``: the animated scene in a desktop window."""

from __future__ import annotations

import argparse

from .options import (
    UsageError,
    add_material,
    add_scene_options,
    add_size,
    positive_count,
    scene_and_settings,
)

NAME = "window"

WINDOW_CONTROLS = """\
keys and mouse in the window:
  1 2 3 4     chrome, gold, copper, steel
  C           back to the metal cycle
  Space       pause or resume (the title says "paused"; a still scene's says "still")
  R           reset the camera to the scene's
  , .         the atmosphere's sun down or up by 1 degree (a [sky] model = "atmosphere");
              quick presses merge into one bake, the title says where the sun is
  F12         save the current frame as wgpu-skybox-frame-NNNNNN.png in the working folder,
              one file a press (the same frame saved again: -2, -3, ... before .png)
  Esc         quit (as does closing the window)
  left-drag   orbit the camera around its target
  wheel       zoom: up (away from you) zooms in, down zooms out
"""


def add_parser(commands) -> None:
    """The window command's options (its keys in the epilog)."""
    win = commands.add_parser(
        "window",
        help="open the animated scene in a window",
        epilog=WINDOW_CONTROLS,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    add_size(win, "window size in pixels")
    win.add_argument(
        "--max-frames",
        type=positive_count,
        default=None,
        metavar="N",
        help="close after N frames (default: run until closed)",
    )
    add_material(win, " at the start")
    win.add_argument(
        "--realtime", action="store_true", help="animate with the wall clock instead of frames / 60"
    )
    win.add_argument(
        "--screenshot",
        metavar="OUT.png",
        help="with --max-frames: grab the window's last frame from the "
        "screen into OUT.png before closing (default: none)",
    )
    add_scene_options(win, "window")


def run(args) -> None:
    from ..outputs.window import run_window

    if args.screenshot is not None:
        from ..outputs.png import check_output_path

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
