"""wgpu-skybox: a procedural cube-map sky and a mirror sphere, rendered with WebGPU."""

from .bake import bake_faces
from .camera import Camera, look_at, perspective
from .cube_faces import direction_to_texel, face_directions
from .gpu import NoGPUError, get_device
from .materials import PRESETS, cycle_material, material_at
from .offscreen import OffscreenRenderer, render
from .renderer import SceneRenderer
from .sky import SUN_DIRECTION, sky
from .timeline import frame_time

__version__ = "0.1.0"

__all__ = [
    "PRESETS",
    "SUN_DIRECTION",
    "Camera",
    "NoGPUError",
    "OffscreenRenderer",
    "SceneRenderer",
    "bake_faces",
    "cycle_material",
    "direction_to_texel",
    "face_directions",
    "frame_time",
    "get_device",
    "look_at",
    "material_at",
    "perspective",
    "render",
    "sky",
]
