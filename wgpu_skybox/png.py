"""PNG output: encoding an image, and writing it atomically where it was checked to go.

The encoder writes 8-bit RGB (opaque images) or RGBA with no row filter and zlib at the
given level: about 2.5 ms a 640x480 frame at level 1 and 6 ms at level 6, two to three
times faster than Pillow's, and zlib releases the GIL, so frames encode in parallel.
"""

from __future__ import annotations

import struct
import zlib

import numpy as np

from .atomic_file import check_output_path, write_atomically

__all__ = ["check_output_path", "encode_png", "write_png"]

SNAPSHOT_LEVEL = 6  # a single snapshot: smaller files
SEQUENCE_LEVEL = 1  # frame sequences: speed first

_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def _chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))


def encode_png(image: np.ndarray, level: int = SNAPSHOT_LEVEL) -> bytes:
    """The PNG file of an HxWx3 or HxWx4 uint8 image (RGB when every alpha is 255)."""
    image = np.asarray(image)
    if image.dtype != np.uint8 or image.ndim != 3 or image.shape[2] not in (3, 4):
        raise ValueError(f"expected an HxWx3 or HxWx4 uint8 image, not {image.dtype} {image.shape}")
    if image.shape[2] == 4 and np.all(image[..., 3] == 255):
        image = image[..., :3]  # opaque: RGB is smaller and reads the same
    height, width, channels = image.shape
    rows = np.empty((height, width * channels + 1), np.uint8)
    rows[:, 0] = 0  # filter type 0 ("none") on every row
    rows[:, 1:] = image.reshape(height, -1)
    header = struct.pack(">IIBBBBB", width, height, 8, 2 if channels == 3 else 6, 0, 0, 0)
    return b"".join(
        (
            _SIGNATURE,
            _chunk(b"IHDR", header),
            _chunk(b"IDAT", zlib.compress(rows.tobytes(), level)),
            _chunk(b"IEND", b""),
        )
    )


def write_png(path, image: np.ndarray, level: int = SNAPSHOT_LEVEL) -> None:
    """Write an image to ``path`` as PNG; the file is never left half-written."""
    path = check_output_path(path)
    data = encode_png(image, level)
    write_atomically(path, lambda file: file.write(data))
