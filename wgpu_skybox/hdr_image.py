"""Reading float (HDR) sky images: Radiance ``.hdr`` here, OpenEXR through the [hdr] extra.

Radiance RGBE (Greg Ward's format) is small enough to read exactly: a text header
ending in a blank line, a resolution line ``-Y H +X W`` (rows top first), then H
scanlines of W (r, g, b, e) bytes, each flat or run-length encoded per channel. A
texel is ``(r, g, b) * 2^(e - 136)`` (``e = 0``: black).
"""

from __future__ import annotations

import re

import numpy as np

MAX_HEADER_BYTES = 1 << 16
# 16384 x 8192: a larger float panorama would take gigabytes before the GPU refuses it.
MAX_PIXELS = 1 << 27
_RESOLUTION = re.compile(rb"^-Y (\d+) \+X (\d+)$")


class HDRImageError(ValueError):
    """A float image that cannot be read; the message says why (the caller names the file)."""


def read_radiance(data: bytes) -> np.ndarray:
    """A Radiance RGBE file's bytes as HxWx3 float32."""
    width, height, start = _radiance_header(data)
    body = memoryview(data)[start:]
    # Even run-length encoded, a scanline takes some bytes: refuse a file too short for
    # the size it claims before allocating for it.
    shortest = 4 + 8 * -(-width // 127) if 8 <= width < 32768 else 4 * width
    if len(body) < height * shortest:
        raise HDRImageError(f"the file is too short for {width}x{height} scanlines")
    rgbe = _scanlines(body, width, height)
    exponent = rgbe[..., 3].astype(np.int32)
    scale = np.where(exponent > 0, np.ldexp(1.0, exponent - 136), 0.0).astype(np.float32)
    return rgbe[..., :3].astype(np.float32) * scale[..., None]


def hdr_size(path) -> tuple[int, int]:
    """(width, height) of a .hdr or .exr file, from its header only."""
    if str(path).lower().endswith(".exr"):
        low, high = _exr_window(path)
        return int(high[0] - low[0] + 1), int(high[1] - low[1] + 1)
    with open(path, "rb") as file:
        head = file.read(MAX_HEADER_BYTES + 64)
    width, height, _ = _radiance_header(head)
    return width, height


def _radiance_header(data: bytes) -> tuple[int, int, int]:
    """(width, height, offset of the first scanline), the size checked."""
    if not (data.startswith(b"#?RADIANCE") or data.startswith(b"#?RGBE")):
        raise HDRImageError("not a Radiance file (it must begin with #?RADIANCE)")
    end = data.find(b"\n\n", 0, MAX_HEADER_BYTES)
    if end < 0:
        raise HDRImageError("the Radiance header does not end (no blank line)")
    header = data[:end].split(b"\n")
    formats = [line for line in header if line.startswith(b"FORMAT=")]
    if formats and formats[-1] != b"FORMAT=32-bit_rle_rgbe":
        raise HDRImageError(f"unsupported format {formats[-1][7:].decode(errors='replace')!r}")
    newline = data.find(b"\n", end + 2)
    if newline < 0:
        raise HDRImageError("the file ends before its resolution line")
    match = _RESOLUTION.match(data[end + 2 : newline].strip())
    if match is None:
        raise HDRImageError("only the usual orientation (-Y H +X W, rows top first) is read")
    height, width = int(match[1]), int(match[2])
    if not (0 < width <= 65536 and 0 < height <= 65536):
        raise HDRImageError(f"a size of {width}x{height} is not an image's")
    _check_pixels(width, height)
    return width, height, newline + 1


def _check_pixels(width: int, height: int) -> None:
    if width * height > MAX_PIXELS:
        raise HDRImageError(f"{width}x{height} is more pixels than a sky needs")


def _scanlines(body: memoryview, width: int, height: int) -> np.ndarray:
    out = np.empty((height, width, 4), np.uint8)
    position = 0
    for row in range(height):
        head = bytes(body[position : position + 4])
        run_length = (
            8 <= width < 32768
            and len(head) == 4
            and head[0] == 2
            and head[1] == 2
            and (head[2] << 8 | head[3]) == width
        )
        if not run_length:  # a flat scanline: width x 4 bytes
            chunk = body[position : position + 4 * width]
            if len(chunk) < 4 * width:
                raise HDRImageError(f"the file ends in scanline {row + 1} of {height}")
            out[row] = np.frombuffer(chunk, np.uint8).reshape(width, 4)
            position += 4 * width
            continue
        position += 4
        for channel in range(4):  # each channel on its own: runs and literals
            x = 0
            while x < width:
                if position >= len(body):
                    raise HDRImageError(f"the file ends in scanline {row + 1} of {height}")
                count = body[position]
                position += 1
                if count > 128:  # a run of one value
                    count -= 128
                    if x + count > width or position >= len(body):
                        raise HDRImageError(f"scanline {row + 1} is damaged")
                    out[row, x : x + count, channel] = body[position]
                    position += 1
                else:
                    if count == 0 or x + count > width or position + count > len(body):
                        raise HDRImageError(f"scanline {row + 1} is damaged")
                    out[row, x : x + count, channel] = np.frombuffer(
                        body[position : position + count], np.uint8
                    )
                    position += count
                x += count
    return out


def _openexr():
    try:
        import OpenEXR
    except ImportError:
        raise HDRImageError(
            "reading OpenEXR needs the [hdr] extra: pip install 'wgpu-skybox[hdr]'"
        ) from None
    return OpenEXR


def _exr_window(path):
    """The data window ((x0, y0), (x1, y1)) of an OpenEXR file, its header only."""
    OpenEXR = _openexr()
    try:
        with OpenEXR.File(str(path), header_only=True) as file:
            return file.header()["dataWindow"]
    except Exception as exc:  # OpenEXR raises its own kinds
        raise HDRImageError(f"not a readable OpenEXR file ({exc})") from None


def read_exr(path) -> np.ndarray:
    """An OpenEXR file's RGB as HxWx3 float32 (needs the [hdr] extra: OpenEXR)."""
    OpenEXR = _openexr()
    width, height = hdr_size(path)
    _check_pixels(width, height)
    try:
        with OpenEXR.File(str(path)) as file:
            channels = file.channels()
            if "RGB" in channels:
                pixels = np.asarray(channels["RGB"].pixels)
            elif all(c in channels for c in "RGB"):
                pixels = np.stack([np.asarray(channels[c].pixels) for c in "RGB"], -1)
            else:
                raise HDRImageError(f"no R, G and B channels (it has {', '.join(channels)})")
    except HDRImageError:
        raise
    except Exception as exc:  # OpenEXR raises its own kinds
        raise HDRImageError(f"not a readable OpenEXR file ({exc})") from None
    return np.ascontiguousarray(pixels[..., :3], np.float32)
