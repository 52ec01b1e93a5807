"""Skies from images: the orientation proven three ways (marks, layouts, three.js),
the round trip through export-sky, and every bad image refused with its name.

Every image is made here; none is downloaded.
"""

from __future__ import annotations

import base64
import json
import os
import shutil
import struct
import zlib
from dataclasses import replace

import numpy as np
import pytest
from PIL import Image, ImageDraw

from wgpu_skybox import Camera, Scene, Sky, make_plan, render
from wgpu_skybox.skies.images import (
    FACE_NAMES,
    FACE_NAMINGS,
    SkyImageError,
    faces_to_cross,
    faces_to_layers,
    layers_to_faces,
    layers_to_panorama,
    panorama_directions,
)

from helpers import IN_CI, REPO
from helpers.colour_reference import srgb_encode
from helpers.processes import run_cli

# A distinct colour a face, and two marks that tell every turn and mirror apart: a
# white square in the top-left corner and a black bar along the top-right.
COLOURS = {
    "px": (200, 40, 40),
    "nx": (40, 200, 40),
    "py": (40, 40, 200),
    "ny": (200, 200, 40),
    "pz": (200, 40, 200),
    "nz": (40, 200, 200),
}
N = 64


def marked_face(name: str, size: int = N) -> np.ndarray:
    image = Image.new("RGB", (size, size), COLOURS[name])
    draw = ImageDraw.Draw(image)
    k = size // 64
    draw.rectangle((2 * k, 2 * k, 17 * k, 17 * k), fill=(255, 255, 255))
    draw.rectangle((44 * k, 2 * k, 61 * k, 9 * k), fill=(0, 0, 0))
    return np.asarray(image).copy()


def smooth_face(index: int, size: int = N) -> np.ndarray:
    """A face with gentle gradients, so resampling changes it by less than a level."""
    y, x = np.mgrid[0:size, 0:size] / size
    channels = [
        60 + 40 * np.sin(2.0 * x + index),
        80 + 50 * y * np.cos(index),
        120 + 30 * np.sin(1.5 * (x + y) + 0.7 * index),
    ]
    return np.clip(np.stack(channels, -1), 0, 255).astype(np.uint8)


def write_faces(folder, faces, names=FACE_NAMES, suffix=".png"):
    folder.mkdir(parents=True, exist_ok=True)
    for name, face in zip(names, faces):
        Image.fromarray(face).save(folder / f"{name}{suffix}")
    return folder


def sky_only(sky: Sky) -> Scene:
    return Scene(sky=sky, spheres=(), floor=None)


def look(direction, up=(0.0, 1.0, 0.0), fov=90.0):
    return Camera(eye=(0.0, 0.0, 0.0), target=direction, up=up, fov=fov)


# -- 1. marks: where each image lands, and which way up -------------------------------------

# Looking along each axis (with up +Y for the four around, as three.js does): the image
# seen there, by the rule in wgpu_skybox/skies/images.py.
SEEN = [
    ((1, 0, 0), (0, 1, 0), "nx"),
    ((-1, 0, 0), (0, 1, 0), "px"),
    ((0, 0, 1), (0, 1, 0), "pz"),
    ((0, 0, -1), (0, 1, 0), "nz"),
    ((0, 1, 0), (0, 0, -1), "py"),  # looking up, the top of the view towards -Z
    ((0, -1, 0), (0, 0, 1), "ny"),  # looking down, the top of the view towards +Z
]


@pytest.mark.parametrize("direction, up, name", SEEN, ids=[s[2] for s in SEEN])
def test_each_face_appears_as_an_image_viewer_shows_it(device, tmp_path, direction, up, name):
    folder = write_faces(tmp_path / "sky", [marked_face(n) for n in FACE_NAMES])
    image = render(camera=look(direction, up), size=(N, N), scene=sky_only(Sky(faces=folder)))
    # A 90-degree view along an axis shows exactly one face, pixel for pixel.
    expected = marked_face(name)
    diff = np.abs(image[..., :3].astype(int) - expected.astype(int))
    assert np.percentile(diff, 99) <= 2, f"{name}: the view differs from the image"
    assert (image[6, 6, :3] > 240).all(), "the white mark is not top-left"
    assert (image[4, 55, :3] < 15).all(), "the black bar is not top-right"


def test_every_usual_naming_and_jpeg_faces_give_the_same_sky(device, tmp_path):
    faces = [smooth_face(k) for k in range(6)]
    camera = look((0.6, 0.3, -0.7), fov=100)
    images = []
    for k, naming in enumerate(FACE_NAMINGS):
        folder = write_faces(tmp_path / f"sky{k}", faces, naming)
        images.append(render(camera=camera, size=(96, 72), scene=sky_only(Sky(faces=folder))))
    assert all(np.array_equal(images[0], image) for image in images[1:])
    paths = [str(tmp_path / "sky0" / f"{n}.png") for n in FACE_NAMES]
    listed = render(camera=camera, size=(96, 72), scene=sky_only(Sky(faces=paths)))
    assert np.array_equal(listed, images[0])
    jpeg = write_faces(tmp_path / "jpeg", faces, suffix=".jpg")
    lossy = render(camera=camera, size=(96, 72), scene=sky_only(Sky(faces=jpeg)))
    assert np.abs(lossy.astype(int) - images[0].astype(int)).mean() < 3  # JPEG's own loss


# -- 2. the same faces as a cross and as a panorama -----------------------------------------

VIEWS = [
    ((1.0, 0.2, 0.3), (0, 1, 0)),
    ((-0.4, -0.5, 1.0), (0, 1, 0)),
    ((0.3, 1.0, 0.2), (0, 0, -1)),
    ((-1.0, 0.1, -0.9), (0, 1, 0)),
]


def test_a_cross_and_a_panorama_of_the_same_faces_give_the_same_frame(device, tmp_path):
    faces = [smooth_face(k) for k in range(6)]
    folder = write_faces(tmp_path / "faces", faces)
    Image.fromarray(faces_to_cross(faces)).save(tmp_path / "cross.png")
    Image.fromarray(faces_to_cross(faces, "vertical cross")).save(tmp_path / "vcross.png")
    # Sampled from the same cube at 8 times the face's resolution: resampling it back
    # costs less than a level on these gradients.
    panorama = layers_to_panorama(faces_to_layers(faces), 32 * N)
    Image.fromarray(panorama).save(tmp_path / "panorama.png")
    skies = {
        "faces": Sky(faces=folder),
        "cross": Sky(image=str(tmp_path / "cross.png")),
        "vertical cross": Sky(image=str(tmp_path / "vcross.png")),
        "panorama": Sky(image=str(tmp_path / "panorama.png"), face_size=N),
    }
    assert [s.layout for s in skies.values()] == ["faces", "cross", "vertical cross", "equirect"]
    for direction, up in VIEWS:
        frames = {
            name: render(camera=look(direction, up, 80), size=(80, 60), scene=sky_only(sky))
            for name, sky in skies.items()
        }
        for name in ("cross", "vertical cross"):
            assert np.array_equal(frames[name], frames["faces"]), name
        diff = np.abs(frames["panorama"].astype(int) - frames["faces"].astype(int))
        assert diff.max() <= 1, f"panorama: {diff.max()} levels at {direction}"


def test_the_plan_says_what_it_reads_and_converts(tmp_path, cli):
    faces = [smooth_face(k, 16) for k in range(6)]
    folder = write_faces(tmp_path / "faces", faces)
    panorama = tmp_path / "pano.png"
    Image.fromarray(np.zeros((64, 128, 3), np.uint8)).save(panorama)
    plan = make_plan(Scene(sky=Sky(faces=folder)))
    assert plan.cubemap.layout == "faces" and len(plan.cubemap.sources) == 6
    assert "read from the face images" in plan.describe() and "baked" not in plan.describe()
    result = cli("plan", "--sky-image", panorama, "--json")
    assert result.returncode == 0, result.stderr
    cube = json.loads(result.stdout)["cubemap"]
    assert cube["layout"] == "equirect" and cube["size"] == 32 and cube["bake"] == "gpu"
    assert cube["source_size"] == [128, 64]
    text = cli("plan", "--sky-image", panorama).stdout
    assert "converted on the GPU from the 128x64 panorama" in text


# -- 3. export, and load back ---------------------------------------------------------------


@pytest.mark.parametrize("layout", ["faces", "cross", "equirect"])
def test_export_then_load_gives_the_same_frame(device, tmp_path, layout, cli):
    out = tmp_path / ("faces" if layout == "faces" else f"{layout}.png")
    result = cli("export-sky", out, "--layout", layout, "--size", 128)
    assert result.returncode == 0, result.stderr
    camera = Camera.orbit(1.0)
    # Both drawn with the seed's preset: the export's (of the seed's scene, by default),
    # so the loaded texels are the original's.
    scene = Scene().with_sky(face_size=128)
    original = render(camera=camera, size=(160, 120), scene=scene, settings="seed")
    sky = Sky(faces=out) if layout == "faces" else Sky(image=str(out))
    loaded = Scene(sky=sky, color="seed")  # the seed's own colour rule, as exported
    assert loaded.sky.face_size == 128
    image = render(camera=camera, size=(160, 120), scene=loaded, settings="seed")
    diff = np.abs(image.astype(int) - original.astype(int))
    if layout == "equirect":  # resampled twice: cube -> panorama -> cube
        assert diff.mean() <= 0.1 and np.percentile(diff, 99) <= 1, (diff.mean(), diff.max())
    else:  # the texels themselves: exactly the frame
        assert diff.max() == 0


def test_the_library_exports_a_scene_at_the_quality_it_is_drawn_with():
    """export_sky's settings left out are the scene's default quality, as render()'s:
    the seed's preset for the seed's own scene, "fine" (rounded, the sun's edge
    covered) for any other."""
    from wgpu_skybox.model.scene import SEED_SCENE
    from wgpu_skybox.outputs.sky_export import export_plan
    from wgpu_skybox.plan.make import make_plan

    other = SEED_SCENE.with_sky(face_size=64)
    for scene in (SEED_SCENE, other):
        assert export_plan(scene, None).cubemap == make_plan(scene).cubemap
    assert export_plan(other, None).cubemap.quantize == "round"
    assert export_plan(SEED_SCENE, None).cubemap.quantize == "truncate"


def test_layers_and_faces_are_inverse():
    layers = np.random.default_rng(3).integers(0, 256, (6, 8, 8, 3), np.uint8)
    assert np.array_equal(faces_to_layers(layers_to_faces(layers)), layers)


def test_export_refuses_a_folder_holding_other_files(tmp_path, cli):
    folder = tmp_path / "holiday"
    folder.mkdir()
    (folder / "photo.jpg").write_bytes(b"precious")
    result = cli("export-sky", folder, "--layout", "faces")
    assert result.returncode == 2 and "holds other files" in result.stderr
    assert [p.name for p in folder.iterdir()] == ["photo.jpg"]


# -- 4. three.js shows the same images from the same camera ---------------------------------

THREE = REPO / "tests" / ".three" / "node_modules" / "three" / "build"
THREE_PAGE = """<!doctype html><html><head><link rel="icon" href="data:,"></head><body>
<script type="module">
import * as THREE from "./three.module.js";
// Drawn into the canvas, as a user sees it: three.js applies its tone mapping and
// output colour space only there (a render target gets linear light).
const renderer = new THREE.WebGLRenderer({ antialias: false, preserveDrawingBuffer: true });
renderer.setPixelRatio(1);
document.body.appendChild(renderer.domElement);
// three.js's defaults: sRGB output, 8-bit images decoded from sRGB (colorSpace below),
// float images linear; the tone mapping and exposure as the test asks.
const scene = new THREE.Scene();
function toBase64(bytes) {
  let text = "";
  for (let i = 0; i < bytes.length; i += 0x8000) {
    text += String.fromCharCode.apply(null, bytes.subarray(i, i + 0x8000));
  }
  return btoa(text);
}
const TONE_MAPPINGS = {
  none: THREE.NoToneMapping, linear: THREE.LinearToneMapping,
  reinhard: THREE.ReinhardToneMapping, aces: THREE.ACESFilmicToneMapping,
  agx: THREE.AgXToneMapping, neutral: THREE.NeutralToneMapping,
};
function floatPanorama({ width, height, data }) {
  // Half floats (as our cube keeps them), RGBA; a DataTexture is not flipped, so its
  // first row is v = 0, the bottom of the panorama: the rows come bottom first.
  const bytes = Uint8Array.from(atob(data), (c) => c.charCodeAt(0));
  const texture = new THREE.DataTexture(new Uint16Array(bytes.buffer), width, height,
    THREE.RGBAFormat, THREE.HalfFloatType);
  texture.colorSpace = THREE.LinearSRGBColorSpace;
  return texture;
}
window.show = async (options) => {
  const { faces, panorama, hdr, views, width, height, fov, toneMapping, exposure, raw } = options;
  // raw: bytes in and out as they are (wgpu-skybox's [output] color = "seed")
  renderer.outputColorSpace = raw ? THREE.LinearSRGBColorSpace : THREE.SRGBColorSpace;
  renderer.toneMapping = TONE_MAPPINGS[toneMapping || "none"];
  renderer.toneMappingExposure = exposure ?? 1.0;
  const texture = faces
    ? await new THREE.CubeTextureLoader().loadAsync(faces)
    : hdr ? floatPanorama(hdr) : await new THREE.TextureLoader().loadAsync(panorama);
  if (!faces) texture.mapping = THREE.EquirectangularReflectionMapping;
  if (!hdr) texture.colorSpace = raw ? THREE.NoColorSpace : THREE.SRGBColorSpace;
  texture.generateMipmaps = false;
  texture.minFilter = THREE.LinearFilter;
  texture.needsUpdate = true;  // the settings above take effect on the next upload
  scene.background = texture;
  renderer.setSize(width, height, false);
  const gl = renderer.getContext();
  const frames = [];
  for (const { direction, up } of views) {
    const camera = new THREE.PerspectiveCamera(fov, width / height, 0.1, 100);
    camera.up.set(...up);
    camera.lookAt(...direction);
    renderer.render(scene, camera);
    const pixels = new Uint8Array(width * height * 4);
    gl.readPixels(0, 0, width, height, gl.RGBA, gl.UNSIGNED_BYTE, pixels);
    const rows = new Uint8Array(pixels.length);  // WebGL rows come bottom first
    const row = width * 4;
    for (let y = 0; y < height; y++) {
      rows.set(pixels.subarray((height - 1 - y) * row, (height - y) * row), y * row);
    }
    frames.push(toBase64(rows));
  }
  return frames;
};
window.ready = true;
</script></body></html>
"""


@pytest.fixture(scope="module")
def three_page(browser):
    """A page of the session's headless Chromium with three.js (WebGL), serving the
    folder it returns."""
    from helpers.browser import open_page, serving

    if not (THREE / "three.module.js").is_file():
        if IN_CI:
            pytest.fail("CI=true and three.js is missing (make test installs it with npm)")
        pytest.skip("three.js is not installed: make test installs it (npm install three)")
    import tempfile

    with tempfile.TemporaryDirectory() as folder:
        for name in ("three.module.js", "three.core.js"):
            shutil.copyfile(THREE / name, os.path.join(folder, name))
        with open(os.path.join(folder, "index.html"), "w") as file:
            file.write(THREE_PAGE)
        with serving(folder) as server:
            page, log = open_page(browser, server.url + "index.html")
            page.wait_for_function("window.ready === true", timeout=30000)
            yield page, folder, log
            page.close()


def _three_frames(page, options, width, height):
    frames = page.evaluate("(o) => window.show(o)", options)
    return [np.frombuffer(base64.b64decode(f), np.uint8).reshape(height, width, 4) for f in frames]


THREE_VIEWS = [
    ((1.0, 0.0, 0.0), (0, 1, 0)),
    ((0.0, 0.0, -1.0), (0, 1, 0)),
    ((0.7, 0.4, 0.6), (0, 1, 0)),
    ((-0.6, -0.35, 0.7), (0, 1, 0)),
    ((-0.7, 0.35, -0.6), (0, 1, 0)),
    ((0.2, 1.0, -0.1), (0, 0, -1)),
    ((0.1, -1.0, 0.3), (0, 0, 1)),
    # Straight up and straight down with up +Y: three.js's lookAt nudges the view by
    # 1e-4 along z, which sets the roll; ours must be the same.
    ((0.0, 1.0, 0.0), (0, 1, 0)),
    ((0.0, -1.0, 0.0), (0, 1, 0)),
]


def _compare_with_three(frames, sky, fov, width, height, color=None):
    worst = []
    # Undithered: three.js's default output rounds each pixel without a dither.
    scene = replace(sky_only(sky), color=color, dither=False)
    for (direction, up), three in zip(THREE_VIEWS, frames):
        ours = render(camera=look(direction, up, fov), size=(width, height), scene=scene)
        diff = np.abs(ours[..., :3].astype(int) - three[..., :3].astype(int))
        worst.append((diff.mean(), np.percentile(diff, 99)))
    return worst


def test_three_js_shows_the_same_faces(device, three_page, tmp_path):
    page, folder, log = three_page
    faces = [marked_face(n) for n in FACE_NAMES]
    write_faces(tmp_path / "sky", faces)
    for name, face in zip(FACE_NAMES, faces):
        Image.fromarray(face).save(os.path.join(folder, f"{name}.png"))
    width, height, fov = 96, 72, 75.0
    views = [{"direction": d, "up": u} for d, u in THREE_VIEWS]
    options = {"faces": [f"{n}.png" for n in FACE_NAMES], "views": views}
    frames = _three_frames(
        page, options | {"width": width, "height": height, "fov": fov}, width, height
    )
    errors = _compare_with_three(frames, Sky(faces=tmp_path / "sky"), fov, width, height)
    # Filtering rounds differently in the two implementations: at most a level on
    # average, and the marks' edges within a few levels.
    for mean, p99 in errors:
        assert mean <= 1.0 and p99 <= 8, errors
    assert not log.errors


def test_three_js_shows_the_same_panorama(device, three_page, tmp_path):
    """Faces with a distinct gradient each, as a panorama, under the seed's rule (bytes in
    and out as they are): where and how the panorama lands."""
    page, folder, log = three_page
    panorama = layers_to_panorama(faces_to_layers([smooth_face(k) for k in range(6)]), 512)
    Image.fromarray(panorama).save(os.path.join(folder, "panorama.png"))
    Image.fromarray(panorama).save(tmp_path / "panorama.png")
    width, height, fov = 96, 72, 75.0
    views = [{"direction": d, "up": u} for d, u in THREE_VIEWS]
    options = {"panorama": "panorama.png", "views": views, "width": width, "height": height}
    frames = _three_frames(page, options | {"fov": fov, "raw": True}, width, height)
    sky = Sky(image=str(tmp_path / "panorama.png"))
    errors = _compare_with_three(frames, sky, fov, width, height, color="seed")
    for mean, p99 in errors:
        assert mean <= 1.0 and p99 <= 3, errors
    assert not log.errors


def test_three_js_decodes_and_encodes_an_8_bit_panorama_the_same(device, three_page, tmp_path):
    """The colour rule for 8-bit skies: decoded from sRGB before filtering, encoded on
    output, as three.js does with colorSpace = SRGBColorSpace and its default output."""
    page, folder, log = three_page
    image = np.clip(np.rint(255 * srgb_encode(hdr_panorama() / 9.5)), 0, 255).astype(np.uint8)
    Image.fromarray(image).save(os.path.join(folder, "smooth.png"))
    Image.fromarray(image).save(tmp_path / "smooth.png")
    width, height, fov = 96, 72, 75.0
    views = [{"direction": d, "up": u} for d, u in THREE_VIEWS]
    options = {"panorama": "smooth.png", "views": views, "width": width, "height": height}
    frames = _three_frames(page, options | {"fov": fov}, width, height)
    errors = _compare_with_three(
        frames, Sky(image=str(tmp_path / "smooth.png")), fov, width, height
    )
    for mean, p99 in errors:
        assert mean <= 0.6 and p99 <= 3, errors
    assert not log.errors


def _half_floats(image: np.ndarray) -> str:
    """An HxWx3 float image as base64 RGBA half floats, rows bottom first (DataTexture)."""
    texels = np.ones((*image.shape[:2], 4), np.float16)
    texels[..., :3] = image
    return base64.b64encode(np.ascontiguousarray(texels[::-1]).tobytes()).decode()


def hdr_panorama(width=256) -> np.ndarray:
    """A float panorama with colours from deep shadow to far beyond white: every part of
    each tone curve is crossed, hues included."""
    height = width // 2
    d = panorama_directions(width, height)
    up = 0.5 + 0.5 * d[..., 1]
    colours = np.stack(
        [
            0.02 + 6.0 * up**3,
            0.05 + 2.5 * (0.5 + 0.5 * d[..., 0]) ** 2,
            0.01 + 9.0 * np.clip(d[..., 2], 0, 1) ** 4 + 0.3 * up,
        ],
        -1,
    )
    return colours.astype(np.float16).astype(np.float32)  # as both keep it


@pytest.mark.parametrize("tone_map", ["aces", "reinhard", "agx", "neutral", "linear", "none"])
def test_three_js_tone_maps_an_hdr_panorama_the_same(device, three_page, tmp_path, tone_map):
    """The colour rule: an HDR sky exposed, tone mapped by three.js's operator of that
    name and sRGB-encoded, as three.js r187 shows it with its default output."""
    import OpenEXR

    page, folder, log = three_page
    image = hdr_panorama()
    exposure = 0.8
    with OpenEXR.File({"compression": OpenEXR.ZIP_COMPRESSION}, {"RGB": image}) as file:
        file.write(str(tmp_path / "sky.exr"))
    width, height, fov = 96, 72, 75.0
    views = [{"direction": d, "up": u} for d, u in THREE_VIEWS]
    hdr = {"width": image.shape[1], "height": image.shape[0], "data": _half_floats(image)}
    options = {"hdr": hdr, "views": views, "width": width, "height": height, "fov": fov}
    options |= {"toneMapping": tone_map, "exposure": exposure}
    frames = _three_frames(page, options, width, height)
    sky = Sky(image=str(tmp_path / "sky.exr"), tone_map=tone_map, exposure=exposure)
    errors = _compare_with_three(frames, sky, fov, width, height)
    for mean, p99 in errors:
        assert mean <= 0.6 and p99 <= 3, errors
    assert not log.errors


# -- 6. bad images ---------------------------------------------------------------------------


def _png_header(width: int, height: int) -> bytes:
    """A PNG that claims a size in its header and holds one (too short) row of data."""
    ihdr = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)

    def chunk(kind, data):
        return (
            struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
        )

    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(b"\0" * 16))


def _bad(tmp_path):
    good = [smooth_face(k, 16) for k in range(6)]
    cases = {}
    missing = write_faces(tmp_path / "missing", good)
    (missing / "nz.png").unlink()
    cases["a face missing"] = (missing, "no six face images")
    garbage = write_faces(tmp_path / "garbage", good)
    (garbage / "py.png").write_bytes(b"this is not a PNG file at all")
    cases["an unreadable face"] = (garbage, "py.png: not a readable image")
    truncated = write_faces(tmp_path / "truncated", [smooth_face(k, 256) for k in range(6)])
    data = (truncated / "pz.png").read_bytes()
    (truncated / "pz.png").write_bytes(data[: len(data) // 2])
    cases["a truncated face"] = (truncated, "pz.png: cannot be read")
    sizes = write_faces(tmp_path / "sizes", good[:5] + [smooth_face(5, 32)])
    cases["faces of different sizes"] = (sizes, "must be of one size")
    oblong = write_faces(
        tmp_path / "oblong", good[:2] + [np.zeros((16, 20, 3), np.uint8)] + good[3:]
    )
    cases["a face not square"] = (oblong, "py.png: a face must be square, not 20x16")
    wrong = tmp_path / "wrong.png"
    Image.fromarray(np.zeros((30, 50, 3), np.uint8)).save(wrong)
    cases["neither cross nor panorama"] = (wrong, "neither a cross")
    cases["no such file"] = (tmp_path / "nowhere.png", "no such file")
    text = tmp_path / "sky.txt"
    text.write_text("a sky")
    cases["not an image file"] = (text, "not a sky image")
    huge = tmp_path / "huge.png"
    huge.write_bytes(_png_header(40000, 20000))
    cases["too many pixels"] = (huge, "more pixels than a sky needs")
    wide = tmp_path / "wide.png"
    wide.write_bytes(_png_header(16400, 8200))
    cases["wider than the device"] = (wide, "larger than this device's")
    return cases


def test_bad_images_are_exit_2_naming_the_file(device, tmp_path):
    for what, (path, words) in _bad(tmp_path).items():
        # Real processes: a decoder's own words would go to the file descriptor.
        result = run_cli("snapshot", tmp_path / "out.png", "--sky-image", path, "--size", "32x24")
        assert result.returncode == 2, (what, result.stderr)
        assert words in result.stderr, (what, result.stderr)
        assert result.stderr.startswith("wgpu-skybox snapshot: error: "), what
        assert "Traceback" not in result.stderr and result.stderr.count("\n") == 1, what
        assert not (tmp_path / "out.png").exists(), what


def test_the_memory_budget_covers_the_panorama(tmp_path, cli):
    panorama = tmp_path / "pano.png"
    Image.fromarray(np.zeros((1024, 2048, 3), np.uint8)).save(panorama)
    result = cli("snapshot", tmp_path / "out.png", "--sky-image", panorama, "--memory-budget", "4")
    assert result.returncode == 2 and "budget" in result.stderr, result.stderr


def test_bad_sky_keys_in_a_scene_file(tmp_path):
    from wgpu_skybox import SceneFileError, load_scene

    good = write_faces(tmp_path / "faces", [smooth_face(k, 16) for k in range(6)])
    scene = tmp_path / "scene.toml"
    scene.write_text('[sky]\nfaces = "faces"\n')
    assert load_scene(scene).sky.faces[0] == str(good / "px.png")  # relative to the file
    for text, words in (
        ('[sky]\nfaces = ["a.png"]\n', "six image paths"),
        ('[sky]\nfaces = "faces"\nimage = "x.png"\n', "faces or an image, not both"),
        ("[sky]\nimage = 3\n", "a file path"),
        ('[sky]\nimage = "gone.png"\n', "gone.png: no such file"),
    ):
        scene.write_text(text)
        with pytest.raises(SceneFileError, match=words):
            load_scene(scene)
    with pytest.raises(SkyImageError):
        Sky(image=str(tmp_path / "gone.png"))
