"""wgpu-skybox: a procedural cube-map sky and mirror spheres, rendered with WebGPU.

The library behind the ``wgpu-skybox`` command: ``render()`` returns a frame as a
numpy image; ``SceneRenderer`` is the render path the window, the snapshot command
and the tests share; scenes, settings and the render plan say what is drawn and how.

Names are imported on first use, so ``import wgpu_skybox`` (and the command line's
start-up) does not load numpy or wgpu before they are needed.
"""

from importlib import import_module as _import_module

__version__ = "0.2.0"

# public name -> the module that defines it
_EXPORTS = {
    "Atmosphere": "atmosphere",
    "bake_faces": "bake",
    "Camera": "camera",
    "look_at": "camera",
    "perspective": "camera",
    "direction_to_texel": "cube_faces",
    "face_directions": "cube_faces",
    "NoGPUError": "gpu",
    "get_device": "gpu",
    "PRESETS": "materials",
    "cycle_material": "materials",
    "material_at": "materials",
    "OffscreenRenderer": "offscreen",
    "render": "offscreen",
    "render_frames": "frames",
    "write_frames": "frames",
    "RenderPlan": "plan",
    "make_plan": "plan",
    "SceneRenderer": "renderer",
    "SEED_SCENE": "scene",
    "CameraRig": "scene",
    "Floor": "scene",
    "Scene": "scene",
    "Sky": "scene",
    "Sphere": "scene",
    "SceneFileError": "scene_file",
    "load_scene": "scene_file",
    "parse_scene": "scene_file",
    "SEED_SETTINGS": "settings",
    "RenderSettings": "settings",
    "QUALITY_PRESETS": "settings",
    "SUN_DIRECTION": "procedural_sky",
    "sky": "procedural_sky",
    "frame_time": "timeline",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str):
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'wgpu_skybox' has no attribute {name!r}")
    value = getattr(_import_module(f".{module}", __name__), name)
    globals()[name] = value  # later look-ups skip this function
    return value


def __dir__():
    # The public names and the module's own dunders, not its submodules once loaded.
    return sorted({n for n in globals() if n.startswith("__")} | set(_EXPORTS))
