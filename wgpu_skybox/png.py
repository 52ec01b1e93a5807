"""PNG output: checking where it goes, and writing it atomically."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
from PIL import Image

from .atomic_file import write_atomically


def check_output_path(path) -> Path:
    """Raise ValueError unless ``path`` names a .png file in an existing, writable folder."""
    path = Path(path)
    if path.suffix.lower() != ".png":
        raise ValueError(f"the output file must end in .png: {str(path)!r}")
    if path.is_dir():
        raise ValueError(f"the output path is a folder, not a file: {str(path)!r}")
    folder = path.parent
    if not folder.is_dir():
        raise ValueError(f"the output folder does not exist: {str(folder)!r}")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise ValueError(f"the output folder is not writable: {str(folder)!r}")
    if path.exists() and not os.access(path, os.W_OK):
        raise ValueError(f"the output file is not writable: {str(path)!r}")
    return path


def write_png(path, image: np.ndarray) -> None:
    """Write an HxWx3 or HxWx4 uint8 image to ``path``; OUT is never left half-written."""
    path = check_output_path(path)
    if image.ndim == 3 and image.shape[2] == 4 and np.all(image[..., 3] == 255):
        image = image[..., :3]  # opaque: RGB is smaller and reads the same
    picture = Image.fromarray(np.ascontiguousarray(image))
    write_atomically(path, lambda file: picture.save(file, format="PNG"))
