"""The video's frame rate against ffmpeg's own: ``write_video`` beside ffmpeg alone.

Both encode the same frames with the same command line (``video.ffmpeg_command``);
ffmpeg alone is fed frames already in memory, so its time a frame is the encoder's
floor. Each is timed once running: a long run minus a short one, over the frames
between, so process and renderer set-up (paid once a video) are left out. The two
are taken in turns.
"""

from __future__ import annotations

import os
import resource
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

from ..outputs.frames import render_frames
from ..outputs.video import ffmpeg_command, write_video


def _cpu_seconds(who) -> float:
    usage = resource.getrusage(who)
    return usage.ru_utime + usage.ru_stime


def _ffmpeg_alone_seconds(images, size, output) -> tuple[float, float]:
    """Wall and CPU seconds for ffmpeg to encode ``images`` written to its pipe as fast
    as it reads (the CPU seconds are ffmpeg's own, every thread)."""
    start, cpu = time.perf_counter(), _cpu_seconds(resource.RUSAGE_CHILDREN)
    process = subprocess.Popen(
        ffmpeg_command(size, False, output),
        stdin=subprocess.PIPE,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    for image in images:
        process.stdin.write(memoryview(image).cast("B"))
    process.stdin.close()
    if process.wait() != 0:
        raise RuntimeError("ffmpeg failed while benchmarking")
    return time.perf_counter() - start, _cpu_seconds(resource.RUSAGE_CHILDREN) - cpu


def video_rows(size=(640, 480), short: int = 30, long: int = 150, repeats: int = 3) -> list[dict]:
    """The rows: ms a frame of ``video`` and of ffmpeg alone once running, and their ratio."""
    images = [image for _, image in render_frames(range(long), size)]
    ours, alone, rendered = [], [], []
    with tempfile.TemporaryDirectory() as folder:
        out = Path(folder) / "bench.mp4"
        write_video(out, 2 / 60, size)  # warm up: the pipelines, the page cache
        for _ in range(repeats):
            times = {}
            for n in (short, long):
                start = time.perf_counter()
                write_video(out, n / 60, size)
                times[n] = time.perf_counter() - start
            ours.append((times[long] - times[short]) / (long - short))
            for runs, timed in ((alone, _ffmpeg_alone_seconds), (rendered, _render_seconds)):
                times = {n: timed(images[:n], size, out) for n in (short, long)}
                runs.append([(a - b) / (long - short) for a, b in zip(times[long], times[short])])
    ours_ms = 1000 * statistics.median(ours)
    alone_ms, alone_cpu = (1000 * statistics.median(r[k] for r in alone) for k in (0, 1))
    render_ms, render_cpu = (1000 * statistics.median(r[k] for r in rendered) for k in (0, 1))
    # Both use every core here (lavapipe's rasteriser is the CPU): the most a machine of
    # this many cores can do is their CPU time shared out over its cores.
    floor_ms = (alone_cpu + render_cpu) / (os.cpu_count() or 1)
    alone = [r[0] for r in alone]
    rendered = [r[0] for r in rendered]
    return [
        {
            "name": "the same frames rendered and read back, a frame",
            "size": f"{size[0]}x{size[1]}",
            "gpu_ms": None,
            "frame_ms": render_ms,
            "ratio": None,
            "frame_spread": [1000 * min(rendered), 1000 * max(rendered)],
            "cpu_ms": render_cpu,
            "note": f"(CPU {render_cpu:.2f} ms a frame, every thread)",
        },
        {
            "name": "ffmpeg alone, a frame (H.264, frames from memory)",
            "size": f"{size[0]}x{size[1]}",
            "gpu_ms": None,
            "frame_ms": alone_ms,
            "ratio": None,
            "frame_spread": [1000 * min(alone), 1000 * max(alone)],
            "cpu_ms": alone_cpu,
            "note": f"(CPU {alone_cpu:.2f} ms a frame, every thread)",
        },
        {
            "name": "video, a frame (rendered, read back, encoded)",
            "size": f"{size[0]}x{size[1]}",
            "gpu_ms": None,
            "frame_ms": ours_ms,
            "ratio": ours_ms / alone_ms,
            "frame_spread": [1000 * min(ours), 1000 * max(ours)],
            "floor_ms": floor_ms,
            "note": f"(the ratio: video / ffmpeg alone; the two parts' CPU time over "
            f"{os.cpu_count()} cores is {floor_ms:.2f} ms: video / it {ours_ms / floor_ms:.2f})",
        },
    ]


def _render_seconds(images, size, _output) -> tuple[float, float]:
    """Wall and CPU seconds (this process's, every thread) to render and read back as
    many frames as ``images`` holds."""
    start, cpu = time.perf_counter(), _cpu_seconds(resource.RUSAGE_SELF)
    for _ in render_frames(range(len(images)), size):
        pass
    return time.perf_counter() - start, _cpu_seconds(resource.RUSAGE_SELF) - cpu
