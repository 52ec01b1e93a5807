"""Many frames in one run: a frame range rendered once, encoded in parallel, written atomically.

``render_frames`` yields the images of frames A .. B-1 (frame N shows t = N / 60, as the
window and ``snapshot --frame N`` do); ``write_frames`` writes them to files named by a
printf pattern (``out_%04d.png``), encoding PNGs on worker threads while the next frame
renders. The device keeps rendering while the compressor (which releases the GIL)
works, at the lowest priority so that it fills the gaps the renderer leaves.
"""

from __future__ import annotations

import collections
import contextlib
import os
import re
import sys
from collections.abc import Callable, Iterator
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from ..gpu.offscreen import OffscreenRenderer
from ..model.camera import Camera
from ..model.scene import SEED_SCENE, Scene
from ..model.settings import RenderSettings
from ..model.timeline import MAX_FRAME, frame_time
from ..runtime.arguments import Material, Size, check_instance
from .png import SEQUENCE_LEVEL, check_output_path, encode_png

_PATTERN = re.compile(r"%0?\d*d")
ENCODE_THREADS = 2
MAX_FRAMES_IN_FLIGHT = 2 * ENCODE_THREADS  # images waiting to be written, at most


def parse_frame_range(text: str) -> range:
    """``"A:B"`` as range(A, B): frames A, A + 1, ..., B - 1 (B > A >= 0)."""
    match = re.fullmatch(r"\s*(\d{1,10})\s*:\s*(\d{1,10})\s*", text)
    if match is None:
        raise ValueError(f"--frames takes A:B, two whole numbers, not {text[:40]!r}")
    first, stop = int(match[1]), int(match[2])
    if not first < stop <= MAX_FRAME + 1:
        raise ValueError(f"--frames A:B needs 0 <= A < B <= {MAX_FRAME + 1}, not {text[:40]!r}")
    return range(first, stop)


def frame_paths(pattern: str, frames: range) -> Callable[[int], str]:
    """The file name of each frame: ``pattern`` with its one ``%d`` (``%04d``, ...) filled.

    Raises ValueError unless the pattern has exactly one such field and the first and
    the last names can be written (checked before anything renders).
    """
    if not isinstance(pattern, (str, os.PathLike)):
        raise TypeError(
            f"pattern must be a file name with one %d field (str), not {type(pattern).__name__}"
        )
    _check_frames(frames)
    if len(_PATTERN.findall(str(pattern))) != 1 or str(pattern).count("%") != 1:
        raise ValueError(
            f"with --frames the output name needs one frame-number field such as %04d "
            f"(out_%04d.png), not {str(pattern)[:80]!r}"
        )

    def name(frame: int) -> str:
        return str(pattern) % frame

    for frame in (frames[0], frames[-1]):
        check_output_path(name(frame))
    _check_names_taken(str(pattern), frames, name)
    return name


def _check_names_taken(pattern: str, frames: range, name) -> None:
    """Every frame's name as the folder has it now: a folder or a link to something
    that is not a file under a name of the range was found only when its frame came
    (frames written before it). One listing of the folder, however long the range."""
    folder, file_pattern = os.path.split(pattern)
    if "%" not in file_pattern:  # the number names folders: each is checked as written
        return
    head, field_and_tail = file_pattern.split("%", 1)
    tail = _PATTERN.sub("", "%" + field_and_tail, count=1)
    numbered = re.compile(re.escape(head) + r"(\d+)" + re.escape(tail) + r"\Z")
    try:
        entries = list(os.scandir(folder or "."))
    except OSError:
        return  # check_output_path above has said what is wrong with the folder
    for entry in entries:
        match = numbered.match(entry.name)
        if match is None or entry.is_file(follow_symlinks=False):
            continue  # not a frame's, or a file the frame replaces
        frame = int(match[1])
        if frame in frames and os.path.basename(name(frame)) == entry.name:
            check_output_path(name(frame))


def _check_frames(frames) -> range:
    check_instance(frames, "frames", range)
    if len(frames) == 0:
        raise ValueError(f"frames must hold at least one frame, not the empty {frames}")
    if frames.start < 0 or frames[-1] > MAX_FRAME:
        raise ValueError(f"frames must lie in 0 .. {MAX_FRAME}, not {frames}")
    return frames


def render_frames(
    frames: range,
    size: Size = (640, 480),
    camera: Camera | Callable[[float], Camera] | None = None,
    material: Material | None = None,
    *,
    scene: Scene = SEED_SCENE,
    settings: RenderSettings | None = None,
) -> Iterator[tuple[int, np.ndarray]]:
    """Yield (frame, HxWx4 image) for each frame of ``frames``, one renderer for all.

    ``camera`` is a Camera for every frame, a function of the time giving each
    frame's, or None for the scene's own (the seed's orbit).
    """
    _check_frames(frames)  # now, not when the first frame is asked for
    renderer = OffscreenRenderer(scene=scene, settings=settings)
    return _frames(renderer, frames, size, camera, material)


def overlaps_readback(device) -> bool:
    """Whether a sequence reads each frame back while the next renders.

    Not on a CPU adapter (lavapipe): its rasteriser already keeps every core busy, so
    the copy out of the mapped buffer only competes with it (``bench speed`` measured
    1.02-1.12 times the in-order time at 1080p to 4K). On a GPU the copy runs on the
    CPU while the GPU draws.
    """
    return device.adapter.info.get("adapter_type") != "CPU"


def _frames(renderer, frames, size, camera, material) -> Iterator[tuple[int, np.ndarray]]:
    def shots():
        for frame in frames:
            time = frame_time(frame)
            yield time, camera(time) if callable(camera) else camera

    if overlaps_readback(renderer.device):
        yield from zip(frames, renderer.render_sequence(shots(), size, material))
        return
    for frame, (time, view) in zip(frames, shots()):
        yield frame, renderer.render(time, size, view, material)


def write_frames(
    pattern: str,
    frames: range,
    size: Size = (640, 480),
    camera: Camera | Callable[[float], Camera] | None = None,
    material: Material | None = None,
    *,
    progress: bool = False,
    **render_options,
) -> int:
    """Render ``frames`` into files named by ``pattern``; returns the number written.

    ``size``, ``camera``, ``material`` and ``render_options`` (scene, settings) are
    render_frames', in its order; ``progress`` (by name) draws a bar on stderr.
    """
    check_instance(progress, "progress", bool)
    name = frame_paths(pattern, frames)
    from ..runtime.atomic_file import write_atomically

    def write(frame: int, image: np.ndarray) -> None:
        data = encode_png(image, SEQUENCE_LEVEL, opaque_as_rgb=False)  # speed first
        write_atomically(name(frame), lambda file: file.write(data), through_links=True)

    done = 0
    pool = ThreadPoolExecutor(ENCODE_THREADS, "png", initializer=_yield_to_rendering)
    with pool:
        pending = collections.deque()
        try:
            for frame, image in render_frames(frames, size, camera, material, **render_options):
                pending.append(pool.submit(write, frame, image))
                while len(pending) > MAX_FRAMES_IN_FLIGHT:  # bounded memory
                    pending.popleft().result()
                    done += 1
                    if progress:
                        _draw_progress(done, len(frames))
            while pending:
                pending.popleft().result()
                done += 1
                if progress:
                    _draw_progress(done, len(frames))
        except BaseException:
            for future in pending:
                future.cancel()
            raise
    if progress:
        print(file=sys.stderr)
    return done


def _yield_to_rendering() -> None:
    """Run this encoder thread at the lowest priority (Linux, where nice is per thread).

    The renderer's threads (lavapipe's included) share the same cores; an encoder that
    preempts one of them delays the whole frame, while at nice 19 it fills the gaps
    the renderer leaves (measured with the mesh sphere and RGB frames: 0.74 of the
    render-and-readback rate at nice 0, 0.81 to 0.89 at nice 19).
    """
    if sys.platform.startswith("linux"):
        import os
        import threading

        with contextlib.suppress(OSError):
            os.setpriority(os.PRIO_PROCESS, threading.get_native_id(), 19)


def _draw_progress(done: int, total: int, width: int = 40) -> None:
    filled = width * done // total
    bar = "#" * filled + "." * (width - filled)
    print(f"\r[{bar}] {done}/{total} frames", end="", file=sys.stderr, flush=True)
