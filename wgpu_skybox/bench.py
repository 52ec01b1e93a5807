"""``wgpu-skybox bench speed`` and ``bench scenes``: times measured side by side in one run.

Timings on shared machines are noisy; every figure is a median, and the ratios
compare things measured in the same run.
"""

from __future__ import annotations

import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

from .bake import bake_faces
from .cube_texture import create_cube_texture, wait_for_texture, write_cube
from .gpu import adapter_summary, get_device
from .gpu_bake import GPUBaker
from .gpu_timer import GPUTimer
from .offscreen import OffscreenRenderer
from .scene import SEED_SCENE, CameraRig, Floor, Scene, Sphere
from .settings import SEED_SETTINGS

_BARE_DEVICE = (
    "from wgpu_skybox.gpu import quiet_runtime_dir; quiet_runtime_dir(); import wgpu; "
    "wgpu.gpu.request_adapter_sync(power_preference='high-performance')"
    ".request_device_sync()"
)


BAKE_SIZES = (256, 1024, 2048)


def _median_seconds(function, repeats: int) -> float:
    samples = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        samples.append(time.perf_counter() - start)
    return statistics.median(samples)


def frame_seconds(renderer: OffscreenRenderer, frames: int, size=(640, 480)) -> float:
    """Mean wall seconds per frame over ``frames`` frames, each rendered and read back."""
    renderer.render(0.0, size)  # warm up: pipelines, targets
    start = time.perf_counter()
    for frame in range(frames):
        renderer.render(frame / 60.0, size)
    return (time.perf_counter() - start) / frames


def gpu_frame_ms(renderer: OffscreenRenderer, frames: int, size=(640, 480), time=None) -> float:
    """Median GPU time of the scene pass (timestamp queries), in ms.

    Frame N shows ``time``, or N / 60 when ``time`` is None.
    """
    timer = GPUTimer(renderer.device, "bench frame")
    renderer.render(0.0, size)  # warm up: pipelines, targets
    samples = []
    for frame in range(frames):
        t = frame / 60.0 if time is None else time
        encoder, _ = renderer.encode_frame(t, size, timestamp_writes=timer.pass_writes())
        timer.encode_resolve(encoder)
        renderer.device.queue.submit([encoder.finish()])
        samples.append(timer.read_ms())
    return statistics.median(samples) if samples[0] is not None else float("nan")


def bake_seconds(device, size: int, settings=SEED_SETTINGS, repeats: int = 5) -> float:
    """Median wall seconds until a baked cube map is ready on the GPU.

    CPU: the numpy bake and its upload; GPU: the compute pass; both up to the wait.
    """
    texture = create_cube_texture(device, size, settings.texel_format, "bench cube texture")
    sun = SEED_SCENE.sun
    baker = GPUBaker(device, settings.texel_format, settings.quantize)

    def bake():
        if settings.bake == "gpu":
            encoder = device.create_command_encoder(label="bench bake encoder")
            baker.encode(encoder, texture, sun)
            device.queue.submit([encoder.finish()])
        else:
            faces = bake_faces(size, sun, settings.quantize, settings.texel_format)
            write_cube(device, texture, faces)
        wait_for_texture(device, texture)

    bake()  # warm up
    seconds = _median_seconds(bake, repeats)
    texture.destroy()
    return seconds


def run_speed_bench(frames: int = 200) -> dict:
    """Print and return the speed table."""
    device = get_device()
    renderer = OffscreenRenderer(device)
    rows = {}
    rows["frame 640x480, render + readback (wall)"] = frame_seconds(renderer, frames)
    rows["frame 640x480, GPU passes (timestamps)"] = gpu_frame_ms(renderer, 50) / 1000
    for n in BAKE_SIZES:
        repeats = 7 if n == 256 else 3
        rows[f"numpy bake, six {n}x{n} faces"] = _median_seconds(lambda n=n: bake_faces(n), repeats)
        gpu = replace(SEED_SETTINGS, bake="gpu")
        rows[f"GPU bake, six {n}x{n} faces"] = bake_seconds(device, n, gpu, repeats)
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


def scene_variants() -> dict:
    """The scenes whose frame times show what each effect costs."""
    fixed = CameraRig(eye=(4.5, 2.2, 0.0))
    seed = replace(SEED_SCENE, camera=fixed)
    grid = tuple(
        Sphere(
            center=(1.6 * (i % 4) - 2.4, 0.35, 1.6 * (i // 4) - 2.4),
            radius=0.35,
            material=("chrome", "gold", "copper", "steel")[i % 4],
        )
        for i in range(16)
    )
    return {
        "full (the seed)": seed,
        "floor without reflection": replace(seed, floor=Floor(reflection=0.0)),
        "no floor": replace(seed, floor=None),
        "sky only": Scene(camera=fixed, spheres=(), floor=None),
        "spheres only (no sky, no floor)": replace(seed, sky=None, floor=None),
        "16 spheres": replace(seed, spheres=grid),
        "one reflects = scene sphere": replace(
            seed,
            spheres=(
                Sphere(reflects="scene"),
                Sphere(center=(2, 0.5, 1), radius=0.5, material="cycle"),
            ),
        ),
    }


def run_scene_bench(frames: int = 100, size=(640, 480)) -> dict:
    """Print and return the frame time of each scene variant.

    "frame" is the wall time of a whole frame read back (probe renders included);
    "main pass" is the GPU time of the scene pass alone, from timestamps.
    """
    device = get_device()
    renderers = {
        name: OffscreenRenderer(device, scene=scene) for name, scene in scene_variants().items()
    }
    walls = {name: [] for name in renderers}
    gpus = {name: [] for name in renderers}
    for _ in range(5):  # rounds interleave the variants, so load drifts hit all alike
        for name, renderer in renderers.items():
            walls[name].append(1000 * frame_seconds(renderer, max(frames // 5, 1), size))
            gpus[name].append(gpu_frame_ms(renderer, max(frames // 5, 1), size))
    rows = {
        name: (
            statistics.median(walls[name]),
            statistics.median(gpus[name]),
            renderer.renderer.pipelines_created,
            len(renderer.renderer.plan.passes),
        )
        for name, renderer in renderers.items()
    }
    print(f"wgpu-skybox scene variants at {size[0]}x{size[1]} on {adapter_summary()} (medians)")
    width = max(map(len, rows))
    print(f"  {'scene':<{width}}  frame ms  main pass ms  pipelines  passes  frame / seed")
    base = rows["full (the seed)"][0]
    for name, (wall, gpu, pipelines, passes) in rows.items():
        print(
            f"  {name:<{width}}  {wall:8.2f}  {gpu:12.2f}  {pipelines:9d}  {passes:6d}"
            f"  {wall / base:11.2f}x"
        )
    return rows
