"""wgpu-skybox: a procedural cube-map sky and mirror spheres, rendered with WebGPU.

The library behind the ``wgpu-skybox`` command: ``render()`` returns a frame as a
numpy image; ``SceneRenderer`` is the render path the window, the snapshot command
and the tests share; scenes, settings and the render plan say what is drawn and how.
"""

from .bake import bake_faces
from .camera import Camera, look_at, perspective
from .cube_faces import direction_to_texel, face_directions
from .gpu import NoGPUError, get_device
from .materials import PRESETS, cycle_material, material_at
from .offscreen import OffscreenRenderer, render
from .plan import RenderPlan, make_plan
from .renderer import SceneRenderer
from .scene import SEED_SCENE, CameraRig, Floor, Scene, Sky, Sphere
from .scene_file import SceneFileError, load_scene, parse_scene
from .settings import SEED_SETTINGS, RenderSettings
from .sky import SUN_DIRECTION, sky
from .timeline import frame_time

__version__ = "0.1.0"

__all__ = [
    "PRESETS",
    "SEED_SCENE",
    "SEED_SETTINGS",
    "SUN_DIRECTION",
    "Camera",
    "CameraRig",
    "Floor",
    "NoGPUError",
    "OffscreenRenderer",
    "RenderPlan",
    "RenderSettings",
    "Scene",
    "SceneFileError",
    "SceneRenderer",
    "Sky",
    "Sphere",
    "bake_faces",
    "cycle_material",
    "direction_to_texel",
    "face_directions",
    "frame_time",
    "get_device",
    "load_scene",
    "look_at",
    "make_plan",
    "material_at",
    "parse_scene",
    "perspective",
    "render",
    "sky",
]
