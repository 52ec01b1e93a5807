"""``wgpu-skybox bench speed | scenes | accuracy | atmosphere | batch``: what the renderer
costs, and what accuracy costs in time. Each is a sub-command with its own options."""

from __future__ import annotations

from .options import add_device_options, positive_count, size

NAME = "bench"


def add_parser(commands) -> None:
    """bench and its five sub-commands."""
    bench = commands.add_parser(
        "bench",
        help="measure speed and accuracy",
        description="speed (the default when none is named): frame, bake and start-up "
        "times; scenes: the cost of each scene effect; accuracy: error against time per "
        "setting; atmosphere: the physical sky's error and time per knob. Each takes its "
        "own options: wgpu-skybox bench accuracy --help.",
    )
    which = bench.add_subparsers(dest="which", metavar="BENCH")
    speed = which.add_parser("speed", help="frame, bake and start-up times (the default)")
    _add_common(speed, frames=True)
    speed.add_argument(
        "--peer",
        action="store_true",
        help="pygfx drawing the same scene shape, side by side (needs the [peer] extra)",
    )
    scenes = which.add_parser("scenes", help="the cost of each scene effect")
    _add_common(scenes, frames=True)
    accuracy = which.add_parser("accuracy", help="error against time, per setting")
    _add_common(accuracy, frames=False)
    accuracy.add_argument(
        "--quick",
        action="store_true",
        help="fewer values per knob (about 5 s here, against 12 s for the full study)",
    )
    accuracy.add_argument(
        "--plot", metavar="OUT.png", help="plot error against time (default: none)"
    )
    accuracy.add_argument(
        "--size",
        type=size,
        default=(320, 240),
        metavar="WxH",
        help="frame size (default 320x240; smaller for a smoke run)",
    )
    _add_atmosphere(which)
    batch = which.add_parser(
        "batch", help="a sweep's jobs a second by batch, against a snapshot process each"
    )
    batch.add_argument(
        "--jobs", type=positive_count, default=100, help="frames each way (default 100)"
    )
    batch.add_argument(
        "--ray",
        action="store_true",
        help="also on a two-node local Ray cluster, on one worker and on two (the [ray] extra)",
    )
    _add_common(batch, frames=False)


def _add_atmosphere(which) -> None:
    atmosphere = which.add_parser(
        "atmosphere",
        help="the atmosphere's error against the float64 integral and GPU time, per knob",
    )
    _add_common(atmosphere, frames=False)
    atmosphere.add_argument(
        "--quick",
        action="store_true",
        help="fewer values per knob and the reference's coarser grid for multiple "
        "scattering (about 2 minutes here, against about 8 for the full study)",
    )
    atmosphere.add_argument(
        "--plot", metavar="OUT.png", help="plot error against time (default: none)"
    )


def _add_common(parser, frames: bool) -> None:
    if frames:
        parser.add_argument(
            "--frames",
            type=positive_count,
            default=200,
            help="frames per timing (default 200; fewer for a smoke run)",
        )
    parser.add_argument("--json", metavar="OUT.json", help="write the rows as JSON (default: none)")
    add_device_options(parser)


def run(args) -> None:
    from ..runtime.atomic_file import check_output_path

    which = args.which or "speed"
    # Outputs are checked before any work, not after it.
    if getattr(args, "plot", None) is not None:
        check_output_path(args.plot, ".png")
    if getattr(args, "json", None) is not None:
        check_output_path(args.json, ".json")
    json_path = getattr(args, "json", None)
    if which == "speed":
        from ..bench.speed import run_speed_bench

        run_speed_bench(
            frames=getattr(args, "frames", 200),
            json_path=json_path,
            peer=getattr(args, "peer", False),
        )
    elif which == "scenes":
        from ..bench.scenes import run_scene_bench

        run_scene_bench(frames=args.frames, json_path=json_path)
    elif which == "batch":
        from ..bench.batch import run_batch_bench

        run_batch_bench(jobs=args.jobs, json_path=json_path, ray=args.ray)
    elif which == "atmosphere":
        from ..bench.atmosphere_study import run_atmosphere_bench

        run_atmosphere_bench(quick=args.quick, json_path=json_path, plot_path=args.plot)
    else:
        from ..bench.accuracy import run_accuracy_bench

        run_accuracy_bench(
            quick=args.quick, json_path=json_path, plot_path=args.plot, size=args.size
        )
