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
    home = home_folder()
    return None if home is None else Path(home) / ".cache" / "wgpu-skybox"


def home_folder() -> str | None:
    """The user's home folder: $HOME (or the password entry's when unset), if it is an
    absolute path to a folder. An empty $HOME is no home (expanduser would give "/")."""
    if os.environ.get("HOME", None) == "":
        return None
    home = os.path.expanduser("~")
    return home if os.path.isabs(home) and os.path.isdir(home) else None
