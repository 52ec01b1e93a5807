"""``wgpu-skybox bench speed --peer``: pygfx drawing the same scene shape, side by side.

pygfx (the optional ``[peer]`` extra) draws a cube-map background, an environment-mapped
mirror sphere of the same tessellation and a floor, into an offscreen canvas of the same
size, read back as ours is. Frames of both are interleaved in one process, so load hits
both alike; each figure is the median wall time of a frame rendered and read back, and
its parts: the render call (the CPU's work up to the submit) and the rest (the GPU's
work and the readback, which the render call does not wait for). pygfx
runs once with its defaults (it renders at twice the pixels and filters them down, with
post-process antialiasing) and once at equal pixel work (pixel_scale 1, no post AA).
"""

from __future__ import annotations

import statistics
import time

import numpy as np

from ..gpu.offscreen import OffscreenRenderer
from ..model.camera import Camera
from ..model.geometry import SPHERE_BANDS, SPHERE_CENTER, SPHERE_SEGMENTS
from ..model.scene import SEED_SCENE
from ..skies.bake import bake_faces

INSTALL_HINT = "bench speed --peer needs pygfx: pip install 'wgpu-skybox[peer]'"


def _pygfx():
    try:
        import pygfx
    except ImportError:
        raise ValueError(INSTALL_HINT) from None
    return pygfx


class PygfxScene:
    """The seed's scene shape in pygfx, drawn offscreen and read back."""

    def __init__(self, size, camera: Camera, equal_work: bool):
        gfx = _pygfx()
        from rendercanvas.offscreen import RenderCanvas

        self.canvas = RenderCanvas(size=size, pixel_ratio=1)
        options = {"pixel_scale": 1, "ppaa": "none"} if equal_work else {}
        self.renderer = gfx.renderers.WgpuRenderer(self.canvas, **options)
        faces = bake_faces(SEED_SCENE.sky.face_size)
        cube = gfx.Texture(
            faces, dim=2, size=(faces.shape[2], faces.shape[1], 6), generate_mipmaps=True
        )
        self.scene = gfx.Scene()
        self.scene.add(gfx.Background(None, gfx.BackgroundSkyboxMaterial(map=cube)))
        sphere = gfx.Mesh(
            gfx.sphere_geometry(1.0, SPHERE_SEGMENTS, SPHERE_BANDS),
            gfx.MeshStandardMaterial(color="#f2f5fa", metalness=1.0, roughness=0.0, env_map=cube),
        )
        sphere.local.position = SPHERE_CENTER
        floor = gfx.Mesh(gfx.plane_geometry(18, 18), gfx.MeshBasicMaterial(color="#b8bdcc"))
        import pylinalg  # pygfx's own maths package

        floor.local.rotation = pylinalg.quat_from_euler((-np.pi / 2, 0, 0))
        self.scene.add(sphere, floor)
        self.camera = gfx.PerspectiveCamera(camera.fov, size[0] / size[1])
        self.camera.local.position = camera.eye
        self.camera.look_at(camera.target)
        self.render_seconds: list[float] = []  # each frame's renderer.render call
        self.canvas.request_draw(self._draw)

    def _draw(self) -> None:
        start = time.perf_counter()
        self.renderer.render(self.scene, self.camera)
        self.render_seconds.append(time.perf_counter() - start)

    def frame(self) -> np.ndarray:
        """Render one frame and read it back."""
        return np.asarray(self.canvas.draw())


class OurFrame:
    """Our seed frame rendered and read back as ``render`` does, the CPU part (uniforms,
    encoding, submit) timed apart from the rest (the GPU's work and the readback)."""

    def __init__(self, size, camera: Camera):
        self.renderer, self.size, self.camera = OffscreenRenderer(), size, camera
        self.render_seconds: list[float] = []

    def frame(self) -> np.ndarray:
        start = time.perf_counter()
        encoder, target = self.renderer.encode_frame(1.0, self.size, self.camera)
        target.encode_copy(encoder)
        self.renderer.device.queue.submit([encoder.finish()])
        self.render_seconds.append(time.perf_counter() - start)
        return target.read()


def _median_ms(draw, frames: int) -> float:
    samples = []
    for _ in range(max(frames, 1)):
        start = time.perf_counter()
        draw()
        samples.append(time.perf_counter() - start)
    return 1000 * statistics.median(samples)


def peer_rows(sizes, frames: int = 30) -> list[dict]:
    """Rows of pygfx's frame time against ours at each size (ratio = pygfx / ours)."""
    _pygfx()
    camera = SEED_SCENE.camera.at(1.0)
    rows = []
    for size in sizes:
        peers = {
            "pygfx, its defaults": PygfxScene(size, camera, equal_work=False),
            "pygfx, equal pixel work": PygfxScene(size, camera, equal_work=True),
        }
        ours = OurFrame(size, camera)
        draws = {name: peer.frame for name, peer in peers.items()}
        draws["ours"] = ours.frame
        # Warm up (pipelines, textures), then give each a similar time per round: a
        # pygfx default frame can take fifty of ours.
        first = {name: _median_ms(draw, 2) for name, draw in draws.items()}
        counts = {
            name: min(frames, int(frames * first["ours"] / ms) + 1) for name, ms in first.items()
        }
        times = {name: [] for name in draws}
        for _ in range(5):  # rounds interleave the renderers
            for name, draw in draws.items():
                times[name].append(_median_ms(draw, counts[name]))
        base = statistics.median(times["ours"])
        base_cpu = 1000 * statistics.median(ours.render_seconds)
        label = f"{size[0]}x{size[1]}"
        rows.append(
            {
                "name": "wgpu-skybox seed frame (peer run)",
                "size": label,
                "gpu_ms": None,
                "frame_ms": base,
                "ratio": None,
                "cpu_ms": base_cpu,
                "note": _parts_note(base_cpu, base),
            }
        )
        for name, peer in peers.items():
            ms = statistics.median(times[name])
            cpu = 1000 * statistics.median(peer.render_seconds)
            # Each part against ours: how far each alone is from the goal of 5x.
            parts = (
                f"; CPU {cpu / base_cpu:.1f}x ours, the rest {(ms - cpu) / (base - base_cpu):.1f}x"
            )
            rows.append(
                {
                    "name": name,
                    "size": label,
                    "gpu_ms": None,
                    "frame_ms": ms,
                    "ratio": ms / base,
                    "cpu_ms": cpu,
                    "note": _parts_note(cpu, ms)[:-1] + parts + ")",
                }
            )
    return rows


def _parts_note(cpu_ms: float, frame_ms: float) -> str:
    return f"(render call {cpu_ms:.2f} ms, GPU and readback {frame_ms - cpu_ms:.2f} ms)"
