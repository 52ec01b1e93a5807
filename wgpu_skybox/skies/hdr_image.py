"""Reading float (HDR) sky images: Radiance ``.hdr`` here, OpenEXR through the [hdr] extra.

Radiance RGBE (Greg Ward's format) is small enough to read exactly: a text header
ending in a blank line, a resolution line ``-Y H +X W`` (rows top first), then H
scanlines of W (r, g, b, e) bytes, each flat or run-length encoded per channel. A
texel is ``(r, g, b) * 2^(e - 136)`` (``e = 0``: black).
"""

from __future__ import annotations

import os
import re
import sys
from contextlib import contextmanager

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


@contextmanager
def _quiet(said: list):
    """OpenEXR's C++ core prints its own diagnostics (on both stdout and stderr): they
    are caught here, so the user sees one line of ours, and kept in ``said`` for it."""
    import tempfile

    sys.stdout.flush()
    sys.stderr.flush()
    with tempfile.TemporaryFile() as caught:
        saved = [os.dup(1), os.dup(2)]
        try:
            os.dup2(caught.fileno(), 1)
            os.dup2(caught.fileno(), 2)
            yield
        finally:
            os.dup2(saved[0], 1)
            os.dup2(saved[1], 2)
            for fd in saved:
                os.close(fd)
            caught.seek(0)
            said.extend(caught.read(1 << 16).decode(errors="replace").splitlines())


def _exr_reason(exc, said) -> str:
    """OpenEXR's own word for what is wrong: its last diagnostic, else its exception."""
    lines = [line.split(") ", 1)[-1].strip() for line in said if line.strip()]
    text = lines[-1] if lines else str(exc)
    return text.strip().rstrip(".")[:160] or type(exc).__name__


def _exr_window(path):
    """The data window ((x0, y0), (x1, y1)) of an OpenEXR file, its header only."""
    OpenEXR = _openexr()
    said = []
    try:
        with _quiet(said), OpenEXR.File(str(path), header_only=True) as file:
            return file.header()["dataWindow"]
    except Exception as exc:  # OpenEXR raises its own kinds
        raise HDRImageError(f"not a readable OpenEXR file ({_exr_reason(exc, said)})") from None


# The luminance weights of Rec. 709 primaries (OpenEXR's default chromaticities).
REC709_LUMINANCE = (0.2126, 0.7152, 0.0722)


def luminance_weights(chromaticities) -> tuple:
    """The Y row of the RGB-to-XYZ matrix of an OpenEXR ``chromaticities`` attribute
    (red, green, blue and white as CIE xy), as OpenEXR's RgbaYca computes it."""
    if chromaticities is None:
        return REC709_LUMINANCE
    values = np.asarray(chromaticities, np.float64).reshape(4, 2)
    xy, white = values[:3], values[3]
    primaries = np.stack([xy[:, 0] / xy[:, 1], np.ones(3), (1 - xy.sum(1)) / xy[:, 1]])
    white_xyz = np.array([white[0] / white[1], 1.0, (1 - white.sum()) / white[1]])
    scale = np.linalg.solve(primaries, white_xyz)
    return tuple(float(w) for w in primaries[1] * scale)


def _full_size(channel, width: int, height: int) -> np.ndarray:
    """A channel's pixels at the image's size: subsampled chroma repeated to fill it."""
    pixels = np.asarray(channel.pixels, np.float32)
    if pixels.ndim != 2:
        raise HDRImageError("a luminance or chroma channel holds more than one value")
    ys, xs = max(1, int(channel.ySampling)), max(1, int(channel.xSampling))
    pixels = np.repeat(np.repeat(pixels, ys, axis=0), xs, axis=1)[:height, :width]
    if pixels.shape != (height, width):
        raise HDRImageError("a channel does not cover the image")
    return pixels


def _exr_rgb(channels, header, width: int, height: int) -> np.ndarray:
    """RGB from the channel sets OpenEXR images use: RGB or RGBA (grouped by the
    binding, or one channel each), Y (grey), or Y with RY and BY (luminance and
    chroma, chroma often subsampled); alpha is ignored."""
    for group in ("RGB", "RGBA"):
        if group in channels:
            pixels = np.asarray(channels[group].pixels)
            return np.asarray(pixels[..., :3], np.float32)
    if all(c in channels for c in "RGB"):
        return np.stack([_full_size(channels[c], width, height) for c in "RGB"], -1)
    if "Y" in channels:
        y = _full_size(channels["Y"], width, height)
        if "RY" not in channels or "BY" not in channels:
            return np.repeat(y[..., None], 3, axis=-1)
        weights = luminance_weights(header.get("chromaticities"))
        r = (_full_size(channels["RY"], width, height) + 1.0) * y
        b = (_full_size(channels["BY"], width, height) + 1.0) * y
        g = (y - r * weights[0] - b * weights[2]) / weights[1]
        return np.stack([r, g, b], -1)
    raise HDRImageError(
        f"no colour channels (it has {', '.join(channels)}; RGB, RGBA, Y or Y/RY/BY are read)"
    )


def read_exr_attributes(path) -> dict:
    """An OpenEXR file's header attributes, its pixels unread: name -> value (a string,
    a number, or a numpy array for a vector)."""
    OpenEXR = _openexr()
    said = []
    try:
        with _quiet(said), OpenEXR.File(str(path), header_only=True) as file:
            return dict(file.header())
    except Exception as exc:  # OpenEXR raises its own kinds
        raise HDRImageError(f"not a readable OpenEXR file ({_exr_reason(exc, said)})") from None


def read_exr(path) -> np.ndarray:
    """An OpenEXR file's colour as HxWx3 float32 (needs the [hdr] extra: OpenEXR)."""
    OpenEXR = _openexr()
    width, height = hdr_size(path)
    _check_pixels(width, height)
    said = []
    try:
        with _quiet(said), OpenEXR.File(str(path)) as file:
            rgb = _exr_rgb(file.channels(), file.header(), width, height)
    except HDRImageError:
        raise
    except Exception as exc:  # OpenEXR raises its own kinds
        raise HDRImageError(f"not a readable OpenEXR file ({_exr_reason(exc, said)})") from None
    if rgb.shape != (height, width, 3):
        raise HDRImageError(f"its pixels are {rgb.shape[1]}x{rgb.shape[0]}, not {width}x{height}")
    return np.ascontiguousarray(rgb, np.float32)


def encode_radiance(image: np.ndarray) -> bytes:
    """HxWx3 float colours as a Radiance RGBE file (flat scanlines, rows top first):
    each texel's largest channel sets the shared exponent, 8 bits of mantissa each."""
    height, width = image.shape[:2]
    colours = np.maximum(np.asarray(image, np.float64), 0.0)
    largest = colours.max(axis=-1)
    mantissa, exponent = np.frexp(largest)  # largest = mantissa * 2^exponent, [0.5, 1)
    lit = largest > 1e-32
    scale = np.where(lit, 256.0 / np.exp2(exponent.astype(np.float64)), 0.0)
    rgbe = np.zeros((height, width, 4), np.uint8)
    rgbe[..., :3] = np.clip(colours * scale[..., None], 0, 255).astype(np.uint8)
    rgbe[..., 3] = np.where(lit, np.clip(exponent + 128, 0, 255), 0).astype(np.uint8)
    header = b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n" + f"-Y {height} +X {width}\n".encode()
    return header + rgbe.tobytes()


def encode_exr(image: np.ndarray, half: bool = True, attributes: dict | None = None) -> bytes:
    """HxWx3 float colours as an OpenEXR file (ZIP-compressed, half or full floats).

    ``attributes``: more header attributes, name -> a str (string), a float (float), an
    int (int) or three floats (v3f)."""
    import tempfile

    OpenEXR = _openexr()
    pixels = np.ascontiguousarray(image, np.float16 if half else np.float32)
    extra = {}
    for name, value in (attributes or {}).items():
        if isinstance(value, (tuple, list, np.ndarray)):
            value = np.asarray(value, np.float32).reshape(3)  # OpenEXR's binding: v3f
        extra[name] = value
    with tempfile.TemporaryDirectory() as folder:
        path = os.path.join(folder, "sky.exr")
        said: list = []
        try:
            header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
            header |= extra
            with _quiet(said), OpenEXR.File(header, {"RGB": pixels}) as file:
                file.write(path)
        except Exception as exc:  # OpenEXR raises its own kinds
            raise HDRImageError(f"OpenEXR could not write it ({_exr_reason(exc, said)})") from None
        with open(path, "rb") as file:
            return file.read()
