"""Pictures for the docs that the tests do not check: an HDR sky of our own making.

``python tests/helpers/pictures.py`` writes ``docs/skies/sunset.exr`` (a synthetic low-sun
panorama, float16, so the README can show an HDR sky with no third-party file) and
``docs/hdr-sky.png`` (the scene ``docs/scenes/sunset.toml`` drawn with it).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[2]


def sunset_panorama(width: int = 1024) -> np.ndarray:
    """A low sun over a dim land: a sky from deep blue to orange at the horizon, a sun
    disc of radiance 40000 with a wide glow, soft bands of cloud, a dark ground."""
    from wgpu_skybox.skies.images import panorama_directions

    height = width // 2
    d = panorama_directions(width, height)
    elevation = np.arcsin(np.clip(d[..., 1], -1, 1))
    sun = np.array([np.cos(0.05) * 0.0, np.sin(0.05), -np.cos(0.05)])  # 3 degrees, along -Z
    cos_sun = d @ sun
    up = np.clip(elevation / (np.pi / 2), 0, 1)
    zenith, horizon = np.array([0.05, 0.12, 0.45]), np.array([1.6, 0.75, 0.3])
    sky = horizon + (zenith - horizon) * (up**0.45)[..., None]
    glow = np.exp(-(1 - cos_sun) * 18)[..., None] * np.array([6.0, 3.0, 1.0])
    halo = np.exp(-(1 - cos_sun) * 900)[..., None] * np.array([80.0, 50.0, 25.0])
    u = np.arange(width) / width * 2 * np.pi
    bands = 0.5 + 0.5 * np.sin(3 * u[None, :] + 9 * elevation + np.sin(7 * u[None, :]))
    cloud = (np.clip(bands - 0.55, 0, 1) * np.exp(-(((elevation - 0.18) / 0.08) ** 2)))[..., None]
    sky = sky * (1 - 0.7 * cloud) + cloud * (0.4 + 3.0 * glow / 6.0)
    image = sky + glow + halo
    image[cos_sun > np.cos(0.0093)] = [40000.0, 36000.0, 30000.0]  # the sun's disc
    ground = np.array([0.08, 0.06, 0.045]) * (1 + 0.3 * np.sin(40 * u))[:, None]
    image[elevation < 0] = (ground * np.ones_like(image))[elevation < 0]
    return image.astype(np.float32)


def main() -> None:
    import OpenEXR

    image = sunset_panorama()
    header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
    with OpenEXR.File(header, {"RGB": image.astype(np.float16)}) as file:
        file.write(str(REPO / "docs" / "skies" / "sunset.exr"))
    from wgpu_skybox.cli import main as cli

    sys.exit(
        cli(["snapshot", str(REPO / "docs" / "hdr-sky.png"), "--scene",
             str(REPO / "docs" / "scenes" / "sunset.toml"), "--quality", "fine"])
    )  # fmt: skip


if __name__ == "__main__":
    main()
