"""``wgpu-skybox export-sky``: any sky, the procedural one included, as images.

The cube map is made exactly as the renderer makes it (baked, read or converted on the
GPU) and read back, then written in three.js's orientation (sky_images.py): six face
images, one horizontal cross, or an equirectangular panorama.
"""

from __future__ import annotations

from pathlib import Path

from .arguments import check_choice
from .atomic_file import check_output_path
from .png import write_png
from .sky_images import FACE_NAMES, faces_to_cross, layers_to_faces, layers_to_panorama

EXPORT_LAYOUTS = ("faces", "cross", "equirect")


def sky_layers(scene, settings, device=None):
    """The scene's cube map as the renderer makes it: (6, N, N, 3) uint8 layers."""
    from .cube_texture import read_cube
    from .gpu import get_device
    from .plan import make_plan
    from .sky_cube import create_sky_cube

    if scene.sky is None:
        raise ValueError("this scene has no sky to export")
    plan = make_plan(scene, settings)
    if plan.cubemap is None:
        raise ValueError("the sky is analytic here: export the cube map (leave out --sky analytic)")
    if plan.cubemap.format != "rgba8unorm":
        raise ValueError("export-sky writes 8-bit images: leave out --texel-format")
    device = device or get_device()
    texture, _, _, _ = create_sky_cube(device, plan.cubemap)
    return read_cube(device, texture)[..., :3]


def check_faces_folder(folder) -> Path:
    """A folder that may take six face images: new, empty, or holding only such faces."""
    folder = Path(folder)
    if folder.exists():
        if not folder.is_dir():
            raise ValueError(f"the output path exists and is not a folder: {str(folder)!r}")
        ours = {f"{name}.png" for name in FACE_NAMES}
        others = [p.name for p in folder.iterdir() if p.name not in ours]
        if others:
            raise ValueError(
                f"the folder {str(folder)!r} holds other files ({others[0]!r}): give a new "
                "or empty folder, or one holding only px.png ... nz.png"
            )
    elif not folder.parent.is_dir():
        raise ValueError(
            f"the folder that would hold the faces does not exist: {str(folder.parent)!r}"
        )
    return folder


def export_sky(out, layout: str, scene, settings, device=None) -> list[Path]:
    """Write the scene's sky to ``out`` in ``layout``; returns the files written.

    ``faces``: ``out`` is a folder that gets px.png, nx.png, py.png, ny.png, pz.png and
    nz.png; ``cross`` and ``equirect``: ``out`` is one PNG file (a 4:3 cross, a 2:1
    panorama four faces wide).
    """
    check_choice(layout, "layout", EXPORT_LAYOUTS)
    if layout == "faces":
        check_faces_folder(out)
    else:
        check_output_path(out, ".png")
    layers = sky_layers(scene, settings, device)
    faces = layers_to_faces(layers)
    if layout == "faces":
        folder = Path(out)
        folder.mkdir(exist_ok=True)
        paths = [folder / f"{name}.png" for name in FACE_NAMES]
        for path, face in zip(paths, faces):
            write_png(path, face)
        return paths
    image = (
        faces_to_cross(faces)
        if layout == "cross"
        else layers_to_panorama(layers, 4 * len(faces[0]))
    )
    write_png(out, image)
    return [Path(out)]
