"""Skies from images: six faces, a cross, or an equirectangular panorama, in and out.

The orientation is three.js's, so a set of images shows the same in both (proven by
tests/skies/test_sky_images.py against three.js itself). Looking along +Z, -Z, +X or -X with
up +Y, a face appears as an image viewer shows it, top up and not mirrored; as in
three.js, the image named "px" (right) is the one seen looking along -X and "nx"
(left) the one along +X, while "pz" (front) is seen along +Z. In terms of the cube's
layers (cube_faces.py), layer +X holds nx and layer -X holds px, and every layer holds
its image mirrored left to right. A panorama's column is ``atan2(d.z, d.x) / 2 pi + 1/2``
of its width and its row ``1/2 - asin(d.y) / pi`` of its height (top row first).
"""

from __future__ import annotations

import os
import stat
import warnings
from pathlib import Path

import numpy as np

FACE_NAMES = ("px", "nx", "py", "ny", "pz", "nz")
# The usual names of the six faces, each list in the order of FACE_NAMES.
FACE_NAMINGS = (
    FACE_NAMES,
    ("posx", "negx", "posy", "negy", "posz", "negz"),
    ("right", "left", "top", "bottom", "front", "back"),
)
HDR_SUFFIXES = (".hdr", ".exr")  # float images: Radiance (read here), OpenEXR ([hdr] extra)
IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", *HDR_SUFFIXES)
# layer k of the cube holds this face image (an index into FACE_NAMES), mirrored.
LAYER_FACES = (1, 0, 2, 3, 4, 5)
# Where each face sits in a horizontal cross (4 x 3 faces), as (column, row):
#        py
#    nx  pz  px  nz
#        ny
CROSS_CELLS = {"px": (2, 1), "nx": (0, 1), "py": (1, 0), "ny": (1, 2), "pz": (1, 1), "nz": (3, 1)}
# ... and in a vertical cross (3 x 4), nz below ny, turned half a turn.
VERTICAL_CROSS_CELLS = {"px": (2, 1), "nx": (0, 1), "py": (1, 0), "ny": (1, 2), "pz": (1, 1)}
VERTICAL_CROSS_CELLS["nz"] = (1, 3)
MAX_IMAGE_BYTES = 512 << 20  # a sky image file larger than this is refused unread
MAX_IMAGE_PIXELS = 1 << 28  # 16384 x 16384: Pillow's decompression-bomb check, ours


class SkyImageError(ValueError):
    """A sky image that cannot be used; the message names the file and what is wrong."""


def shown(path) -> str:
    """A path as a message shows it: long ones keep their end, where the name is."""
    text = str(path)
    return text if len(text) <= 70 else "..." + text[-67:]


def _reason(exc, path) -> str:
    """What went wrong, without the path again (Pillow's messages repeat it)."""
    text = str(exc).replace(f"'{path}'", "").replace(str(path), "").strip(" :")
    return text or type(exc).__name__


def _check_file(path) -> Path:
    path = Path(path)
    try:
        info = os.stat(path)
    except OSError as exc:
        raise SkyImageError(f"{shown(path)}: {exc.strerror.lower()}") from None
    if not stat.S_ISREG(info.st_mode):
        raise SkyImageError(f"{shown(path)}: not a regular file (a sky image is a PNG or JPEG)")
    if info.st_size > MAX_IMAGE_BYTES:
        raise SkyImageError(f"{shown(path)}: larger than {MAX_IMAGE_BYTES >> 20} MiB")
    if path.suffix.lower() not in IMAGE_SUFFIXES:
        raise SkyImageError(
            f"{shown(path)}: not a sky image (.png, .jpg, .jpeg, and .hdr or .exr for HDR)"
        )
    return path


def is_hdr(path) -> bool:
    """True for a float (HDR) image file, by its suffix."""
    return Path(path).suffix.lower() in HDR_SUFFIXES


# Decoded HDR images wait here between the plan (which counts their clamped texels)
# and the upload (which takes them), so a file is decoded once; keyed by path, size
# and modification time, so a changed file is read again.
_DECODED: dict = {}
_CLAMPED: dict = {}


def _file_key(path: Path) -> tuple:
    info = os.stat(path)
    return (str(path), info.st_size, info.st_mtime_ns)


def _decode_hdr(path: Path) -> tuple[np.ndarray, int]:
    """A float image, its negative texels (lossy codecs leave a few) clamped to 0;
    returns (image, how many values were clamped). Non-finite texels are an error."""
    from .hdr_image import HDRImageError, read_exr, read_radiance

    try:
        if path.suffix.lower() == ".exr":
            image = read_exr(path)
        else:
            image = read_radiance(path.read_bytes())
    except HDRImageError as exc:
        raise SkyImageError(f"{shown(path)}: {exc}") from None
    except OSError as exc:
        raise SkyImageError(f"{shown(path)}: cannot be read ({exc.strerror})") from None
    finite = np.isfinite(image)
    if not finite.all():
        bad = ~finite.all(axis=-1)
        row, column = (int(i[0]) for i in np.nonzero(bad))
        raise SkyImageError(
            f"{shown(path)}: {int(bad.sum())} texel(s) are not finite (NaN or infinity), "
            f"the first at row {row}, column {column}: repair or re-export the image"
        )
    negative = image < 0
    clamped = int(np.count_nonzero(negative))
    if clamped:
        np.maximum(image, 0.0, out=image)
    return image, clamped


def clamped_values(path) -> int:
    """How many negative values of an HDR image are clamped to 0 when it is used.

    A Radiance file holds none (its mantissas and exponent are unsigned): 0 without
    decoding it. An OpenEXR file is decoded once, and kept for its upload."""
    path = _check_file(path)
    if path.suffix.lower() != ".exr":
        return 0
    key = _file_key(path)
    if key not in _CLAMPED:
        image, clamped = _decode_hdr(path)
        _DECODED[key], _CLAMPED[key] = image, clamped
    return _CLAMPED[key]


def clamped_in(sky) -> int:
    """How many negative values a sky's HDR images hold (0 for any other sky): what the
    plan says of them, read here once and handed to make_plan."""
    if sky is None or not sky.hdr:
        return 0
    return sum(clamped_values(path) for path in dict.fromkeys(sky.sources))


def _read_hdr(path: Path) -> np.ndarray:
    key = _file_key(path)
    image = _DECODED.pop(key, None)
    if image is None:
        image, _CLAMPED[key] = _decode_hdr(path)
    return image


def image_size(path) -> tuple[int, int]:
    """(width, height) of an image file, read from its header only."""
    from PIL import Image, UnidentifiedImageError

    path = _check_file(path)
    if is_hdr(path):
        from .hdr_image import HDRImageError, hdr_size

        try:
            return hdr_size(path)
        except HDRImageError as exc:
            raise SkyImageError(f"{shown(path)}: {exc}") from None
        except OSError as exc:
            raise SkyImageError(f"{shown(path)}: cannot be read ({exc.strerror})") from None
    try:
        with warnings.catch_warnings():
            # Our own limit below, not Pillow's warning on stderr for large images.
            warnings.simplefilter("ignore", Image.DecompressionBombWarning)
            with Image.open(path) as image:
                width, height = image.size
                # EXIF orientations 5 to 8 turn the image a quarter: it is used upright.
                if _orientation(image) in (5, 6, 7, 8):
                    width, height = height, width
    except Image.DecompressionBombError:
        raise SkyImageError(f"{shown(path)}: more pixels than a sky needs") from None
    except UnidentifiedImageError:
        raise SkyImageError(f"{shown(path)}: not a readable image (not PNG or JPEG data)") from None
    except (OSError, SyntaxError, ValueError) as exc:
        raise SkyImageError(f"{shown(path)}: not a readable image ({_reason(exc, path)})") from None
    if width * height > MAX_IMAGE_PIXELS:
        raise SkyImageError(f"{shown(path)}: {width}x{height} is more pixels than a sky needs")
    return width, height


def _orientation(image) -> int:
    """The EXIF orientation tag (1: upright); a damaged file's is left to the full read,
    which names what is wrong."""
    try:
        return int(image.getexif().get(0x0112, 1))
    except Exception:  # Pillow raises many kinds on damaged metadata
        return 1


def read_image(path) -> np.ndarray:
    """An image file as HxWx3: uint8 for PNG and JPEG, turned upright by its EXIF
    orientation as image viewers do, grey, palettes, 1-bit and 16-bit images at their
    true values, alpha dropped; or float32 linear colours for .hdr and .exr (negative
    values clamped to 0)."""
    from PIL import Image, ImageOps, UnidentifiedImageError

    path = _check_file(path)
    if is_hdr(path):
        return _read_hdr(path)
    image_size(path)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", Image.DecompressionBombWarning)
            with Image.open(path) as image:
                image.load()  # a truncated file fails here, not later
                return _rgb8(ImageOps.exif_transpose(image))
    except Image.DecompressionBombError:
        raise SkyImageError(f"{shown(path)}: more pixels than a sky needs") from None
    except (UnidentifiedImageError, OSError, SyntaxError, ValueError) as exc:
        raise SkyImageError(f"{shown(path)}: cannot be read ({_reason(exc, path)})") from None


def _rgb8(image) -> np.ndarray:
    """8-bit RGB of any Pillow mode: 16-bit and 32-bit grey scaled to 0..255 (Pillow's
    own conversion clips them, so that a 16-bit grey turns white)."""
    if image.mode in ("I;16", "I;16B", "I;16L", "I;16N", "I"):
        grey = np.asarray(image).astype(np.float64)
        top = 65535.0 if image.mode.startswith("I;16") or grey.max(initial=0) > 255 else 255.0
        levels = np.clip(np.rint(grey * (255.0 / top)), 0, 255).astype(np.uint8)
        return np.repeat(levels[..., None], 3, axis=-1)
    if image.mode == "F":
        grey = np.clip(np.rint(np.asarray(image, np.float64) * 255.0), 0, 255).astype(np.uint8)
        return np.repeat(grey[..., None], 3, axis=-1)
    return np.asarray(image.convert("RGB")).copy()


def find_faces(folder) -> tuple[Path, ...]:
    """The six face files of ``folder`` by one of the usual namings, in FACE_NAMES order.

    Two complete namings (px.png and posx.png ...), or two files for one face (px.png
    and px.jpg), are an error naming both: which set is meant cannot be guessed.
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise SkyImageError(f"{shown(folder)}: not a folder of six face images")
    files: dict = {}
    for p in sorted(folder.iterdir()):
        if p.suffix.lower() in IMAGE_SUFFIXES:
            files.setdefault(p.stem.lower(), []).append(p)
    complete = [naming for naming in FACE_NAMINGS if all(name in files for name in naming)]
    if len(complete) > 1:
        first, second = (files[naming[0]][0].name for naming in complete[:2])
        raise SkyImageError(
            f"{shown(folder)}: holds two sets of faces ({first} ... and {second} ...): "
            "keep one set in the folder"
        )
    if complete:
        naming = complete[0]
        for name in naming:
            if len(files[name]) > 1:
                a, b = files[name][:2]
                raise SkyImageError(
                    f"{shown(folder)}: two files for one face ({a.name} and {b.name}): "
                    "keep one of them"
                )
        return tuple(files[name][0] for name in naming)
    expected = "; ".join("/".join(naming) for naming in FACE_NAMINGS)
    raise SkyImageError(
        f"{shown(folder)}: no six face images by a usual naming ({expected}; .png or .jpg)"
    )


def layout_of(width: int, height: int, named: str | None = None, path=None) -> str:
    """ "cross" (4:3), "vertical cross" (3:4) or "equirect" (2:1).

    ``named`` ("cross" or "panorama", the scene's ``layout``) says which; without it a
    2:1 image is a panorama and a 4:3 or 3:4 one a cross only when the cells outside
    the cross are empty (one flat colour, or transparent), read from ``path``.
    """
    cross = None
    if width * 3 == height * 4 and width % 4 == 0:
        cross = "cross"
    elif width * 4 == height * 3 and width % 3 == 0:
        cross = "vertical cross"
    if named == "panorama":
        if width != 2 * height:
            raise ValueError(f"{width}x{height} is not a panorama's 2:1")
        return "equirect"
    if named == "cross":
        if cross is None:
            raise ValueError(f"{width}x{height} is not a cross (4:3 or 3:4, whole faces)")
        return cross
    if named == "faces":
        raise ValueError('layout "faces" takes six face images ([sky] faces), not one image')
    if cross is not None:
        if path is not None and not _empty_outside_cross(read_image(path), cross):
            raise ValueError(
                f"a {width}x{height} image whose cells outside a cross are not empty: if it "
                'is a cross or a panorama, say so with [sky] layout = "cross" or "panorama"'
            )
        return cross
    if width == 2 * height:
        return "equirect"
    raise ValueError(
        f"{width}x{height} is neither a cross (4:3 or 3:4, whole faces) nor a panorama (2:1)"
    )


def _empty_outside_cross(image: np.ndarray, layout: str) -> bool:
    """True when the cells a cross leaves empty hold one flat colour (or none at all)."""
    columns, rows = (4, 3) if layout == "cross" else (3, 4)
    n = image.shape[1] // columns
    used = set(_cells(layout).values())
    empty = [
        image[row * n : (row + 1) * n, column * n : (column + 1) * n]
        for row in range(rows)
        for column in range(columns)
        if (column, row) not in used
    ]
    pixels = np.concatenate([cell.reshape(-1, cell.shape[-1]) for cell in empty])
    return bool(np.all(pixels == pixels[0]))


def check_faces(paths) -> int:
    """The face size of six face files: square, all of one size, all HDR or none."""
    if len({is_hdr(p) for p in paths}) > 1:
        raise SkyImageError("the six faces must be all HDR (.hdr, .exr) or all not")
    sizes = [image_size(p) for p in paths]
    for path, (width, height) in zip(paths, sizes):
        if width != height:
            raise SkyImageError(f"{shown(path)}: a face must be square, not {width}x{height}")
    if len(set(sizes)) != 1:
        listing = ", ".join(f"{Path(p).name} {w}x{h}" for p, (w, h) in zip(paths, sizes))
        raise SkyImageError(f"the six faces must be of one size: {listing}")
    return sizes[0][0]


def faces_to_layers(faces) -> np.ndarray:
    """Six face images (FACE_NAMES order, each NxNx3) as the cube's six layers."""
    return np.stack([np.asarray(faces[k])[:, ::-1] for k in LAYER_FACES])


def layers_to_faces(layers) -> list[np.ndarray]:
    """The inverse of faces_to_layers: the six face images in FACE_NAMES order."""
    faces = [None] * 6
    for layer, k in enumerate(LAYER_FACES):
        faces[k] = np.ascontiguousarray(np.asarray(layers[layer])[:, ::-1])
    return faces


def _cells(layout: str) -> dict:
    return CROSS_CELLS if layout == "cross" else VERTICAL_CROSS_CELLS


def cross_to_faces(image: np.ndarray, layout: str) -> list[np.ndarray]:
    """The six faces (FACE_NAMES order) cut from a horizontal or vertical cross."""
    n = image.shape[1] // (4 if layout == "cross" else 3)
    faces = []
    for name in FACE_NAMES:
        column, row = _cells(layout)[name]
        face = image[row * n : (row + 1) * n, column * n : (column + 1) * n]
        if layout == "vertical cross" and name == "nz":
            face = face[::-1, ::-1]  # stored upside down below the bottom face
        faces.append(face)
    return faces


def faces_to_cross(faces, layout: str = "cross") -> np.ndarray:
    """A horizontal (or vertical) cross of six faces; the empty cells are black."""
    n = faces[0].shape[0]
    columns, rows = (4, 3) if layout == "cross" else (3, 4)
    image = np.zeros((rows * n, columns * n, faces[0].shape[2]), faces[0].dtype)
    for name, face in zip(FACE_NAMES, faces):
        column, row = _cells(layout)[name]
        if layout == "vertical cross" and name == "nz":
            face = face[::-1, ::-1]
        image[row * n : (row + 1) * n, column * n : (column + 1) * n] = face
    return image


def panorama_directions(width: int, height: int) -> np.ndarray:
    """The unit direction of every pixel centre of a width x height panorama."""
    u = (np.arange(width) + 0.5) / width
    v = (np.arange(height) + 0.5) / height
    azimuth = (u - 0.5) * 2.0 * np.pi  # atan2(z, x)
    elevation = (0.5 - v) * np.pi
    el, az = np.meshgrid(elevation, azimuth, indexing="ij")
    return np.stack([np.cos(el) * np.cos(az), np.sin(el), np.cos(el) * np.sin(az)], axis=-1)


def layers_to_panorama(layers: np.ndarray, width: int) -> np.ndarray:
    """A 2:1 panorama sampled from the cube's layers (bilinear, within each face):
    uint8 for 8-bit layers, float32 for float ones."""
    from .cube_faces import face_coordinates

    height = width // 2
    directions = panorama_directions(width, height).reshape(-1, 3)
    face, s, t = face_coordinates(directions)
    n = layers.shape[1]
    x = np.clip((s + 1.0) * 0.5 * n - 0.5, 0, n - 1)
    y = np.clip((t + 1.0) * 0.5 * n - 0.5, 0, n - 1)
    x0, y0 = np.floor(x).astype(int), np.floor(y).astype(int)
    x1, y1 = np.minimum(x0 + 1, n - 1), np.minimum(y0 + 1, n - 1)
    fx, fy = (x - x0)[:, None], (y - y0)[:, None]
    data = layers.astype(np.float64)
    top = data[face, y0, x0] * (1 - fx) + data[face, y0, x1] * fx
    bottom = data[face, y1, x0] * (1 - fx) + data[face, y1, x1] * fx
    pixels = (top * (1 - fy) + bottom * fy).reshape(height, width, -1)
    if layers.dtype.kind == "f":  # float layers stay float: the sky's own values
        return pixels.astype(np.float32)
    return np.clip(np.rint(pixels), 0, 255).astype(np.uint8)


def float16_texels(colours: np.ndarray) -> np.ndarray:
    """Float colours as float16, values beyond its largest (65504) clamped first, so a
    bright sun stays the brightest a half float holds, never infinity."""
    limit = float(np.finfo(np.float16).max)
    return np.minimum(colours, limit).astype(np.float16)


def texels_of(colours: np.ndarray, texel_format: str) -> np.ndarray:
    """...x3 colours (a panorama, or the cube's layers) as ...x4 texels of the cube's
    format (a float format for HDR, half floats clamped to their range first; opaque
    alpha)."""
    panorama = colours
    shape = (*colours.shape[:-1], 4)
    if texel_format == "rgba8unorm":
        texels = np.full(shape, 255, np.uint8)
        texels[..., :3] = panorama
        return texels
    dtype = np.float16 if texel_format == "rgba16float" else np.float32
    texels = np.ones(shape, dtype)
    texels[..., :3] = float16_texels(panorama) if dtype == np.float16 else panorama
    return texels


def image_texels(cube) -> dict:
    """An image sky's texels as its cube's build uploads them (its ``source`` ->
    texels, plan/compute.py): a panorama's as they are (converted on the GPU), faces and
    crosses cut into the cube's six layers here; in the cube's texel format. ``cube``: a
    CubemapPlan (its layout, sources, size and format)."""
    if cube.layout == "equirect":
        panorama = read_image(cube.sources[0])
        return {"panorama": texels_of(panorama, cube.format)}
    if cube.layout == "faces":  # their sizes were checked from their headers (scene.Sky)
        faces = [read_image(path) for path in cube.sources]
    else:
        faces = cross_to_faces(read_image(cube.sources[0]), cube.layout)
    paths = cube.sources if cube.layout == "faces" else cube.sources * 6  # a cross: one file
    for path, face in zip(paths, faces):
        if face.shape[:2] != (cube.size, cube.size):  # changed since it was planned
            raise SkyImageError(f"{shown(path)}: its size changed since the scene was read")
    layers = faces_to_layers(faces)
    return {"sky texels": texels_of(layers, cube.format)}
