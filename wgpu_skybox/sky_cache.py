"""The baked sky on disk: a static sky is baked once and reused by later runs.

Files live in the user's cache folder ($XDG_CACHE_HOME or ~/.cache, then
wgpu-skybox/), named by a hash of everything the texels depend on. Set
WGPU_SKYBOX_CACHE=0 to neither read nor write it. A damaged file is ignored.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

import numpy as np

from .atomic_file import write_atomically
from .bake import TEXEL_DTYPES

CACHE_VERSION = 1  # bump when the sky formula or the bake changes


def cache_folder() -> Path | None:
    """Where baked skies are kept, or None when caching is switched off."""
    if os.environ.get("WGPU_SKYBOX_CACHE", "1") in ("0", "false", "no", "off"):
        return None
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "wgpu-skybox"


def cache_path(cube) -> Path | None:
    """The file a CubemapPlan's texels are stored in (None: caching is off)."""
    folder = cache_folder()
    if folder is None:
        return None
    key = json.dumps(
        [CACHE_VERSION, cube.size, cube.format, cube.quantize, [round(c, 15) for c in cube.sun]]
    )
    digest = hashlib.sha256(key.encode()).hexdigest()[:24]
    return folder / f"sky-{cube.size}-{cube.format}-{digest}.npy"


def load_faces(cube) -> np.ndarray | None:
    """The cached texels for ``cube``, or None (absent, off, or not readable)."""
    path = cache_path(cube)
    if path is None or not path.is_file():
        return None
    try:
        faces = np.load(path, allow_pickle=False)
    except (OSError, ValueError):
        return None
    expected = (6, cube.size, cube.size, 4)
    if faces.shape != expected or faces.dtype != TEXEL_DTYPES[cube.format]:
        return None
    return faces


def store_faces(cube, faces: np.ndarray) -> None:
    """Keep the texels for later runs; failure to write is not an error."""
    path = cache_path(cube)
    if path is None:
        return
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        write_atomically(path, lambda file: np.save(file, faces, allow_pickle=False))
    except OSError:
        pass  # a read-only home folder only costs the next run a bake
