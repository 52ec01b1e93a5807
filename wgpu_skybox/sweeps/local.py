"""A sweep's jobs in this process, on one device: each renderer (its pipelines, its
sky's LUTs) kept while the jobs after it can use it, a job whose scene differs only in
its atmosphere's sun taken in place (its sky's steps run again, nothing is rebuilt).

Jobs run in order; each writes its files whole (a temporary name renamed), then its
manifest row (manifest.py). Jobs already done (their row there, their files intact) are
not run again, nor are jobs refused for their values (their row says why).
"""

from __future__ import annotations

import time as wallclock
from pathlib import Path

from . import manifest
from .sweep import Sweep, read_sweep

FRAMES, SKIES = "frames", "skies"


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
        "adapter": _adapter_name(device),
        "seconds": round(wallclock.perf_counter() - start, 4),
    }


def _adapter_name(device) -> str:
    info = device.adapter.info
    return " ".join(str(info.get(k, "")) for k in ("device", "backend_type")).strip()


def _row(job, status: str, **extra) -> dict:
    return {
        "key": job.key,
        "index": job.index,
        "parameters": {k: list(v) if isinstance(v, tuple) else v for k, v in job.values},
        "status": status,
        **extra,
    }


def batch(sweep, folder, progress=None) -> dict:
    """Run the jobs of ``sweep`` (a Sweep, or a sweep file's path) into ``folder`` (made
    if missing, its parent must exist); returns the counts: ``jobs``, ``rendered``,
    ``failed`` (refused for their values, now or before), ``done`` (already done) and
    ``renderers`` (made). ``progress(done, total, seconds)`` is called after each job."""
    from ..gpu.device import get_device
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
    device = get_device()
    already = manifest.finished(folder)
    renderers = _Renderers(device)
    counts = {"jobs": len(sweep.jobs), "rendered": 0, "failed": 0, "done": 0, "renderers": 0}
    start = wallclock.perf_counter()
    for number, job in enumerate(sweep.jobs, 1):
        row = already.get(job.key)
        if row is not None:
            counts["failed" if row.get("status") == "failed" else "done"] += 1
        elif job.reason is not None:
            row = _row(job, "failed", reason=job.reason)
            manifest.append(folder, row)
            counts["failed"] += 1
        else:
            try:
                result = _run_job(folder, sweep, job, renderers, device)
            except ValueError as exc:  # the scene asks what the device cannot: its reason
                row = _row(job, "failed", reason=str(exc))
                counts["failed"] += 1
            else:
                row = _row(job, "done", **result)
                counts["rendered"] += 1
            manifest.append(folder, row)
        already[job.key] = row  # a sweep that names a job twice renders it once
        if progress is not None:
            progress(number, len(sweep.jobs), wallclock.perf_counter() - start)
    counts["renderers"] = renderers.made
    return counts
