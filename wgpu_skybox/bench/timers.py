"""The timers the benchmarks share: wall-clock medians, GPU timestamps, bake times.

Timings on shared machines are noisy; every figure is a median, and the ratios
compare things measured in the same run.
"""

from __future__ import annotations

import statistics
import subprocess
import sys
import time

from ..gpu.compute import SkyBuilder
from ..gpu.cube_texture import wait_for_texture
from ..gpu.offscreen import OffscreenRenderer, Readback
from ..model.scene import SEED_SCENE
from ..model.settings import SEED_SETTINGS
from ..skies.bake import bake_faces
from .gpu_timer import GPUTimer


def median_seconds(function, repeats: int) -> float:
    samples = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        samples.append(time.perf_counter() - start)
    return statistics.median(samples)


def frame_seconds(
    renderer: OffscreenRenderer, frames: int, size=(640, 480), readback: bool = True
) -> float:
    """Mean wall seconds per frame over ``frames`` frames, each waited for.

    With ``readback`` every frame is read back whole, as a snapshot does; without it
    the wait is for one texel only, so the figure is the render alone.
    """
    renderer.render(0.0, size)  # warm up: pipelines, targets
    probe = None if readback else Readback(renderer.device, 1, 1)
    start = time.perf_counter()
    for frame in range(frames):
        if readback:
            renderer.render(frame / 60.0, size)
            continue
        encoder, target = renderer.encode_frame(frame / 60.0, size)
        encoder.copy_texture_to_buffer(
            {"texture": target.texture, "mip_level": 0, "origin": (0, 0, 0)},
            {"buffer": probe.buffer, "offset": 0, "bytes_per_row": probe.stride},
            (1, 1, 1),
        )
        renderer.device.queue.submit([encoder.finish()])
        probe.read()
    return (time.perf_counter() - start) / frames


def overlapped_frame_seconds(renderer: OffscreenRenderer, frames: int, size=(640, 480)) -> float:
    """Mean wall seconds per frame of ``render_sequence``: each frame read back whole
    while the next renders (what frame ranges and videos do)."""
    renderer.render(0.0, size)  # warm up: pipelines, targets
    shots = [(frame / 60.0, None) for frame in range(frames)]
    start = time.perf_counter()
    for _ in renderer.render_sequence(shots, size):
        pass
    return (time.perf_counter() - start) / frames


# A small parent for the measured process: a child's peak RSS counts what it shared
# with a forking parent, so the benchmark's own memory must not be that parent.
_MEASURE = (
    "import resource, subprocess, sys, time;"
    "t = time.perf_counter(); subprocess.run(sys.argv[1:], check=True,"
    " stdout=subprocess.DEVNULL); t = time.perf_counter() - t;"
    "print(t, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)"
)


def process_cost(command, env=None) -> tuple[float, int]:
    """(wall seconds, peak resident bytes) of one run of ``command`` as a process."""
    result = subprocess.run(
        [sys.executable, "-c", _MEASURE, *map(str, command)],
        check=True,
        capture_output=True,
        text=True,
        env=env,
    )
    seconds, kilobytes = result.stdout.split()
    return float(seconds), int(kilobytes) * 1024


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


def interleaved_gpu_ms(renderers, frames: int, size=(640, 480), time=None) -> list[float]:
    """Median GPU time of each renderer's scene pass, their frames taken in turn (so a
    busy machine slows all of them alike), in ms."""
    timers = [GPUTimer(r.device, "bench frame") for r in renderers]
    for renderer in renderers:
        renderer.render(0.0, size)  # warm up: pipelines, targets
    samples = [[] for _ in renderers]
    for frame in range(frames):
        t = frame / 60.0 if time is None else time
        for renderer, timer, out in zip(renderers, timers, samples):
            encoder, _ = renderer.encode_frame(t, size, timestamp_writes=timer.pass_writes())
            timer.encode_resolve(encoder)
            renderer.device.queue.submit([encoder.finish()])
            out.append(timer.read_ms())
    return [statistics.median(s) if s[0] is not None else float("nan") for s in samples]


def _sky_plan(size: int, settings, roughness: float = 0.0):
    """The procedural sky's cube of face ``size`` as the plan makes it (mips with a
    rough sphere)."""
    from ..model.scene import Scene, Sphere
    from ..plan.make import make_plan

    scene = SEED_SCENE.with_sky(face_size=size)
    if roughness:
        scene = Scene(sky=scene.sky, spheres=(Sphere(roughness=roughness),), floor=None)
    return make_plan(scene, settings).cubemap


def bake_seconds(device, size: int, settings=SEED_SETTINGS, repeats: int = 5) -> float:
    """Median wall seconds until a baked cube map is ready on the GPU.

    CPU: the numpy bake and its upload; GPU: the compute pass; both up to the wait.
    """
    cube = _sky_plan(size, settings)
    builder = SkyBuilder(device, cube.build)
    texture = builder.texture()

    def bake():
        if settings.bake == "gpu":
            builder.run()
        else:
            faces = bake_faces(size, cube.sun, cube.quantize, cube.format, cube.sun_edge)
            builder.run(texels={"sky texels": faces})
        wait_for_texture(device, texture)

    bake()  # warm up
    seconds = median_seconds(bake, repeats)
    texture.destroy()
    return seconds


def prefilter_seconds(device, size: int, samples: int, repeats: int = 3) -> float:
    """Median wall seconds of the GGX prefilter of a face-``size`` sky's mip chain, the
    radiance chain it reads included."""
    from ..model.settings import RenderSettings

    cube = _sky_plan(size, RenderSettings(prefilter_samples=samples), roughness=0.5)
    builder = SkyBuilder(device, cube.build)
    # The radiance chain it reads, then its mips.
    mips = tuple(s.name for s in cube.build.steps if s.name.startswith(("radiance", "prefilter")))

    def run():
        builder.run(mips)
        wait_for_texture(device, builder.texture())

    return median_seconds(run, repeats)


def irradiance_seconds(device, sky_cube, repeats: int = 5) -> float:
    """Median wall seconds of the projection of a sky cube's level 0 (gpu.sky_cube's
    SkyCube) onto the nine harmonics of its irradiance, up to the wait for the result."""
    builder = sky_cube.builder
    steps = tuple(s.name for s in builder.build.steps if s.name.startswith("irradiance"))

    def run():
        builder.run(steps)
        device.queue.read_buffer(builder.resources["irradiance"])  # waits for the work

    run()  # warm up
    return median_seconds(run, repeats)
