"""A sweep's jobs on a Ray cluster: one actor a worker, each holding its own device and
renderers (local.py's), taking jobs in batches; the driver appends each finished job's
row to the manifest, so the manifest is written by one process only.

Workers write the job's files into OUTDIR themselves (a disk the cluster shares, as a
local Ray instance's nodes do), each file whole (a temporary name renamed). An actor that
dies (its process killed, its node removed) fails the call it held, and the driver gives
that batch to another worker (a new one where none is left): a job's files are named by
its key, so a job begun twice writes the same bytes to the same names, and its row is
appended once, when its result arrives.

A worker asks for one GPU where the cluster has them, else one CPU. Ray gives it the GPU
by CUDA_VISIBLE_DEVICES, which Vulkan does not read: the worker then takes the adapter of
that index among the adapters, hardware first (``WGPU_SKYBOX_ADAPTER=#N``, gpu/device.py),
so each worker draws on its own GPU; where a node's Vulkan order is not its CUDA order,
set WGPU_SKYBOX_ADAPTER on that node to name the adapter.
"""

from __future__ import annotations

import os

BATCH = 4  # jobs a call: fewer round trips, and a killed worker redoes at most these


def _worker_class(ray):
    # No restarts: an actor that dies fails its call, and the driver gives the batch to
    # another (a restarted actor could wait for ever for the slot its node took along).
    @ray.remote(max_restarts=0, max_task_retries=0)
    class SweepWorker:
        """One device and its renderers, kept across the batches it is given."""

        def __init__(self, folder: str, sweep):
            gpus = ray.get_gpu_ids()
            if gpus:  # the GPU Ray gave this worker, by its index among the adapters
                os.environ.setdefault("WGPU_SKYBOX_ADAPTER", f"#{int(gpus[0])}")
            from ..gpu.device import get_device
            from .local import _Renderers

            self.device = get_device()
            self.renderers = _Renderers(self.device)
            self.folder, self.sweep = folder, sweep

        def run(self, indices: list) -> list:
            """Run the jobs at ``indices``; each one's (index, status, result or reason)."""
            from pathlib import Path

            from .local import _run_job

            done = []
            for index in indices:
                job = self.sweep.jobs[index]
                try:
                    folder = Path(self.folder)
                    result = _run_job(folder, self.sweep, job, self.renderers, self.device)
                except ValueError as exc:
                    done.append((index, "failed", {"reason": str(exc)}))
                else:
                    done.append((index, "done", result))
            return done

        def pid(self) -> int:
            """The worker's process id (the tests kill it)."""
            return os.getpid()

    return SweepWorker


def ray_module():
    """Ray, or the error that says how to install it."""
    try:
        import ray
    except ImportError:
        raise ValueError("--ray needs Ray: pip install 'wgpu-skybox[ray]'") from None
    return ray


def connect(address: str):
    """Join the cluster at ``address`` ("auto": a local instance, started here when none
    runs; "HOST:PORT" or "ray://..."), once a process."""
    ray = ray_module()
    if not ray.is_initialized():
        kwargs = {"address": None if address == "auto" else address}
        ray.init(**kwargs, log_to_driver=False, configure_logging=False)
    return ray


def run_on_ray(sweep, folder, pending: list, workers: int | None, on_result) -> None:
    """Run the jobs ``pending`` (their indices) on the connected cluster's workers
    (``workers`` None: one a CPU or GPU slot); ``on_result(index, status, result)`` is
    called in the driver as each job's result arrives."""
    import ray

    resources = ray.cluster_resources()
    gpus = int(resources.get("GPU", 0))
    slots = gpus or int(resources.get("CPU", 1))
    count = max(1, min(workers or slots, slots, len(pending) or 1))
    worker = _worker_class(ray).options(num_gpus=1 if gpus else 0, num_cpus=0 if gpus else 1)
    actors = [worker.remote(str(folder), sweep) for _ in range(count)]
    idle = list(actors)
    batches = [pending[k : k + BATCH] for k in range(0, len(pending), BATCH)]
    running = {}  # a call in flight -> (its actor, its batch)

    def dispatch() -> None:
        while idle and batches:
            actor, indices = idle.pop(), batches.pop(0)
            running[actor.run.remote(indices)] = (actor, indices)

    try:
        dispatch()
        while running:
            ready, _ = ray.wait(list(running), num_returns=1)
            actor, indices = running.pop(ready[0])
            try:
                results = ray.get(ready[0])
            except ray.exceptions.RayActorError:  # killed, or its node gone: run it again
                batches.insert(0, indices)
                actors.remove(actor)
                if not actors:  # none left: a new one, where the cluster has room
                    actors.append(worker.remote(str(folder), sweep))
                    idle.append(actors[-1])
                dispatch()
                continue
            for index, status, result in results:
                on_result(index, status, result)
            idle.append(actor)
            dispatch()
    finally:
        for actor in actors:
            ray.kill(actor)
