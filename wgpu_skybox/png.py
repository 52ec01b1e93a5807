"""PNG output: checking where it goes, and writing it atomically."""

from __future__ import annotations

import numpy as np

from .atomic_file import check_output_path, write_atomically

__all__ = ["check_output_path", "write_png"]


def write_png(path, image: np.ndarray) -> None:
    """Write an HxWx3 or HxWx4 uint8 image to ``path``; OUT is never left half-written."""
    path = check_output_path(path)
    if image.ndim == 3 and image.shape[2] == 4 and np.all(image[..., 3] == 255):
        image = image[..., :3]  # opaque: RGB is smaller and reads the same
    from PIL import Image

    picture = Image.fromarray(np.ascontiguousarray(image))
    write_atomically(path, lambda file: picture.save(file, format="PNG"))
