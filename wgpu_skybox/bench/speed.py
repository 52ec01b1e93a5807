"""``wgpu-skybox bench speed``: frame, bake and start-up times, measured side by side."""

from __future__ import annotations

import statistics
import subprocess
import sys
import tempfile
from dataclasses import replace
from pathlib import Path

from ..bake import bake_faces
from ..gpu import adapter_summary, get_device
from ..offscreen import OffscreenRenderer
from ..settings import SEED_SETTINGS
from .timers import bake_seconds, frame_seconds, gpu_frame_ms, median_seconds

_BARE_DEVICE = (
    "from wgpu_skybox.gpu import quiet_runtime_dir; quiet_runtime_dir(); import wgpu; "
    "wgpu.gpu.request_adapter_sync(power_preference='high-performance')"
    ".request_device_sync()"
)
BAKE_SIZES = (256, 1024, 2048)


def run_speed_bench(frames: int = 200) -> dict:
    """Print and return the speed table."""
    device = get_device()
    renderer = OffscreenRenderer(device)
    rows = {}
    rows["frame 640x480, render + readback (wall)"] = frame_seconds(renderer, frames)
    rows["frame 640x480, GPU passes (timestamps)"] = gpu_frame_ms(renderer, 50) / 1000
    for n in BAKE_SIZES:
        repeats = 7 if n == 256 else 3
        rows[f"numpy bake, six {n}x{n} faces"] = median_seconds(lambda n=n: bake_faces(n), repeats)
        gpu = replace(SEED_SETTINGS, bake="gpu")
        rows[f"GPU bake, six {n}x{n} faces"] = bake_seconds(device, n, gpu, repeats)
    with tempfile.TemporaryDirectory() as folder:
        out = Path(folder) / "bench.png"
        snapshot = [sys.executable, "-m", "wgpu_skybox", "snapshot", str(out)]
        bare = [sys.executable, "-c", _BARE_DEVICE]
        snap_times, bare_times = [], []
        for _ in range(3):  # interleaved, so machine load hits both alike
            bare_times.append(median_seconds(lambda: subprocess.run(bare, check=True), 1))
            snap_times.append(median_seconds(lambda: subprocess.run(snapshot, check=True), 1))
    rows["bare import wgpu + adapter + device"] = statistics.median(bare_times)
    rows["wgpu-skybox snapshot (whole command)"] = statistics.median(snap_times)

    print(f"wgpu-skybox speed on {adapter_summary()} (medians)")
    width = max(map(len, rows))
    for name, seconds in rows.items():
        print(f"  {name:<{width}}  {seconds * 1000:9.2f} ms")
    for n in BAKE_SIZES:
        ratio = rows[f"numpy bake, six {n}x{n} faces"] / rows[f"GPU bake, six {n}x{n} faces"]
        print(f"  GPU bake speed-up over numpy at {n}: {ratio:.1f}x")
    overhead = (
        rows["wgpu-skybox snapshot (whole command)"] / rows["bare import wgpu + adapter + device"]
    )
    print(f"  snapshot / bare device start-up: {overhead:.2f}x")
    return rows
