"""The timers the benchmarks share: wall-clock medians, GPU timestamps, bake times.

Timings on shared machines are noisy; every figure is a median, and the ratios
compare things measured in the same run.
"""

from __future__ import annotations

import statistics
import time

from ..bake import bake_faces
from ..cube_texture import create_cube_texture, wait_for_texture, write_cube
from ..gpu_bake import GPUBaker
from ..offscreen import OffscreenRenderer
from ..scene import SEED_SCENE
from ..settings import SEED_SETTINGS
from .gpu_timer import GPUTimer


def median_seconds(function, repeats: int) -> float:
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
    seconds = median_seconds(bake, repeats)
    texture.destroy()
    return seconds
