"""Loading the WGSL sources, in a checkout (``../shaders``) or an installed wheel."""

from __future__ import annotations

from functools import cache
from pathlib import Path

_PACKAGE = Path(__file__).resolve().parents[1]  # wgpu_skybox, beside shaders/ in a checkout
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


STORAGE_FORMATS = ("rgba8unorm", "rgba16float", "rgba32float")


@cache
def joined_source(names: tuple, texel_format: str = "rgba16float") -> str:
    """The WGSL files ``names`` joined in order (a plan's ComputePassPlan.shader), the
    cube's storage format put into storage_out's TEXEL_FORMAT where it is joined: the one
    place a format is put into a shader's text, since WGSL cannot take it as an override
    constant (the page does the same)."""
    if texel_format not in STORAGE_FORMATS:
        raise ValueError(f"no storage texture format {texel_format!r}")
    return "\n".join(
        shader_source(name).replace("TEXEL_FORMAT", texel_format)
        if name == "storage_out"
        else shader_source(name)
        for name in names
    )
