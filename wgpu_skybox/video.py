"""``wgpu-skybox video``: the animation as an MP4 file, frame N showing t = N / 60.

Frames come from ``render_frames``, so frame N of the video is ``snapshot --frame N``;
ffmpeg (the one imageio-ffmpeg's wheel carries: ``pip install 'wgpu-skybox[video]'``)
encodes them in its own process while the next frame renders. H.264 in yuv420p by
default (plays everywhere); ``lossless`` keeps every RGB value (libx264rgb, crf 0).
The file is written under a temporary name in the same folder and renamed when done.
"""

from __future__ import annotations

import contextlib
import os
from pathlib import Path

from .atomic_file import check_output_path, temporary_name
from .frames import render_frames
from .timeline import FRAMES_PER_SECOND, MAX_TIME

MAX_SECONDS = 24 * 3600.0


class VideoUnavailableError(ValueError):
    """imageio-ffmpeg is not installed."""


def _ffmpeg():
    try:
        import imageio_ffmpeg
    except ImportError:
        raise VideoUnavailableError(
            "video needs imageio-ffmpeg, whose wheel carries ffmpeg: "
            "pip install 'wgpu-skybox[video]'"
        ) from None
    return imageio_ffmpeg


def frame_count(seconds: float) -> int:
    """The frames of ``seconds`` of the seed's 60 fps clock (at least one)."""
    from .arguments import check_number

    seconds = check_number(seconds, "seconds", 1 / FRAMES_PER_SECOND, min(MAX_SECONDS, MAX_TIME))
    return max(1, round(seconds * FRAMES_PER_SECOND))


def write_video(path, seconds: float, size=(640, 480), lossless: bool = False, **options) -> int:
    """Write frames 0 .. N-1 (N = seconds x 60) to an MP4 at ``path``; returns N.

    ``options`` are render_frames' (camera, material, scene, settings).
    """
    path = check_output_path(path, ".mp4")
    count = frame_count(seconds)
    if not lossless and (size[0] % 2 or size[1] % 2):
        raise ValueError("H.264 in yuv420p needs an even width and height (or use --lossless)")
    ffmpeg = _ffmpeg()
    if lossless:
        codec, pixels = "libx264rgb", "rgb24"
        quality = ["-crf", "0", "-preset", "ultrafast"]
    else:
        codec, pixels = "libx264", "yuv420p"
        quality = ["-crf", "18", "-preset", "veryfast"]
    temporary = path.parent / temporary_name(path)
    writer = ffmpeg.write_frames(
        str(temporary),
        tuple(size),
        fps=FRAMES_PER_SECOND,
        codec=codec,
        pix_fmt_in="rgb24",
        pix_fmt_out=pixels,
        macro_block_size=1,  # keep the size as asked (no rounding up to 16)
        quality=None,  # the crf below says it
        output_params=[*quality, "-f", "mp4"],
        ffmpeg_log_level="error",
    )
    try:
        try:
            writer.send(None)  # starts ffmpeg
            for _, image in render_frames(range(count), size, **options):
                writer.send(image[..., :3].tobytes())
            writer.close()
        except OSError as exc:  # ffmpeg stopped: its own message is a page long
            raise OSError(
                exc.errno, "ffmpeg could not write the video (is the disk full?)", str(path)
            ) from None
        os.replace(temporary, path)
    except BaseException:
        writer.close()
        with contextlib.suppress(OSError):
            Path(temporary).unlink()
        raise
    return count
