"""The sky cube texture on the GPU: six layers, one cube view, a clamp-to-edge sampler."""

from __future__ import annotations

import numpy as np
import wgpu


def create_cube_texture(device, faces: np.ndarray, label: str = "sky cube texture"):
    """Upload RGBA8 faces of shape (6, N, N, 4) into one 6-layer texture.

    Returns ``(texture, cube_view)``.
    """
    if faces.dtype != np.uint8 or faces.ndim != 4 or faces.shape[0] != 6:
        raise ValueError("faces must be uint8 of shape (6, N, N, 4)")
    size = faces.shape[1]
    texture = device.create_texture(
        label=label,
        size=(size, size, 6),
        format=wgpu.TextureFormat.rgba8unorm,
        usage=wgpu.TextureUsage.TEXTURE_BINDING | wgpu.TextureUsage.COPY_DST,
        mip_level_count=1,
    )
    device.queue.write_texture(
        {"texture": texture, "origin": (0, 0, 0), "mip_level": 0},
        np.ascontiguousarray(faces),
        {"offset": 0, "bytes_per_row": size * 4, "rows_per_image": size},
        (size, size, 6),
    )
    view = texture.create_view(label=f"{label} cube view", dimension="cube", array_layer_count=6)
    return texture, view


def create_sky_sampler(device):
    """Linear filtering, clamp-to-edge on u, v and w so face edges do not bleed."""
    return device.create_sampler(
        label="sky sampler",
        mag_filter="linear",
        min_filter="linear",
        mipmap_filter="nearest",
        address_mode_u="clamp-to-edge",
        address_mode_v="clamp-to-edge",
        address_mode_w="clamp-to-edge",
    )
