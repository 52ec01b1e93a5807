"""``wgpu-skybox bench speed``: frame, bake and start-up times, measured side by side."""

from __future__ import annotations

import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from .bake import bake_faces
from .gpu import adapter_summary
from .offscreen import OffscreenRenderer

_BARE_DEVICE = (
    "from wgpu_skybox.gpu import quiet_runtime_dir; quiet_runtime_dir(); import wgpu; "
    "wgpu.gpu.request_adapter_sync(power_preference='high-performance')"
    ".request_device_sync()"
)


def _median_seconds(function, repeats: int) -> float:
    samples = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        samples.append(time.perf_counter() - start)
    return statistics.median(samples)


def frame_seconds(renderer: OffscreenRenderer, frames: int, size=(640, 480)) -> float:
    """Mean seconds per frame over ``frames`` frames, each a full render and readback."""
    renderer.render(0.0, size)  # warm up: pipelines, targets
    start = time.perf_counter()
    for frame in range(frames):
        renderer.render(frame / 60.0, size)
    return (time.perf_counter() - start) / frames


def run_speed_bench(frames: int = 200) -> dict:
    """Print and return the speed table."""
    renderer = OffscreenRenderer()
    rows = {}
    rows["frame 640x480 (render + readback)"] = frame_seconds(renderer, frames)
    rows["numpy bake, six 256x256 faces"] = _median_seconds(lambda: bake_faces(256), 7)
    with tempfile.TemporaryDirectory() as folder:
        out = Path(folder) / "bench.png"
        snapshot = [sys.executable, "-m", "wgpu_skybox", "snapshot", str(out)]
        bare = [sys.executable, "-c", _BARE_DEVICE]
        snap_times, bare_times = [], []
        for _ in range(3):  # interleaved, so machine load hits both alike
            bare_times.append(_median_seconds(lambda: subprocess.run(bare, check=True), 1))
            snap_times.append(_median_seconds(lambda: subprocess.run(snapshot, check=True), 1))
    rows["bare import wgpu + adapter + device"] = statistics.median(bare_times)
    rows["wgpu-skybox snapshot (whole command)"] = statistics.median(snap_times)

    print(f"wgpu-skybox speed on {adapter_summary()}")
    width = max(map(len, rows))
    for name, seconds in rows.items():
        print(f"  {name:<{width}}  {seconds * 1000:9.2f} ms")
    overhead = (
        rows["wgpu-skybox snapshot (whole command)"] / rows["bare import wgpu + adapter + device"]
    )
    print(f"  snapshot / bare device start-up: {overhead:.2f}x")
    return rows
