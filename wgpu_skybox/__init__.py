"""wgpu-skybox: a procedural cube-map sky and mirror spheres, rendered with WebGPU.

The library behind the ``wgpu-skybox`` command: ``render()`` returns a frame as a
numpy image; ``SceneRenderer`` is the render path the window, the snapshot command
and the tests share; scenes, settings and the render plan say what is drawn and how.

Names are imported on first use, so ``import wgpu_skybox`` (and the command line's
start-up) does not load numpy or wgpu before they are needed.
"""

import sys as _sys  # built in and loaded before any line of ours: no import's time


def _run_as_the_program() -> bool:
    """True when this import starts the ``wgpu-skybox`` command or ``python -m
    wgpu_skybox`` (never for a program that only uses the library)."""
    argv = getattr(_sys, "argv", None) or [""]
    if argv[0] == "-m":  # runpy imports the package of ``-m NAME`` first: which one?
        words = getattr(_sys, "orig_argv", [])
        for at, word in enumerate(words[1:], 1):
            if word.startswith("-m") and len(word) > 2:
                return word[2:] == __name__
            if word.startswith("-") and not word.startswith("--") and word.endswith("m"):
                return words[at + 1 : at + 2] == [__name__]
        return False
    name = argv[0].replace("\\", "/").rsplit("/", 1)[-1]
    return name.removesuffix(".exe") == "wgpu-skybox"


if _run_as_the_program():
    # Before any import of ours (entry's handlers come after the standard library's
    # contextlib, signal, enum, ...: 30 ms and more on a busy machine), a Ctrl-C, SIGTERM
    # or SIGHUP ends the program quietly with 128 + the signal, as during a command.
    # Nothing is written yet and nothing to unwind; entry then puts in the real handlers.
    import _signal
    from os import _exit  # os: loaded by the interpreter's own start (site)

    def _quit_quietly(signum, frame):
        _exit(128 + signum)

    for _name in ("SIGINT", "SIGTERM", "SIGHUP"):
        if hasattr(_signal, _name):
            _signal.signal(getattr(_signal, _name), _quit_quietly)
    del _name

from importlib import import_module as _import_module  # noqa: E402 - after the handler

__version__ = "0.2.0"

# public name -> the module that defines it
_EXPORTS = {
    "Atmosphere": "model.atmosphere",
    "bake_faces": "skies.bake",
    "batch": "sweeps.local",
    "Camera": "model.camera",
    "look_at": "model.camera",
    "perspective": "model.camera",
    "direction_to_texel": "skies.cube_faces",
    "face_directions": "skies.cube_faces",
    "NoGPUError": "gpu.device",
    "get_device": "gpu.device",
    "PRESETS": "model.materials",
    "OrbitControl": "model.controls",
    "LiveView": "outputs.live_view",
    "show": "outputs.live_view",
    "sky_cube": "outputs.sky_cube",
    "cycle_material": "model.materials",
    "material_at": "model.materials",
    "OffscreenRenderer": "gpu.offscreen",
    "render": "outputs.picture",
    "Picture": "outputs.picture",
    "render_frames": "outputs.frames",
    "write_frames": "outputs.frames",
    "RenderPlan": "plan.types",
    "make_plan": "plan.make",
    "SceneRenderer": "gpu.renderer",
    "SEED_SCENE": "model.scene",
    "CameraRig": "model.scene",
    "Floor": "model.scene",
    "Scene": "model.scene",
    "Sky": "model.scene",
    "Sphere": "model.scene",
    "SceneFileError": "model.scene_file",
    "load_scene": "model.scene_file",
    "parse_scene": "model.scene_file",
    "SEED_SETTINGS": "model.settings",
    "RenderSettings": "model.settings",
    "QUALITY_PRESETS": "model.settings",
    "SUN_DIRECTION": "skies.procedural",
    "sky": "skies.procedural",
    "frame_time": "model.timeline",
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
