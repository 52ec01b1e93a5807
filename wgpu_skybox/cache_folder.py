"""Where wgpu-skybox keeps what it computes once (baked skies, wgpu's C declarations).

``$XDG_CACHE_HOME/wgpu-skybox`` (an absolute XDG_CACHE_HOME only, as the XDG rules say),
else ``~/.cache/wgpu-skybox``; none without a home folder (one is never created), and
none with ``WGPU_SKYBOX_CACHE=0`` (or false, no, off; any case). Standard library only:
start-up asks this before numpy is imported.
"""

from __future__ import annotations

import os
from pathlib import Path

OFF_VALUES = ("0", "false", "no", "off")


def cache_folder() -> Path | None:
    """Where baked skies are kept, or None when caching is off or has no home."""
    if os.environ.get("WGPU_SKYBOX_CACHE", "").strip().lower() in OFF_VALUES:
        return None
    base = os.environ.get("XDG_CACHE_HOME", "")
    if os.path.isabs(base):
        return Path(base) / "wgpu-skybox"
    home = os.path.expanduser("~")
    if not os.path.isabs(home) or not os.path.isdir(home):
        return None
    return Path(home) / ".cache" / "wgpu-skybox"
