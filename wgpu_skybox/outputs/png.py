"""PNG output: encoding an image, and writing it atomically where it was checked to go.

The encoder writes 8-bit RGB or RGBA with no row filter, deflated by ISA-L (the ``isal``
package) when it is installed, else by zlib at the same level. Chosen by measurement (a
1080p seed frame here: zlib 6 took 60 ms, more than rendering and reading the frame back,
56 ms; ISA-L level 2 takes 2.1 ms for a file 1.55 times as large, and zlib level 1 26 ms):
single snapshots are RGB at level 2, frame sequences RGBA as rendered (no conversion) at
level 1. Both compressors release the GIL, so frames encode in parallel with the
rendering.
"""

from __future__ import annotations

import struct
import zlib

import numpy as np

from ..runtime.atomic_file import check_output_path, write_atomically

try:  # optional: wheels exist for the common platforms; zlib is the fallback
    from isal import isal_zlib as _fast_zlib
except ImportError:  # pragma: no cover - depends on the platform
    _fast_zlib = None

__all__ = ["check_output_path", "encode_png", "write_png"]

SNAPSHOT_LEVEL = 2  # a single snapshot: well under the frame's own time
SEQUENCE_LEVEL = 1  # frame sequences: speed first

_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def _chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))


def _deflate(data: bytes, level: int) -> bytes:
    """A zlib stream of ``data``: ISA-L for the fast levels (1-3) when installed."""
    if _fast_zlib is not None and 1 <= level <= 3:
        return _fast_zlib.compress(data, level)
    return zlib.compress(data, level)


def encode_png(image: np.ndarray, level: int = SNAPSHOT_LEVEL, opaque_as_rgb: bool = True) -> bytes:
    """The PNG file of an HxWx3 or HxWx4 uint8 image.

    With ``opaque_as_rgb`` an image whose every alpha is 255 is written as RGB (smaller,
    and it reads the same); without it RGBA stays RGBA, which spares the conversion
    (frame sequences, where speed comes first).
    """
    image = np.asarray(image)
    if image.dtype != np.uint8 or image.ndim != 3 or image.shape[2] not in (3, 4):
        raise ValueError(f"expected an HxWx3 or HxWx4 uint8 image, not {image.dtype} {image.shape}")
    if opaque_as_rgb and image.shape[2] == 4 and np.all(image[..., 3] == 255):
        image = image[..., :3]
    height, width, channels = image.shape
    rows = np.empty((height, width * channels + 1), np.uint8)
    rows[:, 0] = 0  # filter type 0 ("none") on every row
    rows[:, 1:] = image.reshape(height, -1)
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
    write_atomically(path, lambda file: file.write(data), through_links=True)
