"""The sky cube texture on the GPU: six layers, one cube view, a clamp-to-edge sampler."""

from __future__ import annotations

import numpy as np
import wgpu

from ..skies.texels import SRGB_FORMAT, TEXEL_BYTES, TEXEL_DTYPES


def create_cube_texture(
    device,
    size: int,
    texel_format: str = "rgba8unorm",
    label: str = "sky cube texture",
    mip_levels: int = 1,
):
    """An empty 6-layer texture for a cube map; writable by upload and, but for the
    sRGB format (which storage cannot take), by compute."""
    usage = wgpu.TextureUsage.TEXTURE_BINDING | wgpu.TextureUsage.COPY_DST
    usage |= wgpu.TextureUsage.COPY_SRC
    if texel_format != SRGB_FORMAT:
        usage |= wgpu.TextureUsage.STORAGE_BINDING
    return device.create_texture(
        label=label,
        size=(size, size, 6),
        format=texel_format,
        usage=usage,
        mip_level_count=mip_levels,
    )


def cube_view(texture, label: str = "sky cube view"):
    """The ``cube`` view of a 6-layer texture."""
    return texture.create_view(label=label, dimension="cube", array_layer_count=6)


def upload_cube(device, faces: np.ndarray, label: str = "sky cube texture", srgb: bool = False):
    """Upload faces of shape (6, N, N, 4) into a new cube texture; returns (texture, view).

    The dtype picks the format: uint8 -> rgba8unorm (rgba8unorm-srgb with ``srgb``),
    float16 -> rgba16float, float32 -> rgba32float.
    """
    formats = {np.dtype(v): k for k, v in TEXEL_DTYPES.items()}
    if faces.ndim != 4 or faces.shape[0] != 6 or faces.shape[3] != 4:
        raise ValueError("faces must have shape (6, N, N, 4)")
    if faces.dtype not in formats:
        raise ValueError("faces must be uint8, float16 or float32")
    texel_format = formats[faces.dtype]
    if srgb and texel_format == "rgba8unorm":
        texel_format = SRGB_FORMAT
    texture = create_cube_texture(device, faces.shape[1], texel_format, label)
    write_cube(device, texture, faces)
    return texture, cube_view(texture, f"{label} cube view")


def write_cube(device, texture, faces: np.ndarray) -> None:
    """Upload (6, N, N, 4) texels of the texture's own format into all six layers."""
    size = texture.size[0]
    device.queue.write_texture(
        {"texture": texture, "origin": (0, 0, 0), "mip_level": 0},
        np.ascontiguousarray(faces),
        {
            "offset": 0,
            "bytes_per_row": size * texel_bytes(texture),
            "rows_per_image": size,
        },
        (size, size, 6),
    )


def wait_for_texture(device, texture) -> None:
    """Return once all work writing ``texture`` is done: a one-texel read waits for it."""
    device.queue.read_texture(
        {"texture": texture, "origin": (0, 0, 0), "mip_level": 0},
        {"offset": 0, "bytes_per_row": 256},
        (1, 1, 1),
    )


def create_sky_sampler(device, linear: bool = True):
    """Linear filtering, clamp-to-edge on u, v and w so face edges do not bleed; between
    mip levels too (a rough metal's level is fractional).

    ``linear=False`` gives nearest filtering, for formats the device cannot filter.
    """
    filter_mode = "linear" if linear else "nearest"
    return device.create_sampler(
        label="sky sampler",
        mag_filter=filter_mode,
        min_filter=filter_mode,
        mipmap_filter=filter_mode,
        address_mode_u="clamp-to-edge",
        address_mode_v="clamp-to-edge",
        address_mode_w="clamp-to-edge",
    )


def texture_bytes(texture) -> int:
    """The memory a texture's texels take, every mip level included."""
    width, height, layers = texture.size
    texel = TEXEL_BYTES.get(str(texture.format), 4)  # colour formats; depth, sRGB: 4 bytes
    texels = sum(max(1, width >> k) * max(1, height >> k) for k in range(texture.mip_level_count))
    return texels * layers * texel * texture.sample_count


def read_cube(device, texture) -> np.ndarray:
    """Read a cube texture back as (6, N, N, 4) in its texel dtype."""
    size = texture.size[0]
    fmt = str(texture.format).removesuffix("-srgb")
    data = device.queue.read_texture(
        {"texture": texture, "origin": (0, 0, 0), "mip_level": 0},
        {"offset": 0, "bytes_per_row": size * TEXEL_BYTES[fmt], "rows_per_image": size},
        (size, size, 6),
    )
    return np.frombuffer(data, TEXEL_DTYPES[fmt]).reshape(6, size, size, 4).copy()


def texel_bytes(texture) -> int:
    """Bytes a texel of a colour texture takes (its sRGB variant as the plain format)."""
    return TEXEL_BYTES[str(texture.format).removesuffix("-srgb")]
