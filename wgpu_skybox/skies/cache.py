"""The baked sky on disk: a static sky is baked once and reused by later runs.

Files live in ``$XDG_CACHE_HOME/wgpu-skybox`` (an absolute XDG_CACHE_HOME only, as
the XDG rules say) or ``~/.cache/wgpu-skybox``, named by a hash of everything the
texels depend on. Each file is a header (magic, version, a BLAKE2b checksum of the
key and the texels) followed by the texels, so a file of the wrong length or with
a wrong checksum is a miss: it is rebaked and replaced, never trusted. The cache
keeps at most ``$WGPU_SKYBOX_CACHE_MAX_MB`` MiB (default 1024), evicting the least
recently used files first, and removes temporary files that killed runs left.
``WGPU_SKYBOX_CACHE=0`` (or false, no, off; any case) neither reads nor writes it.
No home folder is ever created: without one there is no cache.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import stat
import time
from pathlib import Path

import numpy as np

from ..runtime.atomic_file import write_atomically
from ..runtime.cache_folder import cache_folder
from .texels import TEXEL_BYTES, TEXEL_DTYPES

CACHE_VERSION = 2  # bump when the sky formula, the bake or the file layout changes
MAGIC = b"WGPUSKY\0"
HEADER_BYTES = len(MAGIC) + 4 + 32
DEFAULT_MAX_MB = 1024
STALE_TEMPORARY_SECONDS = 3600  # older temporaries belong to runs that were killed


def max_cache_bytes() -> int:
    """The cache's size limit in bytes ($WGPU_SKYBOX_CACHE_MAX_MB, default 1024 MiB)."""
    text = os.environ.get("WGPU_SKYBOX_CACHE_MAX_MB", "").strip()
    try:
        megabytes = float(text) if text else DEFAULT_MAX_MB
    except ValueError:
        megabytes = DEFAULT_MAX_MB
    if not megabytes >= 0:  # NaN and negatives: the default
        megabytes = DEFAULT_MAX_MB
    return int(min(megabytes, 1e9) * 2**20)


def _key(cube) -> bytes:
    key = [CACHE_VERSION, cube.size, cube.format, cube.quantize, [round(c, 15) for c in cube.sun]]
    if cube.sun_edge != "step":  # the seed's skies keep the keys they always had
        key.append(cube.sun_edge)
    return json.dumps(key).encode()


def cache_path(cube) -> Path | None:
    """The file a CubemapPlan's texels are stored in (None: caching is off)."""
    folder = cache_folder()
    if folder is None:
        return None
    digest = hashlib.sha256(_key(cube)).hexdigest()[:24]
    return folder / f"sky-{cube.size}-{cube.format}-{digest}.sky"


def _checksum(cube, texels: bytes | memoryview) -> bytes:
    return hashlib.blake2b(_key(cube) + bytes(texels), digest_size=32).digest()


def _texel_bytes(cube) -> int:
    return 6 * cube.size * cube.size * TEXEL_BYTES[cube.format]


def load_faces(cube) -> np.ndarray | None:
    """The cached texels for ``cube``, or None: absent, off, or not exactly right."""
    path = cache_path(cube)
    if path is None:
        return None
    expected = HEADER_BYTES + _texel_bytes(cube)
    try:
        info = path.stat()
        # The length is checked before anything is read: a damaged header cannot
        # make us allocate more than the texels we expect.
        if not stat.S_ISREG(info.st_mode) or info.st_size != expected:
            return None
        with open(path, "rb") as file:
            data = file.read(expected + 1)
    except (OSError, MemoryError):
        return None
    version = int.from_bytes(data[len(MAGIC) : len(MAGIC) + 4], "little")
    texels = memoryview(data)[HEADER_BYTES:]
    if (
        len(data) != expected
        or not data.startswith(MAGIC)
        or version != CACHE_VERSION
        or data[len(MAGIC) + 4 : HEADER_BYTES] != _checksum(cube, texels)
    ):
        return None
    with contextlib.suppress(OSError):
        os.utime(path)  # recently used: evicted last
    shape = (6, cube.size, cube.size, 4)
    return np.frombuffer(texels, TEXEL_DTYPES[cube.format]).reshape(shape).copy()


def is_cached(cube) -> bool:
    """True when ``load_faces`` would return texels (the file is present and valid)."""
    return load_faces(cube) is not None


def store_faces(cube, faces: np.ndarray) -> None:
    """Keep the texels for later runs; failure to write is not an error."""
    path = cache_path(cube)
    if path is None or _texel_bytes(cube) + HEADER_BYTES > max_cache_bytes():
        return
    texels = np.ascontiguousarray(faces).tobytes()
    header = MAGIC + CACHE_VERSION.to_bytes(4, "little") + _checksum(cube, texels)
    try:
        path.parent.parent.mkdir(mode=0o700, exist_ok=True)  # ~/.cache, not ~ itself
        path.parent.mkdir(mode=0o700, exist_ok=True)
        _remove_stale_temporaries(path.parent)
        _evict(path.parent, room=len(header) + len(texels))
        write_atomically(path, lambda file: (file.write(header), file.write(texels)))
    except OSError:
        pass  # a read-only or full cache folder only costs the next run a bake


def _remove_stale_temporaries(folder: Path) -> None:
    cutoff = time.time() - STALE_TEMPORARY_SECONDS
    for temporary in folder.glob(".sky-*.tmp"):
        try:
            if temporary.stat().st_mtime < cutoff:
                temporary.unlink()
        except OSError:
            pass


def _evict(folder: Path, room: int) -> None:
    """Delete the least recently used files until ``room`` more bytes fit the limit."""
    entries = []
    for entry in folder.glob("sky-*"):
        try:
            info = entry.stat()
        except OSError:
            continue
        entries.append((info.st_mtime, info.st_size, entry))
    total = sum(size for _, size, _ in entries)
    limit = max_cache_bytes()
    for _, size, entry in sorted(entries, key=lambda e: e[0]):
        if total + room <= limit:
            break
        try:
            entry.unlink()
            total -= size
        except OSError:
            pass
