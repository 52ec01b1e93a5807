"""A sweep's jobs in this process, on one device: each renderer (its pipelines, its
sky's LUTs) kept while the jobs after it can use it, a job whose scene differs only in
its atmosphere's sun taken in place (its sky's steps run again, nothing is rebuilt).

Jobs run in order; each writes its files whole (a temporary name renamed), then its
manifest row (manifest.py). Jobs already done (their row there, their files intact) are
not run again, nor are jobs refused for their values (their row says why).
"""

from __future__ import annotations

import contextlib
import time as wallclock
from pathlib import Path

from . import manifest
from .sweep import Sweep, read_sweep

FRAMES, SKIES = "frames", "skies"
LOCK = ".batch.lock"  # held by the run writing into the folder


def outputs_of(sweep: Sweep, job) -> list[Path]:
    """The files a job writes, relative to the batch's folder (a sky export's sun record
    beside its image where the sky has one)."""
    files = []
    if sweep.frame:
        files.append(Path(FRAMES) / f"{job.key}.png")
    if sweep.sky:
        layout, suffix = sweep.sky
        files.append(Path(SKIES) / f"{job.key}.{layout}.{suffix}")
    return files


class _Renderers:
    """The renderer of the last job, kept for the next where it can draw it."""

    def __init__(self, device):
        self.device, self.current, self.made = device, None, 0

    def for_job(self, job):
        from ..gpu.offscreen import OffscreenRenderer
        from ..model.settings import resolve_settings

        current = self.current
        settings = resolve_settings(job.settings, job.scene)
        same = current is not None and current.settings == settings
        if same and (current.scene == job.scene or current.take(job.scene)):
            return current
        self.current = OffscreenRenderer(self.device, job.scene, job.settings)
        self.made += 1
        return self.current


def _run_job(folder: Path, sweep: Sweep, job, renderers, device) -> dict:
    from ..gpu.device import adapter_name
    from ..outputs.png import write_png
    from ..outputs.sky_export import export_sky

    start = wallclock.perf_counter()
    written = []
    if sweep.frame:
        renderer = renderers.for_job(job)
        image = renderer.render(job.time, job.size, None, job.material)
        path = folder / FRAMES / f"{job.key}.png"
        write_png(path, image)
        written.append(path)
    if sweep.sky:
        layout, suffix = sweep.sky
        out = folder / SKIES / f"{job.key}.{layout}.{suffix}"
        written += export_sky(out, layout, job.scene, job.settings, device)
    outputs = [
        {
            "path": path.relative_to(folder).as_posix(),
            "sha256": manifest.sha256_of(path),
            "bytes": path.stat().st_size,
        }
        for path in written
    ]
    return {
        "outputs": outputs,
        "adapter": adapter_name(device.adapter),
        "seconds": round(wallclock.perf_counter() - start, 4),
    }


def _row(job, status: str, **extra) -> dict:
    return {
        "key": job.key,
        "index": job.index,
        "parameters": {k: list(v) if isinstance(v, tuple) else v for k, v in job.values},
        "status": status,
        **extra,
    }


def _remove_temporaries(folder: Path) -> None:
    """A job cut short where no clean-up ran (a killed process or worker) leaves its
    temporary file: gone before a run and after one."""
    from ..runtime.atomic_file import TEMPORARY_SUFFIX

    for name in (FRAMES, SKIES):
        for path in (folder / name).glob(f".*{TEMPORARY_SUFFIX}"):
            path.unlink(missing_ok=True)


@contextlib.contextmanager
def _only_batch(folder: Path):
    """Hold OUTDIR for this run: a second batch into it at once is refused, not mixed in."""
    import fcntl

    with open(folder / LOCK, "a") as lock:
        try:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise ValueError(
                f"another batch is writing into {folder}: wait for it, or use another folder"
            ) from None
        yield


def batch(sweep, folder, progress=None, *, ray: str | None = None, workers=None) -> dict:
    """Run the jobs of ``sweep`` (a Sweep, or a sweep file's path) into ``folder`` (made
    if missing, its parent must exist); returns the counts: ``jobs``, ``rendered``,
    ``failed`` (refused for their values, now or before), ``done`` (already done) and
    ``renderers`` (made here; 0 on Ray). ``progress(done, total, seconds)`` is called
    after each job. ``ray``: run on a Ray cluster instead (its address, or "auto" for a
    local instance; on_ray.py), on ``workers`` workers (None: one a GPU or CPU)."""
    from ..runtime.messages import quoted_path

    if not isinstance(sweep, Sweep):
        sweep = read_sweep(sweep)
    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise ValueError(f"{quoted_path(folder)} is a file, not a folder for the batch's outputs")
    if not folder.parent.is_dir():
        raise ValueError(f"the folder {quoted_path(folder.parent)} does not exist")
    for name in (FRAMES, SKIES):
        (folder / name).mkdir(parents=True, exist_ok=True)
    with _only_batch(folder):
        _remove_temporaries(folder)
        try:
            return _run(sweep, folder, progress, ray, workers)
        finally:
            _remove_temporaries(folder)


def _run(sweep, folder: Path, progress, ray, workers) -> dict:
    already = manifest.finished(folder)
    counts = {"jobs": len(sweep.jobs), "rendered": 0, "failed": 0, "done": 0, "renderers": 0}
    start = wallclock.perf_counter()
    finished = 0

    def record(job, row) -> None:
        nonlocal finished
        manifest.append(folder, row)
        counts["rendered" if row["status"] == "done" else "failed"] += 1
        already[job.key] = row  # a sweep that names a job twice renders it once
        finished += 1
        if progress is not None:
            progress(finished, len(sweep.jobs), wallclock.perf_counter() - start)

    pending, keys = [], set()
    for job in sweep.jobs:
        row = already.get(job.key)
        if row is not None or job.key in keys:
            counts["failed" if row and row.get("status") == "failed" else "done"] += 1
            finished += 1
        elif job.reason is not None:
            record(job, _row(job, "failed", reason=job.reason))
        else:
            pending.append(job)
            keys.add(job.key)
    if ray is not None:
        from .on_ray import connect, run_on_ray

        connect(ray)
        jobs = {job.index: job for job in pending}
        run_on_ray(
            sweep,
            folder,
            [job.index for job in pending],
            workers,
            lambda index, status, result: record(jobs[index], _row(jobs[index], status, **result)),
        )
        return counts
    from ..gpu.device import get_device

    device = get_device()
    renderers = _Renderers(device)
    for job in pending:
        try:
            result = _run_job(folder, sweep, job, renderers, device)
        except ValueError as exc:  # the scene asks what the device cannot: its reason
            record(job, _row(job, "failed", reason=str(exc)))
        else:
            record(job, _row(job, "done", **result))
    counts["renderers"] = renderers.made
    return counts
