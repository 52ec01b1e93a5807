"""PNG output: encoding an image, and writing it atomically where it was checked to go.

The encoder writes 8-bit RGB (opaque images) or RGBA with no row filter. Frame sequences
ask for speed (``SEQUENCE_LEVEL``): their rows are deflated by ISA-L (the ``isal``
package, about five times faster than zlib's fastest level for the same size) when it
is installed, else by zlib at level 1. Single snapshots ask for size (zlib level 6).
Both compressors release the GIL, so frames encode in parallel with the rendering.
"""

from __future__ import annotations

import struct
import zlib

import numpy as np

from .atomic_file import check_output_path, write_atomically

try:  # optional: wheels exist for the common platforms; zlib is the fallback
    from isal import isal_zlib as _fast_zlib
except ImportError:  # pragma: no cover - depends on the platform
    _fast_zlib = None

__all__ = ["check_output_path", "encode_png", "write_png"]

SNAPSHOT_LEVEL = 6  # a single snapshot: smaller files
SEQUENCE_LEVEL = 1  # frame sequences: speed first

_SIGNATURE = b"\x89PNG\r\n\x1a\n"
_OPAQUE = np.uint32(0xFF000000)  # an RGBA texel read as a little-endian uint32


def _chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))


def _deflate(data: bytes, level: int) -> bytes:
    """A zlib stream of ``data``: ISA-L for the fast levels (1-3) when installed."""
    if _fast_zlib is not None and 1 <= level <= 3:
        return _fast_zlib.compress(data, level)
    return zlib.compress(data, level)


def _is_opaque(image: np.ndarray) -> bool:
    if image.flags.c_contiguous:  # one uint32 compare a texel, not a strided byte slice
        return bool((image.view("<u4") >= _OPAQUE).all())
    return bool(np.all(image[..., 3] == 255))


def _rgb_bytes(image: np.ndarray) -> np.ndarray:
    """The RGB bytes of an HxWx4 image, as an H x 3W array.

    Slicing off alpha byte by byte is a slow strided copy; instead every four texels,
    read as little-endian uint32 words, are shifted into three words.
    """
    height, width = image.shape[:2]
    texels = height * width
    if not image.flags.c_contiguous or texels % 4:
        return np.ascontiguousarray(image[..., :3]).reshape(height, -1)
    words = image.view("<u4").reshape(-1, 4)
    a, b, c, d = words[:, 0], words[:, 1], words[:, 2], words[:, 3]
    packed = np.empty((texels // 4, 3), "<u4")
    packed[:, 0] = (a & 0xFFFFFF) | (b << 24)
    packed[:, 1] = ((b >> 8) & 0xFFFF) | (c << 16)
    packed[:, 2] = ((c >> 16) & 0xFF) | (d << 8)
    return packed.view(np.uint8).reshape(height, width * 3)


def encode_png(image: np.ndarray, level: int = SNAPSHOT_LEVEL) -> bytes:
    """The PNG file of an HxWx3 or HxWx4 uint8 image (RGB when every alpha is 255)."""
    image = np.asarray(image)
    if image.dtype != np.uint8 or image.ndim != 3 or image.shape[2] not in (3, 4):
        raise ValueError(f"expected an HxWx3 or HxWx4 uint8 image, not {image.dtype} {image.shape}")
    height, width, channels = image.shape
    if channels == 4 and _is_opaque(image):
        pixels, channels = _rgb_bytes(image), 3  # opaque: RGB is smaller and reads the same
    else:
        pixels = image.reshape(height, -1)
    rows = np.empty((height, width * channels + 1), np.uint8)
    rows[:, 0] = 0  # filter type 0 ("none") on every row
    rows[:, 1:] = pixels
    header = struct.pack(">IIBBBBB", width, height, 8, 2 if channels == 3 else 6, 0, 0, 0)
    return b"".join(
        (
            _SIGNATURE,
            _chunk(b"IHDR", header),
            _chunk(b"IDAT", _deflate(rows.data, level)),
            _chunk(b"IEND", b""),
        )
    )


def write_png(path, image: np.ndarray, level: int = SNAPSHOT_LEVEL) -> None:
    """Write an image to ``path`` as PNG; the file is never left half-written."""
    path = check_output_path(path)
    data = encode_png(image, level)
    write_atomically(path, lambda file: file.write(data))
