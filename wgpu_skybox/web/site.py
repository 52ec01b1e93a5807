"""The browser version: a static site drawing the same scene with the same WGSL.

``write_site`` writes ``index.html``, the page's ES modules (``skybox.js`` the entry), the
``shaders/*.wgsl`` files as they are and ``scene.json``. The Python code stays the
one source of truth: scene.json carries the scene, its render plan, every pipeline's
state, the uniform layouts, the meshes, the metals and the controls' constants, and
the page builds exactly what it names. The sky is baked on the browser's GPU with the
compute shader of ``--bake gpu``.
"""

from __future__ import annotations

import base64
import contextlib
import json
import os
import secrets
import shutil
from dataclasses import asdict, replace
from pathlib import Path

import numpy as np

from .. import __version__
from ..gpu.probe_faces import face_uniforms
from ..gpu.wgsl import shader_folder
from ..model import controls
from ..model.geometry import mesh_data
from ..model.materials import CYCLE_ORDER, PRESETS, SECONDS_PER_METAL
from ..model.scene import SEED_SCENE, Scene
from ..model.settings import RenderSettings, resolve_settings, sky_kind
from ..model.timeline import FRAMES_PER_SECOND
from ..plan.irradiance_layout import IRRADIANCE_BYTES
from ..plan.make import make_plan
from ..plan.uniforms import FRAME_DTYPE, SPHERE_INSTANCE_DTYPE
from ..runtime.atomic_file import check_not_a_mount_point, name_limit, probe_folder
from ..runtime.messages import quoted_path
from ..skies.colour import srgb_to_linear
from ..skies.cube_faces import FACE_AXES
from ..skies.texels import TEXEL_BYTES

SITE_FORMAT = 1  # scene.json's layout; the page refuses others
_PAGE_SOURCE = Path(__file__).resolve().parent / "page"
# index.html and the page's ES modules (skybox.js is the entry), copied as they are.
# The generated page, an example page that embeds the scene (mount.js), and the modules.
PAGE_FILES = ("index.html", "embed.html", *sorted(p.name for p in _PAGE_SOURCE.glob("*.js")))
_GENERATOR = "wgpu-skybox"


def _camel(name: str) -> str:
    head, *rest = name.split("_")
    return head + "".join(word.title() for word in rest)


def _js_names(value):
    """wgpu-py's snake_case descriptor keys as WebGPU's JavaScript camelCase."""
    if isinstance(value, dict):
        return {_camel(k): _js_names(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_js_names(v) for v in value]
    return value


def _base64(array: np.ndarray) -> str:
    return base64.b64encode(np.ascontiguousarray(array).tobytes()).decode("ascii")


def _mesh(vertices: np.ndarray, indices: np.ndarray) -> dict:
    return {"vertices": _base64(vertices), "indices": _base64(indices), "count": int(indices.size)}


def _layout(dtype: np.dtype) -> dict:
    return {"size": dtype.itemsize, "offsets": {n: dtype.fields[n][1] for n in dtype.names}}


def web_settings(settings: RenderSettings | None, scene: Scene = SEED_SCENE) -> RenderSettings:
    """The settings as the page runs them: a sky that is baked is baked on the GPU (an
    image sky is read from its files, as on the desktop; None: the scene's default)."""
    settings = resolve_settings(settings, scene)
    if sky_kind(scene.sky) != "procedural":  # bake is the procedural sky's knob alone
        return replace(settings, supersample=1)
    return replace(settings, bake="gpu", supersample=1)


def site_data(scene: Scene = SEED_SCENE, settings: RenderSettings | None = None) -> dict:
    """The contents of scene.json: everything the page builds and animates from."""
    settings = web_settings(settings, scene)
    plan = make_plan(scene, settings, moving_sun=True)  # its keys move the sun
    plan_json = plan.to_json()
    for entry, planned in zip(plan_json["passes"], plan.passes):
        state = planned.state
        entry["output"] = planned.output  # drawn into the target, after the scene
        entry["pipeline_state"] = {
            "vertex": state.vertex,
            "fragment": state.fragment,
            "buffers": _js_names(state.buffers),
            "depthStencil": _js_names(state.depth_stencil),
            "blend": _js_names(state.blend_state),
            "cull": state.cull,
            "canCull": state.can_cull,
            "constants": dict(state.constants),
            "bindsEnvironment": planned.environment == "cube",
        }
        entry["draws"] = [asdict(draw) for draw in planned.draws]
    probes = [
        {
            "instance": probe.instance,
            "size": probe.size,
            "cull": probe.cull,
            "faces": [
                base64.b64encode(f).decode("ascii")
                for f in face_uniforms(plan.frame_constants, probe)
            ],
        }
        for probe in plan.probes
    ]
    named = {draw.mesh for p in plan.passes for draw in p.draws} - {"fullscreen"}
    meshes = {name.replace(" ", "_"): _mesh(*mesh_data(name, plan)) for name in sorted(named)}
    rig = scene.camera
    background = scene.background
    if plan.color == "srgb":  # the clear colour is the background in linear light
        background = tuple(srgb_to_linear(c) for c in background)
    return {
        "generator": _GENERATOR,
        "version": __version__,
        "format": SITE_FORMAT,
        "scene": {
            "background": list(scene.background),
            "sun": list(scene.sun),
            "sky": asdict(scene.sky) if scene.sky is not None else None,
            "camera": {
                "eye": list(rig.eye) if rig.eye is not None else None,
                "target": list(rig.target),
                "fov": rig.fov,
                "near": rig.near,
                "far": rig.far,
                "orbit": {
                    "radius": rig.orbit_radius,
                    "height": rig.orbit_height,
                    "bob": rig.orbit_bob,
                    "speed": rig.orbit_speed,
                },
            },
            "floor": asdict(scene.floor) if scene.floor is not None else None,
            # In instance order (the plan's): the sky's mirrors first, then those with a probe.
            "spheres": [
                {
                    "center": list(s.center),
                    "radius": s.radius,
                    "material": s.material if isinstance(s.material, str) else list(s.material),
                    "reflects": s.reflects,
                    "roughness": s.roughness,
                    "albedo": list(s.albedo) if s.diffuse else None,
                }
                for s in plan.spheres
            ],
        },
        "settings": asdict(settings),
        "plan": plan_json,
        "scene_format": plan.scene_format,
        "clear_colour": list(background),
        "sky_texels": sky_texels_entry(plan),
        "texel_bytes": TEXEL_BYTES,
        "irradiance_bytes": IRRADIANCE_BYTES,
        "frame_layout": _layout(FRAME_DTYPE),
        "instance_layout": _layout(SPHERE_INSTANCE_DTYPE),
        "probes": probes,
        "meshes": meshes,
        "face_axes": FACE_AXES.tolist(),
        "materials": {
            "presets": {name: list(value) for name, value in PRESETS.items()},
            "cycle": list(CYCLE_ORDER),
            "seconds_per_metal": SECONDS_PER_METAL,
        },
        "clock": {"frames_per_second": FRAMES_PER_SECOND},
        "controls": controls.constants(),
        "atmosphere": _atmosphere_entry(plan),
    }


def _atmosphere_entry(plan) -> dict | None:
    """What the page needs beyond the plan to move the atmosphere's sun: where the sun's
    direction sits in the parameters' words."""
    from ..model.atmosphere import SUN_OFFSET

    cube = plan.cubemap
    if cube is None or cube.atmosphere is None:
        return None
    return {"sun_offset": SUN_OFFSET}


SKY_TEXELS = "sky/texels.bin"  # an image sky's texels, as the page uploads them


def sky_texels_entry(plan) -> dict | None:
    """How the page gets an image sky: the texels read here (PNG, JPEG, EXR, Radiance,
    every rule of skies/images.py applied) in the cube's texel format, as the cube's six
    layers, or as the panorama that the page converts with equirect.wgsl as the desktop
    does; None for the procedural sky, which the page bakes."""
    cube = plan.cubemap
    if cube is None or cube.layout in ("procedural", "atmosphere"):
        return None
    panorama = cube.layout == "equirect"
    width, height = cube.source_size if panorama else (cube.size, cube.size)
    return {
        "file": SKY_TEXELS,
        "kind": "panorama" if panorama else "layers",
        "format": cube.format,
        "width": width,
        "height": height,
        "layers": 1 if panorama else 6,
    }


def sky_texels(plan) -> bytes:
    """The bytes of SKY_TEXELS: RGBA texels, rows top first, in the cube's format (what
    the cube's upload step takes, skies.images.image_texels)."""
    from ..skies.images import image_texels

    (texels,) = image_texels(plan.cubemap).values()
    return texels.tobytes()


SITE_MARKER = ".wgpu-skybox-site"  # written into every site: what wgpu-skybox wrote there


def _site_files(folder: Path) -> list[str]:
    """Every file and folder under ``folder``, as relative POSIX paths, sorted."""
    return sorted(p.relative_to(folder).as_posix() for p in folder.rglob("*"))


def _known_files(folder: Path) -> set | None:
    """What ``write_site`` wrote into ``folder`` (its marker's list), or None when the
    folder is no site of ours."""
    try:
        with open(folder / SITE_MARKER, "rb") as file:
            marker = json.loads(file.read(1 << 20))
        if marker.get("generator") == _GENERATOR and isinstance(marker.get("files"), list):
            return {str(name) for name in marker["files"]} | {SITE_MARKER}
    except (OSError, ValueError, AttributeError):
        pass
    return None


def is_site(folder: Path) -> bool:
    """True when ``folder`` holds a site that ``write_site`` wrote, and nothing else."""
    known = _known_files(folder)
    return known is not None and set(_site_files(folder)) <= known


def check_site_folder(folder) -> Path:
    """Raise ValueError unless ``folder`` may take a site: new, empty, or a site of ours
    holding nothing but what wgpu-skybox wrote (its marker file lists it). A folder
    given as a link is the folder it points to (written there, the link kept)."""
    if not isinstance(folder, (str, os.PathLike)) or str(folder) == "":
        raise ValueError("the site needs a folder name")
    given = Path(folder)
    folder = given.resolve() if given.is_symlink() else given
    shown = quoted_path(given)
    if given.is_symlink() and not folder.exists():
        raise ValueError(f"the output path {shown} is a link to nothing: give a folder")
    if folder.exists():
        if not folder.is_dir():
            raise ValueError(f"the output path exists and is not a folder: {shown}")
        present = _site_files(folder)
        if present:
            known = _known_files(folder)
            unknown = [name for name in present if known is None or name not in known]
            if unknown:
                raise ValueError(
                    f"the folder {shown} holds {quoted_path(unknown[0])}, which wgpu-skybox "
                    "did not write: give a new or empty folder, or move that file out "
                    "(a site is replaced only when it holds just what wgpu-skybox wrote)"
                )
    parent = folder.parent
    if not parent.is_dir():
        raise ValueError(
            f"the folder that would hold the site does not exist: {quoted_path(parent)}"
        )
    if not os.access(parent, os.W_OK | os.X_OK):
        raise ValueError(f"the folder {quoted_path(parent)} is not writable")
    if len(os.fsencode(folder.name)) + 16 > name_limit(parent):
        raise ValueError(f"the folder name is too long for its file system: {shown}")
    check_not_a_mount_point(folder, "a site")
    probe_folder(folder)  # the site is built beside it, then moved into place
    return folder


def write_site(folder, scene: Scene = SEED_SCENE, settings: RenderSettings | None = None) -> Path:
    """Write the static site for ``scene`` into ``folder``; returns the folder.

    The site is built beside the folder and moved into place at once: an
    interrupted or failed write leaves what was there. ``folder`` must be new,
    empty, or a site this function wrote before (which it replaces); a link to a
    folder is written through, the link left as it was.
    """
    given = folder
    folder = check_site_folder(folder)
    data = site_data(scene, settings)
    texels = None
    if data["sky_texels"] is not None:
        texels = sky_texels(make_plan(scene, web_settings(settings, scene)))
    data = json.dumps(data, indent=1)
    staging = folder.parent / f".{folder.name}.{secrets.token_hex(4)}.tmp"
    old = None
    files = {name: (_PAGE_SOURCE / name).read_bytes() for name in PAGE_FILES}
    for shader in sorted(shader_folder().glob("*.wgsl")):
        files[f"shaders/{shader.name}"] = shader.read_bytes()
    files["scene.json"] = (data + "\n").encode()
    if texels is not None:
        files[SKY_TEXELS] = texels
    listed = sorted({*files, "shaders", *({"sky"} if texels is not None else ())})
    marker = {"generator": _GENERATOR, "files": listed}
    files[SITE_MARKER] = (json.dumps(marker, indent=1) + "\n").encode()
    try:
        (staging / "shaders").mkdir(parents=True)
        if texels is not None:
            (staging / "sky").mkdir()
        for name, content in files.items():
            try:
                (staging / name).write_bytes(content)
            except OSError as exc:  # named as the site will have it
                raise OSError(exc.errno, exc.strerror, str(Path(given) / name)) from None
        _sync_folder(staging)
        if folder.exists():
            old = folder.parent / f".{folder.name}.{secrets.token_hex(4)}.old"
            os.replace(folder, old)
        os.replace(staging, folder)
    except BaseException:
        if old is not None and not folder.exists():
            os.replace(old, folder)  # put back what was there
            old = None
        shutil.rmtree(staging, ignore_errors=True)
        raise
    finally:
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
    return Path(given)


def _sync_folder(folder: Path) -> None:
    """fsync every file written, so a crash cannot leave empty files in the site."""
    for path in folder.rglob("*"):
        if path.is_file():
            with open(path, "rb") as file:
                os.fsync(file.fileno())
    with contextlib.suppress(OSError):
        fd = os.open(folder, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
