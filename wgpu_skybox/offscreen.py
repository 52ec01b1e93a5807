"""Rendering into an offscreen texture and reading it back as a numpy image."""

from __future__ import annotations

import numpy as np
import wgpu

from .bake import DEFAULT_FACE_SIZE
from .camera import Camera
from .gpu import get_device
from .renderer import SceneRenderer
from .sky import SUN_DIRECTION, normalize_sun
from .timeline import scene_at

OFFSCREEN_FORMAT = "rgba8unorm"  # non-sRGB: bytes are 255 * formula, as in the seed


def check_size(size, device=None) -> tuple[int, int]:
    """Validate a (width, height) frame size against the device's texture limit."""
    try:
        width, height = (int(v) for v in size)
        valid = all(int(v) == v for v in size)
    except (TypeError, ValueError):
        raise ValueError(f"size must be (width, height), not {size!r}") from None
    if not valid or width < 1 or height < 1:
        raise ValueError(f"width and height must be positive integers, not {size!r}")
    limit = (device or get_device()).limits["max-texture-dimension-2d"]
    if width > limit or height > limit:
        raise ValueError(f"width and height must be at most {limit} on this device")
    return width, height


class OffscreenTarget:
    """A colour texture of one size plus the buffer its pixels are read back through."""

    def __init__(self, device, width: int, height: int, fmt: str = OFFSCREEN_FORMAT):
        self.device, self.size = device, (width, height)
        self.texture = device.create_texture(
            label="offscreen colour texture",
            size=(width, height, 1),
            format=fmt,
            usage=wgpu.TextureUsage.RENDER_ATTACHMENT | wgpu.TextureUsage.COPY_SRC,
        )
        self.view = self.texture.create_view(label="offscreen colour view")
        # Buffer rows must be multiples of 256 bytes.
        self.stride = (width * 4 + 255) // 256 * 256
        self.readback = device.create_buffer(
            label="offscreen readback buffer",
            size=self.stride * height,
            usage=wgpu.BufferUsage.MAP_READ | wgpu.BufferUsage.COPY_DST,
        )

    def encode_copy(self, encoder) -> None:
        """Record the copy of the colour texture into the readback buffer."""
        width, height = self.size
        encoder.copy_texture_to_buffer(
            {"texture": self.texture, "mip_level": 0, "origin": (0, 0, 0)},
            {"buffer": self.readback, "offset": 0, "bytes_per_row": self.stride},
            (width, height, 1),
        )

    def read(self) -> np.ndarray:
        """Map the readback buffer (waiting for the GPU) and return an HxWx4 copy."""
        width, height = self.size
        self.readback.map_sync(wgpu.MapMode.READ)
        try:
            data = self.readback.read_mapped(copy=False)
            rows = np.frombuffer(data, np.uint8).reshape(height, self.stride)
            image = rows[:, : width * 4].reshape(height, width, 4).copy()
        finally:
            self.readback.unmap()
        return image


class OffscreenRenderer:
    """A SceneRenderer with offscreen targets, reused across calls of every size."""

    def __init__(self, device=None, **renderer_options):
        self.device = device or get_device()
        self.scene = SceneRenderer(self.device, OFFSCREEN_FORMAT, **renderer_options)
        self._targets: dict[tuple[int, int], OffscreenTarget] = {}

    def target(self, width: int, height: int) -> OffscreenTarget:
        """The offscreen target of that size, created on first use."""
        key = (width, height)
        if key not in self._targets:
            if len(self._targets) >= 4:  # keep memory bounded across many sizes
                self._targets.pop(next(iter(self._targets)))
            self._targets[key] = OffscreenTarget(self.device, width, height)
        return self._targets[key]

    def render(
        self,
        time: float = 0.0,
        size=(640, 480),
        camera: Camera | None = None,
        material="cycle",
    ) -> np.ndarray:
        """Render the frame at ``time`` and return it as an HxWx4 uint8 array."""
        width, height = check_size(size, self.device)
        camera, metal = scene_at(time, camera, material)
        target = self.target(width, height)
        self.scene.resize(width, height)
        self.scene.update(camera, metal)
        encoder = self.device.create_command_encoder(label="offscreen frame encoder")
        self.scene.encode(encoder, target.view)
        target.encode_copy(encoder)
        self.device.queue.submit([encoder.finish()])
        return target.read()


_renderers: dict[tuple, OffscreenRenderer] = {}


def render(
    time: float = 0.0,
    size=(640, 480),
    camera: Camera | None = None,
    material="cycle",
    *,
    face_size: int = DEFAULT_FACE_SIZE,
    sun=SUN_DIRECTION,
) -> np.ndarray:
    """Render the scene offscreen and return an HxWx4 uint8 RGBA image.

    ``time`` is in seconds (frame N of the seed is N / 60); ``camera=None`` is the
    seed's orbit; ``material`` is a preset name, "cycle" or (r, g, b, reflectivity).
    Renderers are cached per (face_size, sun), so repeated calls only render.
    """
    key = (int(face_size), tuple(normalize_sun(sun)))
    if key not in _renderers:
        _renderers[key] = OffscreenRenderer(face_size=face_size, sun=sun)
    return _renderers[key].render(time, size, camera, material)
