"""Loading the WGSL sources, in a checkout (``../shaders``) or an installed wheel."""

from __future__ import annotations

from functools import cache
from pathlib import Path

_PACKAGE = Path(__file__).resolve().parent
_CANDIDATES = (_PACKAGE / "shaders", _PACKAGE.parent / "shaders")


def shader_folder() -> Path:
    """The folder holding the ``*.wgsl`` files."""
    for folder in _CANDIDATES:
        if (folder / "common.wgsl").is_file():
            return folder
    raise FileNotFoundError(
        "the WGSL shaders were not found in " + " or ".join(map(str, _CANDIDATES))
    )


@cache
def shader_source(*names: str) -> str:
    """Concatenate the named WGSL files (names without .wgsl), in order; read once."""
    folder = shader_folder()
    parts = [(folder / f"{name}.wgsl").read_text() for name in names]
    return "\n".join(parts)
