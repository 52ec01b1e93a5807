"""``wgpu-skybox video``: the animation as an MP4 file, frame N showing t = N / 60.

Frames come from ``render_frames``, so frame N of the video is ``snapshot --frame N``;
ffmpeg (the one imageio-ffmpeg's wheel carries: ``pip install 'wgpu-skybox[video]'``)
encodes them in its own process, fed through a pipe, while the next frame renders.
H.264 in yuv420p by default (plays everywhere); ``lossless`` keeps every RGB value
(libx264rgb, crf 0).
The file is written under a temporary name in the same folder and renamed only when
ffmpeg has finished it (exit status 0).
"""

from __future__ import annotations

import contextlib
import errno
import os
import queue
import re
import shutil
import subprocess
import tempfile
import threading
from pathlib import Path

from ..model.timeline import FRAMES_PER_SECOND, MAX_TIME
from ..runtime.atomic_file import check_output_path, temporary_name, written_path
from ..runtime.messages import printable, quoted_path
from .frames import render_frames

MAX_SECONDS = 24 * 3600.0


class VideoUnavailableError(ValueError):
    """imageio-ffmpeg is not installed."""


def _ffmpeg():
    """imageio-ffmpeg, once the ffmpeg it would run is known to be a program."""
    try:
        import imageio_ffmpeg
    except ImportError:
        raise VideoUnavailableError(
            "video needs imageio-ffmpeg, whose wheel carries ffmpeg: "
            "pip install 'wgpu-skybox[video]'"
        ) from None
    given = os.environ.get("IMAGEIO_FFMPEG_EXE")
    try:
        exe = imageio_ffmpeg.get_ffmpeg_exe()
    except RuntimeError:
        raise VideoUnavailableError(
            "no ffmpeg found: pip install 'wgpu-skybox[video]' (its wheel carries one)"
        ) from None
    if not (shutil.which(exe) or (os.path.isfile(exe) and os.access(exe, os.X_OK))):
        where = f"IMAGEIO_FFMPEG_EXE names {quoted_path(given)}" if given else quoted_path(exe)
        raise VideoUnavailableError(
            f"ffmpeg cannot be run: {where}, which is not a program; unset it or point it at ffmpeg"
        )
    return imageio_ffmpeg


def _last_word(diagnostics) -> str:
    """ffmpeg's last line of diagnostics, printable and short."""
    diagnostics.seek(0)
    lines = [
        line.strip() for line in diagnostics.read(1 << 16).decode(errors="replace").splitlines()
    ]
    lines = [line for line in lines if line]
    # "[out#0/mp4 @ 0x55e4818afa80] Error closing file: ...": the words, not the tag
    last = re.sub(r"^\[[^\]]*\]\s*", "", lines[-1]) if lines else ""
    return printable(last)[:160]


class _PipeWriter:
    """Frames written to ffmpeg's standard input by a thread of their own, so that the
    next frame renders while ffmpeg takes this one (at most two wait in between)."""

    def __init__(self, pipe):
        self.pipe, self.stopped = pipe, False
        self.queue: queue.Queue = queue.Queue(maxsize=2)
        self.thread = threading.Thread(target=self._run, name="ffmpeg writer", daemon=True)
        self.thread.start()

    def _run(self) -> None:
        while (image := self.queue.get()) is not None:
            if self.stopped:
                continue  # drain what is left; nothing more reaches the pipe
            try:
                self.pipe.write(memoryview(image).cast("B"))
            except (BrokenPipeError, ValueError):  # ffmpeg has gone, or the pipe closed
                self.stopped = True
        with contextlib.suppress(OSError, ValueError):
            self.pipe.close()

    def put(self, image) -> bool:
        """Queue a frame (waiting while two are queued); False once ffmpeg has stopped."""
        if self.stopped:
            return False
        self.queue.put(image)
        return not self.stopped

    def close(self) -> None:
        """Wait until every queued frame is written, then close the pipe."""
        self.queue.put(None)
        self.thread.join()

    def abandon(self) -> None:
        """Stop writing (an interruption or a failure): the thread ends at once."""
        self.stopped = True
        with contextlib.suppress(queue.Empty):
            while True:  # the frames still queued are dropped, so the end marker fits
                self.queue.get_nowait()
        with contextlib.suppress(queue.Full):
            self.queue.put_nowait(None)
        self.thread.join(timeout=5)


def frame_count(seconds: float) -> int:
    """The frames of ``seconds`` of the seed's 60 fps clock (at least one)."""
    from ..runtime.arguments import check_number

    seconds = check_number(seconds, "seconds", 1 / FRAMES_PER_SECOND, min(MAX_SECONDS, MAX_TIME))
    return max(1, round(seconds * FRAMES_PER_SECOND))


def ffmpeg_command(size, lossless: bool, output) -> list[str]:
    """ffmpeg encoding raw RGBA frames of ``size`` from its standard input into ``output``.

    The frames go in as rendered (RGBA: ffmpeg drops the alpha), so no copy is made of
    each. H.264 in yuv420p, or libx264rgb at crf 0 when ``lossless``.
    """
    exe = _ffmpeg().get_ffmpeg_exe()
    if lossless:
        codec, pixels = "libx264rgb", "rgb24"
        quality = ["-crf", "0", "-preset", "ultrafast"]
    else:
        codec, pixels = "libx264", "yuv420p"
        quality = ["-crf", "18", "-preset", "veryfast"]
    return [
        exe, "-y", "-hide_banner", "-loglevel", "error", "-nostdin",
        "-f", "rawvideo", "-pix_fmt", "rgba", "-s", f"{size[0]}x{size[1]}",
        "-r", str(FRAMES_PER_SECOND), "-i", "-",
        "-an", "-vcodec", codec, "-pix_fmt", pixels, *quality, "-f", "mp4",
        os.fsdecode(output),
    ]  # fmt: skip


def write_video(path, seconds: float, size=(640, 480), lossless: bool = False, **options) -> int:
    """Write frames 0 .. N-1 (N = seconds x 60) to an MP4 at ``path``; returns N.

    ``options`` are render_frames' (camera, material, scene, settings).
    """
    named = check_output_path(path, ".mp4")
    path = written_path(named)  # through a symlink, to its file (the link stays)
    count = frame_count(seconds)
    if not lossless and (size[0] % 2 or size[1] % 2):
        raise ValueError("H.264 in yuv420p needs an even width and height (or use --lossless)")
    temporary = path.parent / temporary_name(path)
    command = ffmpeg_command(size, lossless, temporary)
    with tempfile.TemporaryFile() as diagnostics:
        process = subprocess.Popen(
            command,
            stdin=subprocess.PIPE,
            stdout=subprocess.DEVNULL,
            stderr=diagnostics,
            start_new_session=True,  # a Ctrl-C is ours to handle, not ffmpeg's
        )
        # ffmpeg's diagnostics go to a file (our one line quotes its last), and its
        # exit status says whether the file is whole.
        writer = _PipeWriter(process.stdin)
        try:
            for _, image in render_frames(range(count), size, **options):
                if not writer.put(image):  # ffmpeg stopped early: its exit status says why
                    break
            writer.close()
            status = process.wait()
            if status != 0:
                word = _last_word(diagnostics)
                raise OSError(
                    errno.EIO, f"ffmpeg stopped: {word}" if word else "ffmpeg stopped", str(named)
                )
            os.replace(temporary, path)
        except BaseException:
            if process.poll() is None:
                process.kill()
            writer.abandon()
            process.wait()
            with contextlib.suppress(OSError):
                Path(temporary).unlink()
            raise
    return count
