"""``wgpu-skybox bench batch``: a sweep's jobs a second, run by ``batch`` in one process
against the same frames made by one ``snapshot`` process each, side by side in one run;
``--ray``: also on a two-node local Ray cluster, on one worker and on two.

The jobs are small frames of the seed's scene at different times (160x120, each a new
frame to encode). The processes run in two halves, before and after the batch, so that a
change of the machine's load in the run falls on both alike; each figure is jobs over
wall-clock seconds, start-up included (the batch's one, each process's own).
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
import time
from pathlib import Path

from .speed import write_json

SIZE = (160, 120)


def _sweep_text(jobs: int) -> str:
    times = ", ".join(f"{k / 60:.6f}" for k in range(jobs))
    return (
        f'size = [{SIZE[0]}, {SIZE[1]}]\n[settings]\nquality = "seed"\n'
        f'[outputs]\nframe = "png"\n[list]\ntime = [{times}]\n'
    )


def _processes(folder: Path, frames) -> float:
    start = time.perf_counter()
    for k in frames:
        subprocess.run(
            [
                sys.executable,
                "-m",
                "wgpu_skybox",
                "snapshot",
                str(folder / f"frame-{k:04d}.png"),
                "--frame",
                str(k),
                "--size",
                f"{SIZE[0]}x{SIZE[1]}",
                "--quality",
                "seed",
            ],
            check=True,
            capture_output=True,
        )
    return time.perf_counter() - start


# The physical sky's frames at 640x480, some 0.15 s a core each: enough work that each
# worker's start (its device, the sky's LUTs and bake: about 1.5 s) and the driver's share
# (a row, a file's hash) are small beside it.
RAY_JOBS = 120
RAY_SIZE = (640, 480)


def _ray_sweep_text() -> str:
    """Frames that keep a worker's core busy (the sunrise scene at its default quality,
    RAY_SIZE, the camera's field of view changing: one renderer a worker), so that the
    driver's share (a row and its hashes a job) does not decide the rate."""
    scene = Path(__file__).resolve().parents[2] / "docs" / "scenes" / "sunrise.toml"
    fovs = ", ".join(f"{40 + k * 0.1:.1f}" for k in range(RAY_JOBS))
    return (
        f'scene = "{scene}"\nsize = [{RAY_SIZE[0]}, {RAY_SIZE[1]}]\n[outputs]\nframe = "png"\n'
        f'[list]\n"camera.fov" = [{fovs}]\n'
    )


def _on_ray(folder: Path) -> dict:
    """A sweep on a two-node local Ray cluster (one CPU a node, lavapipe held to one
    thread a worker: one core each, a stand-in for a GPU each), on one worker and on
    two, into folders of their own; the cluster's start is not timed."""
    import os

    from ..sweeps.local import batch
    from ..sweeps.on_ray import ray_module

    ray_module()  # or the error that says how to install Ray
    from ray.cluster_utils import Cluster

    os.environ["LP_NUM_THREADS"] = "1"  # the workers' environment, inherited
    cluster = Cluster(initialize_head=True, head_node_args={"num_cpus": 1})
    cluster.add_node(num_cpus=1)
    cluster.wait_for_nodes()
    (folder / "ray-sweep.toml").write_text(_ray_sweep_text())
    rates = {}
    try:
        for workers in (1, 2):
            start = time.perf_counter()
            out = folder / f"ray-{workers}"
            batch(folder / "ray-sweep.toml", out, ray=cluster.address, workers=workers)
            rates[workers] = RAY_JOBS / (time.perf_counter() - start)
    finally:
        import ray

        ray.shutdown()
        cluster.shutdown()
    return {
        "ray_1_worker_jobs_per_second": rates[1],
        "ray_2_workers_jobs_per_second": rates[2],
        "ray_2_over_1": rates[2] / rates[1],
    }


def run_batch_bench(jobs: int = 100, json_path=None, ray: bool = False) -> dict:
    """Time ``jobs`` frames by batch and by as many snapshot processes (and with ``ray``,
    on a two-node local Ray cluster on one worker and on two); print and return the
    rates and their ratios."""
    with tempfile.TemporaryDirectory(prefix="wgpu-skybox-bench-") as temporary:
        folder = Path(temporary)
        (folder / "sweep.toml").write_text(_sweep_text(jobs))
        half = jobs // 2
        before = _processes(folder, range(half))
        start = time.perf_counter()
        result = subprocess.run(
            [
                sys.executable,
                "-m",
                "wgpu_skybox",
                "batch",
                str(folder / "sweep.toml"),
                str(folder / "out"),
            ],
            check=True,
            capture_output=True,
            text=True,
        )
        batch_seconds = time.perf_counter() - start
        after = _processes(folder, range(half, jobs))
        on_ray = _on_ray(folder) if ray else {}
    rows = {
        "jobs": jobs,
        "size": list(SIZE),
        "batch_jobs_per_second": jobs / batch_seconds,
        "snapshot_processes_per_second": jobs / (before + after),
        "batch_said": result.stdout.strip(),
    }
    rows["ratio"] = rows["batch_jobs_per_second"] / rows["snapshot_processes_per_second"]
    rows |= on_ray
    print(f"bench batch: {jobs} frames of {SIZE[0]}x{SIZE[1]}, the seed's scene")
    print(f"  batch (one process)       {rows['batch_jobs_per_second']:8.1f} jobs/s")
    print(f"  snapshot, a process each  {rows['snapshot_processes_per_second']:8.1f} jobs/s")
    print(f"  ratio                     {rows['ratio']:8.1f} x")
    if on_ray:
        print(
            f"  {RAY_JOBS} sunrise frames, {RAY_SIZE[0]}x{RAY_SIZE[1]}, two-node local Ray "
            "cluster, a core a worker:"
        )
        print(f"    one worker              {rows['ray_1_worker_jobs_per_second']:8.1f} jobs/s")
        print(f"    two workers             {rows['ray_2_workers_jobs_per_second']:8.1f} jobs/s")
        print(f"    two over one            {rows['ray_2_over_1']:8.2f} x")
    if json_path is not None:
        write_json(json_path, [rows])
    return rows
