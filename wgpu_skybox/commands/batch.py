"""``wgpu-skybox batch SWEEP.toml OUTDIR``: the jobs of a sweep file, in this process on
one device, each recorded in OUTDIR/manifest.jsonl as it ends (sweeps/)."""

from __future__ import annotations

import sys

from .options import UsageError, add_device_options, positive_count

NAME = "batch"


def add_parser(commands) -> None:
    """The batch command's options."""
    batch = commands.add_parser(
        "batch",
        help="render every job of a sweep file (frames, skies), resumable",
        description="Render the jobs of a sweep file (a base scene and axes over its keys: "
        "docs/cli.md) into OUTDIR: frames/KEY.png and skies/KEY.LAYOUT.exr, each job's "
        "row in OUTDIR/manifest.jsonl once its files are whole. Run it again to continue: "
        "jobs done (their files intact) are not rendered again.",
    )
    batch.add_argument("sweep", metavar="SWEEP.toml", help="the sweep file")
    batch.add_argument("out", metavar="OUTDIR", help="the folder of the outputs (made if missing)")
    batch.add_argument(
        "--dry-run",
        action="store_true",
        help="list the jobs (number, key, what is left to do, the values) and render nothing",
    )
    batch.add_argument(
        "--ray",
        metavar="ADDRESS",
        help="run on a Ray cluster: auto (a local instance, started when none runs), "
        "HOST:PORT or ray://...; needs the [ray] extra and a disk the workers share",
    )
    batch.add_argument(
        "--workers",
        type=positive_count,
        metavar="N",
        help="with --ray: how many workers (default one a GPU, else one a CPU)",
    )
    add_device_options(batch)


def _progress(done: int, total: int, seconds: float) -> None:
    if not sys.stderr.isatty():
        return
    rate = done / seconds if seconds > 0 else 0.0
    left = (total - done) / rate if rate > 0 else 0.0
    end = "\n" if done == total else ""
    line = f"\rbatch: {done}/{total} jobs, {rate:.1f} a second, {left:.0f} s left "
    print(line, end=end, file=sys.stderr)


def run(args) -> None:
    from pathlib import Path

    from ..sweeps import manifest
    from ..sweeps.local import batch, outputs_of
    from ..sweeps.sweep import SweepError, read_sweep

    try:
        sweep = read_sweep(args.sweep)
    except SweepError as exc:
        raise UsageError(str(exc)) from None
    if args.dry_run:
        finished = manifest.finished(Path(args.out)) if Path(args.out).is_dir() else {}
        for job in sweep.jobs:
            values = " ".join(f"{k}={v}" for k, v in job.values) or "(the base scene)"
            if job.reason is not None:
                state = f"refused: {job.reason}"
            elif job.key in finished:
                state = "done"
            else:
                state = "to render: " + ", ".join(p.as_posix() for p in outputs_of(sweep, job))
            print(f"{job.index} {job.key} {values} [{state}]")
        return
    if args.workers is not None and args.ray is None:
        raise UsageError("--workers is for --ray; without it the jobs run in this process")
    counts = batch(sweep, args.out, _progress, ray=args.ray, workers=args.workers)
    print(
        f"batch: {counts['jobs']} jobs: {counts['rendered']} rendered, {counts['done']} "
        f"already done, {counts['failed']} refused (their reasons in manifest.jsonl)"
    )
