"""Rendering into an offscreen texture and reading it back as a numpy image."""

from __future__ import annotations

import contextlib
import threading
from collections.abc import Iterable, Iterator

import numpy as np
import wgpu

from ..model.camera import Camera
from ..model.materials import material_at
from ..model.scene import SEED_SCENE, Scene
from ..model.scene_keys import with_shortcuts
from ..model.settings import RenderSettings, resolve_settings
from ..model.timeline import check_time
from ..plan.make import make_plan
from ..runtime.arguments import Material, Size, check_instance
from ..runtime.arguments import check_size as check_pair
from ..skies.images import clamped_in
from .device import device_lock, get_device
from .render_stats import RenderStats
from .renderer import SceneRenderer

OFFSCREEN_FORMAT = "rgba8unorm"  # non-sRGB: bytes are 255 * formula, as in the seed


def check_size(size, device=None, supersample: int = 1) -> tuple[int, int]:
    """Validate a (width, height) frame size against the device's texture limit."""
    width, height = check_pair(size, "size")
    limit = (device or get_device()).limits["max-texture-dimension-2d"]
    if width * supersample > limit or height * supersample > limit:
        extra = f" / supersample {supersample}" if supersample > 1 else ""
        raise ValueError(f"width and height must be at most {limit}{extra} on this device")
    return width, height


class Readback:
    """A mappable buffer that 4-byte-texel 2D textures of one size are read back through."""

    def __init__(self, device, width: int, height: int):
        self.device, self.size = device, (width, height)
        self.stride = (width * 4 + 255) // 256 * 256  # rows are multiples of 256 bytes
        self.buffer = device.create_buffer(
            label="readback buffer",
            size=self.stride * height,
            usage=wgpu.BufferUsage.MAP_READ | wgpu.BufferUsage.COPY_DST,
        )

    def encode_copy(self, encoder, texture) -> None:
        """Record the copy of ``texture`` (COPY_SRC, this size) into the buffer."""
        width, height = self.size
        encoder.copy_texture_to_buffer(
            {"texture": texture, "mip_level": 0, "origin": (0, 0, 0)},
            {"buffer": self.buffer, "offset": 0, "bytes_per_row": self.stride},
            (width, height, 1),
        )

    def start(self):
        """Ask for the buffer's mapping (after the copy is submitted); returns its promise."""
        return self.buffer.map_async(wgpu.MapMode.READ)

    def read(self, mapping=None) -> np.ndarray:
        """Wait for the mapping (``start``'s, or one asked for now) and return an HxWx4 copy."""
        width, height = self.size
        (mapping or self.start()).sync_wait()
        try:
            data = self.buffer.read_mapped(copy=False)
            rows = np.frombuffer(data, np.uint8).reshape(height, self.stride)
            image = rows[:, : width * 4].reshape(height, width, 4).copy()
        finally:
            self.buffer.unmap()
        return image


def read_texture(device, texture) -> np.ndarray:
    """Copy a 4-byte-texel 2D texture (COPY_SRC) back as an HxWx4 uint8 array."""
    readback = Readback(device, *texture.size[:2])
    encoder = device.create_command_encoder(label="readback encoder")
    readback.encode_copy(encoder, texture)
    device.queue.submit([encoder.finish()])
    return readback.read()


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
        self.readback = Readback(device, width, height)

    def encode_copy(self, encoder) -> None:
        """Record the copy of the colour texture into the readback buffer."""
        self.readback.encode_copy(encoder, self.texture)

    def read(self) -> np.ndarray:
        """Map the readback buffer (waiting for the GPU) and return an HxWx4 copy."""
        return self.readback.read()


def downsample(image: np.ndarray, factor: int, linear: bool = False) -> np.ndarray:
    """Box-filter an HxWx4 uint8 image by ``factor`` in each direction (rounded).
    ``linear``: its colours are sRGB-encoded light (the scene's color = "srgb"), averaged
    as light, decoded and encoded again; else as the values they are (the seed's)."""
    if factor == 1:
        return image
    h, w = image.shape[0] // factor, image.shape[1] // factor
    n = factor * factor
    if linear:
        light = _SRGB_DECODED[image[..., :3]].reshape(h, factor, w, factor, 3).mean(axis=(1, 3))
        alpha = image[..., 3:].reshape(h, factor, w, factor, 1).astype(np.uint32).sum(axis=(1, 3))
        encoded = np.searchsorted(_SRGB_MIDPOINTS, light).astype(np.uint8)
        return np.concatenate([encoded, ((alpha + n // 2) // n).astype(np.uint8)], axis=-1)
    blocks = image.reshape(h, factor, w, factor, 4).astype(np.uint32).sum(axis=(1, 3))
    return ((blocks + n // 2) // n).astype(np.uint8)


def _srgb_light(encoded: np.ndarray) -> np.ndarray:
    """The light of sRGB-encoded values in [0, 1] (IEC 61966-2-1)."""
    return np.where(encoded <= 0.04045, encoded / 12.92, ((encoded + 0.055) / 1.055) ** 2.4)


# Each 8-bit sRGB code's light, and the light halfway between neighbouring codes: a mean
# of light is encoded to the nearest code in encoded value (the light of code + 1/2).
_SRGB_DECODED = _srgb_light(np.arange(256) / 255.0)
_SRGB_MIDPOINTS = _srgb_light((np.arange(255) + 0.5) / 255.0)


class OffscreenRenderer:
    """A SceneRenderer with offscreen targets, reused across calls of every size.

    ``render`` may be called from several threads: calls on one device are
    serialised by that device's lock (the GPU runs one frame at a time anyway).
    """

    def __init__(
        self,
        device=None,
        scene: Scene = SEED_SCENE,
        settings: RenderSettings | None = None,
        **scene_changes,
    ):
        if device is not None:
            check_instance(device, "device", wgpu.GPUDevice)
        self.device = device or get_device()
        if scene_changes:  # sun_elevation=..., fov=...: the keys changed most
            check_instance(scene, "scene", Scene)
            scene = with_shortcuts(scene, scene_changes, "OffscreenRenderer()")
        check_instance(scene, "scene", Scene)
        # checks the scene and resolves the settings; the sky's files counted once
        plan = make_plan(scene, settings, clamped_in(scene.sky))
        self.plan = plan
        self.scene_renderer = SceneRenderer(
            self.device, OFFSCREEN_FORMAT, scene, settings, plan=plan
        )
        self._targets: dict[tuple[int, int], OffscreenTarget] = {}

    @property
    def scene(self) -> Scene:
        """The scene it draws (changed by ``take``)."""
        return self.scene_renderer.scene

    @property
    def settings(self) -> RenderSettings:
        """The settings it draws at, resolved."""
        return self.scene_renderer.settings

    def take(self, scene: Scene) -> bool:
        """Draw ``scene`` from now on where its plan differs from this one's only in the
        atmosphere's sun (the sky's steps that read it run again, nothing is rebuilt);
        False, changing nothing, where it needs a renderer of its own."""
        try:
            self.scene_renderer.replan(scene)
        except ValueError:
            return False
        self.plan = self.scene_renderer.plan
        return True

    @property
    def stats(self) -> RenderStats:
        """The scene renderer's counters (pipelines, uniform writes, probe renders, ...)."""
        return self.scene_renderer.stats

    def target(self, width: int, height: int) -> OffscreenTarget:
        """The offscreen target of that size, created on first use."""
        key = (width, height)
        if key not in self._targets:
            if len(self._targets) >= 4:  # keep memory bounded across many sizes
                self._targets.pop(next(iter(self._targets)))
            self._targets[key] = OffscreenTarget(self.device, width, height)
        return self._targets[key]

    def encode_frame(
        self,
        time: float,
        size: Size,
        camera: Camera | None = None,
        material: Material | None = None,
        timestamp_writes=None,
        target: OffscreenTarget | None = None,
    ):
        """Write uniforms and record one frame (into ``target``, or the renderer's own
        of that size); returns (encoder, target)."""
        time = check_time(time)
        k = self.plan.supersample
        width, height = check_size(size, self.device, k)
        if camera is None:
            camera = self.plan.camera.at(time)
        check_instance(camera, "camera", Camera)
        if material is not None:
            material_at(material, time)  # validates: a preset name, "cycle" or 4 numbers
        # Dithered, the tone map averages the K x K samples itself and writes the frame's
        # own size; else the K-times-larger frame is box-downsampled once read back.
        t = self._host_downsample
        target = target or self.target(width * t, height * t)
        self.scene_renderer.resize(width * k, height * k)
        self.scene_renderer.update(camera, time, material)
        encoder = self.device.create_command_encoder(label="offscreen frame encoder")
        self.scene_renderer.encode(encoder, target.view, timestamp_writes)
        return encoder, target

    def render(
        self,
        time: float = 0.0,
        size: Size = (640, 480),
        camera: Camera | None = None,
        material: Material | None = None,
    ) -> np.ndarray:
        """Render the frame at ``time`` and return it as an HxWx4 uint8 array."""
        with device_lock(self.device):
            encoder, target = self.encode_frame(time, size, camera, material)
            target.encode_copy(encoder)
            self.device.queue.submit([encoder.finish()])
            image = target.read()
        return downsample(image, self._host_downsample, self.plan.color == "srgb")

    def render_sequence(
        self, shots: Iterable[tuple[float, Camera | None]], size: Size, material=None
    ) -> Iterator[np.ndarray]:
        """The frames of ``shots`` ((time, camera) pairs) in order, each read back while
        the next one renders: two targets of their own, one frame in flight.

        The same pixels as ``render`` for each: on a GPU, copying a frame out of the
        mapped buffer overlaps the next frame's drawing (``frames.overlaps_readback``
        says when frame ranges use it; ``bench speed`` measures it against ``render``).
        """
        k = self.plan.supersample
        width, height = check_size(size, self.device, k)
        t = self._host_downsample
        targets = [OffscreenTarget(self.device, width * t, height * t) for _ in range(2)]
        in_flight = None  # (target, mapping) of the frame submitted last
        try:
            for index, (time, camera) in enumerate(shots):
                target = targets[index % 2]
                with device_lock(self.device):
                    encoder, _ = self.encode_frame(time, size, camera, material, target=target)
                    target.encode_copy(encoder)
                    self.device.queue.submit([encoder.finish()])
                    mapping = target.readback.start()
                previous, in_flight = in_flight, (target, mapping)
                if previous is not None:
                    yield self._finish(*previous)
            if in_flight is not None:
                done, in_flight = in_flight, None
                yield self._finish(*done)
        finally:
            if in_flight is not None:  # stopped early: the last mapping is let go whole
                with contextlib.suppress(Exception):
                    self._finish(*in_flight)

    def _finish(self, target: OffscreenTarget, mapping) -> np.ndarray:
        with device_lock(self.device):
            image = target.readback.read(mapping)
        return downsample(image, self._host_downsample, self.plan.color == "srgb")

    @property
    def _host_downsample(self) -> int:
        """The factor of the box downsample left to the host (1: the GPU did it)."""
        return self.plan.supersample // self.plan.output_downsample


_renderers: dict[tuple, OffscreenRenderer] = {}
_renderers_lock = threading.Lock()


def _with_sky_changes(scene: Scene, changes: dict) -> Scene:
    """``scene`` with the sky's fields given to render() or a renderer (sun=, face_size=):
    on a scene without a sky they would change nothing, so they are an error."""
    if scene.sky is None:
        names = ", ".join(f"{name}=" for name in changes)
        raise ValueError(
            f"{names} change the sky, and this scene has none (sky=None): "
            "give it one (Scene(sky=Sky(...))) or leave them out"
        )
    return scene.with_sky(**changes)


def render(
    time: float = 0.0,
    size: Size = (640, 480),
    camera: Camera | None = None,
    material: Material | None = None,
    *,
    scene: Scene = SEED_SCENE,
    settings: RenderSettings | None = None,
    **scene_changes,
) -> np.ndarray:
    """Render a scene offscreen and return an HxWx4 uint8 RGBA image.

    ``time`` is in seconds (frame N of the seed is N / 60); ``camera=None`` is the
    scene's camera (the seed's orbit); ``material`` (a preset name, "cycle" or
    (r, g, b, reflectivity)) overrides every sphere's. ``sun_elevation=``,
    ``sun_azimuth=``, ``sun=``, ``face_size=``, ``exposure=``, ``tone_map=`` and ``fov=``
    change those keys of the scene (model/scene_keys.py SHORTCUTS; any key:
    ``scene.with_(...)``), checked as the scene file checks them. Renderers are cached per scene
    and settings, so repeated calls only render. Safe to call from several threads
    (calls are serialised).
    """
    check_instance(scene, "scene", Scene)
    if scene_changes:
        scene = with_shortcuts(scene, scene_changes, "render()")
    settings = resolve_settings(settings, scene)
    device = get_device()  # the adapter chosen now (prefer_adapter, the environment)
    key = (id(device), scene, settings)
    with _renderers_lock:
        renderer = _renderers.get(key)
        if renderer is None:
            if len(_renderers) >= 8:
                _renderers.pop(next(iter(_renderers)))
            renderer = _renderers[key] = OffscreenRenderer(device, scene, settings)
    return renderer.render(time, size, camera, material)
