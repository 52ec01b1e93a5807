"""Skies as users bring them: files from OpenEXR's own writer with lossy codecs, images a
camera or an editor writes (EXIF, 16-bit, palettes), images that only look like crosses;
HDR exported back to float files; and the sky's diffuse light, against numpy.

The colours against three.js are in test_sky_images.py (section 4).
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from PIL import Image

from wgpu_skybox import Camera, Floor, Scene, Sky, Sphere, make_plan, render
from wgpu_skybox.gpu.cube_texture import read_cube
from wgpu_skybox.skies.images import FACE_NAMES, SkyImageError, clamped_in, read_image

from helpers import REPO
from helpers.colour_reference import srgb_decode
from helpers.processes import run_cli

OpenEXR = pytest.importorskip("OpenEXR", reason="the [hdr] extra (pip install OpenEXR)")

CODECS = {
    "dwab": OpenEXR.DWAB_COMPRESSION,
    "dwaa": OpenEXR.DWAA_COMPRESSION,
    "b44": OpenEXR.B44_COMPRESSION,
    "piz": OpenEXR.PIZ_COMPRESSION,
    "pxr24": OpenEXR.PXR24_COMPRESSION,
}


def sky_only(sky, **fields) -> Scene:
    return Scene(sky=sky, spheres=(), floor=None, **fields)


def real_panorama(width=128) -> np.ndarray:
    """A panorama as real ones are: a dim ground, a bright sky with sharp detail (which
    the lossy codecs ring around, going below zero), and a sun far above white."""
    height = width // 2
    y, x = np.mgrid[0:height, 0:width]
    rng = np.random.default_rng(7)
    image = np.where((y < height // 2)[..., None], [0.6, 0.8, 1.4], [0.05, 0.04, 0.03])
    image = image * (1 + 0.5 * rng.random((height, width, 1)))
    image[(x // 4 + y // 4) % 2 == 0] *= 0.02  # sharp edges
    image[height // 4, width // 3] = [900.0, 850.0, 700.0]  # the sun
    # Real files from other writers' DWA hold slightly negative texels in the shadows
    # (one common one: 33 of 393,216 values, down to -3394); OpenEXR's own writer keeps
    # what it is given, so some are given here.
    image[height - 3, 5:40:7] = [-0.002, 0.01, -1e-4]
    image[height - 9, 60] = [-3394.0, 0.02, 0.01]
    return image.astype(np.float32)


def smooth_panorama(width=256) -> np.ndarray:
    """A float panorama smooth everywhere, from deep shadow to far beyond white."""
    from wgpu_skybox.skies.images import panorama_directions

    d = panorama_directions(width, width // 2)
    up = 0.5 + 0.5 * d[..., 1]
    channels = [0.02 + 6 * up**3, 0.05 + 2.5 * (0.5 + 0.5 * d[..., 0]) ** 2, 0.2 + up]
    return np.stack(channels, -1).astype(np.float32)


def write_exr(path, image, codec="zip", half=True, tiled=False, channels="RGBA"):
    header = {
        "compression": CODECS.get(codec, OpenEXR.ZIP_COMPRESSION),
        "type": OpenEXR.tiledimage if tiled else OpenEXR.scanlineimage,
    }
    if tiled:
        tiles = OpenEXR.TileDescription()
        tiles.xSize = tiles.ySize = 32
        header["tiles"] = tiles
    dtype = np.float16 if half else np.float32
    with warnings.catch_warnings():  # the test's own cast of its sun: its business
        warnings.simplefilter("ignore", RuntimeWarning)
        pixels = image.astype(dtype)
    if channels == "RGBA":
        alpha = np.full((*image.shape[:2], 1), 0.25, dtype)  # ignored: not a colour
        content = {"RGBA": np.concatenate([pixels, alpha], -1)}
    elif channels == "RGB":
        content = {"RGB": pixels}
    else:
        content = {
            c: OpenEXR.Channel(np.ascontiguousarray(pixels[..., k])) for k, c in enumerate(channels)
        }
    with OpenEXR.File(header, content) as file:
        file.write(str(path))
    return path


def openexr_reads(path) -> np.ndarray:
    """The file's colours as OpenEXR's own reader gives them (the independent side)."""
    with OpenEXR.File(str(path)) as file:
        return np.asarray(file.channels()["RGBA"].pixels, np.float64)[..., :3]


# -- 1. real HDR files -------------------------------------------------------------------


@pytest.mark.parametrize("tiled", [False, True], ids=["scanline", "tiled"])
@pytest.mark.parametrize("half", [True, False], ids=["half", "float"])
@pytest.mark.parametrize("codec", ["dwab", "dwaa", "b44", "piz", "pxr24"])
def test_lossy_exrs_are_read_as_openexr_reads_them_negatives_clamped(tmp_path, codec, half, tiled):
    path = write_exr(tmp_path / "sky.exr", real_panorama(), codec, half, tiled)
    theirs = openexr_reads(path)
    negatives = int(np.count_nonzero(theirs < 0))
    ours = read_image(path)
    assert ours.dtype == np.float32 and ours.shape == theirs.shape
    assert np.array_equal(ours, np.maximum(theirs, 0).astype(np.float32))
    assert negatives >= 6  # the ones given survive each codec
    scene = sky_only(Sky(image=str(path)))
    # The sky's files are counted once, by the loader, and handed to the plan.
    plan = make_plan(scene, clamped=clamped_in(scene.sky))
    assert plan.cubemap.clamped == negatives
    assert f"clamped {negatives:,} negative values" in plan.describe()


@pytest.mark.parametrize("kind", ["dwab", "bright sun"])
def test_real_skies_render_without_warnings_or_nan(device, tmp_path, kind):
    """The lossy codecs' negative texels (DWAB compresses half floats lossily), and a
    sun beyond the half-float limit (stored as full floats), cast and prefiltered with
    numpy's warnings as errors: no overflow, no infinity, no NaN anywhere."""
    from wgpu_skybox import OffscreenRenderer

    image = real_panorama()
    if kind == "dwab":
        path = write_exr(tmp_path / "sky.exr", image, "dwab", half=True)
        assert openexr_reads(path).min() < 0, "no negative texel to clamp"
    else:  # beyond 65504: infinity if cast as it is (a disc of texels, not one)
        image[4:12, 8:24] = [2e6, 1.5e6, 1e6]
        path = write_exr(tmp_path / "sky.exr", image, "zip", half=False)
    spheres = (Sphere(roughness=0.4), Sphere(center=(2.5, 1, 0)))
    scene = Scene(sky=Sky(image=str(path)), spheres=spheres)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        renderer = OffscreenRenderer(device, scene=scene)
        frame = renderer.render(time=0.5, size=(96, 72))
    texture = renderer.scene_renderer.cube_texture
    cube = read_cube(device, texture).astype(np.float32)
    assert np.all(np.isfinite(cube)) and cube.min() >= 0
    if kind == "bright sun":
        assert cube.max() == 65504.0  # the brightest a half float holds
    # Every mip level finite too (a NaN there spreads, as a black disc on the sphere).
    for level in range(1, texture.mip_level_count):
        n = max(1, texture.size[0] >> level)
        data = device.queue.read_texture(
            {"texture": texture, "origin": (0, 0, 0), "mip_level": level},
            {"offset": 0, "bytes_per_row": max(256, n * 8), "rows_per_image": n},
            (n, n, 6),
        )
        assert np.all(np.isfinite(np.frombuffer(data, np.float16)))
    assert frame.shape == (72, 96, 4)


def test_rgba32float_keeps_a_sun_beyond_half_floats(device, tmp_path):
    from wgpu_skybox import OffscreenRenderer, RenderSettings

    image = np.full((16, 32, 3), 0.5, np.float32)
    image[4, 10] = [3e5, 2e5, 1e5]
    path = write_exr(tmp_path / "sky.exr", image, "zip", half=False, channels="RGB")
    scene = sky_only(Sky(image=str(path), face_size=8))
    renderer = OffscreenRenderer(
        device, scene=scene, settings=RenderSettings(texel_format="rgba32float")
    )
    assert renderer.scene_renderer.plan.cubemap.format == "rgba32float"
    cube = read_cube(device, renderer.scene_renderer.cube_texture)
    assert cube.dtype == np.float32 and cube.max() > 65504 * 1.1


def test_non_finite_texels_are_an_error_naming_how_many_and_where(tmp_path):
    image = np.ones((16, 32, 3), np.float32)
    image[3, 5, 1] = np.nan
    image[9, 2] = np.inf
    path = write_exr(tmp_path / "bad.exr", image, "zip", half=False, channels="RGB")
    scene = sky_only(Sky(image=str(path)))
    make_plan(scene)  # the plan decodes no image: the sky's loader meets the texels
    with pytest.raises(
        SkyImageError, match=r"bad.exr: 2 texel\(s\) are not finite .* row 3, column 5"
    ):
        clamped_in(scene.sky)


@pytest.mark.parametrize("channels", ["RGBA", "RGB", "R,G,B", "Y", "Y,RY,BY"])
def test_exr_channel_sets(tmp_path, channels):
    rng = np.random.default_rng(3)
    rgb = (0.1 + rng.random((8, 16, 3)) * 4).astype(np.float32)
    if channels == "Y":
        rgb[...] = rgb[..., :1]
        content = "Y"
    elif channels == "Y,RY,BY":
        # Luminance and chroma as OpenEXR defines them (Rec. 709 weights, its default
        # chromaticities): Y, then RY = (R - Y) / Y and BY = (B - Y) / Y.
        y = rgb @ np.array([0.2126, 0.7152, 0.0722])
        stacked = np.stack([y, (rgb[..., 0] - y) / y, (rgb[..., 2] - y) / y], -1)
        write_exr(tmp_path / "sky.exr", stacked, "zip", half=False, channels=["Y", "RY", "BY"])
        content = None
    else:
        content = channels.split(",") if "," in channels else channels
    if content is not None:
        write_exr(tmp_path / "sky.exr", rgb, "zip", half=False, channels=content)
    assert np.allclose(read_image(tmp_path / "sky.exr"), rgb, rtol=1e-5, atol=1e-6)


def test_openexr_diagnostics_stay_off_the_terminal(tmp_path):
    path = write_exr(tmp_path / "sky.exr", real_panorama(), "piz")
    data = bytearray(path.read_bytes())
    for i in range(400, len(data), 97):  # the pixel data damaged, the header whole
        data[i] ^= 0x5A
    path.write_bytes(bytes(data))
    out = tmp_path / "out.png"
    # A real process: OpenEXR writes to the file descriptor, past sys.stderr.
    result = run_cli("snapshot", out, "--sky-image", path, "--size", "32x24")
    assert result.returncode == 2 and not out.exists()
    assert result.stdout == ""
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "error:" in lines[0] and "sky.exr" in lines[0], result.stderr


# -- 3. images out ------------------------------------------------------------------------


@pytest.mark.parametrize("layout", ["equirect", "cross", "faces"])
@pytest.mark.parametrize("kind", ["exr", "hdr"])
def test_hdr_skies_export_to_float_files_and_back(device, tmp_path, layout, kind, cli):
    source = write_exr(tmp_path / "sky.exr", smooth_panorama(), "zip", half=True, channels="RGB")
    name = "faces" if layout == "faces" else f"out.{kind}"
    options = ["--image-format", kind] if layout == "faces" else []
    result = cli("export-sky", tmp_path / name, "--layout", layout, "--sky-image", source, *options)
    assert result.returncode == 0, result.stderr
    back = tmp_path / name
    written = sorted(p.name for p in back.iterdir()) if layout == "faces" else [back.name]
    if layout == "faces":
        assert written == sorted(f"{n}.{kind}" for n in FACE_NAMES)
    camera = Camera(eye=(0, 0, 0), target=(0.8, 0.35, -0.5), fov=80)
    original = render(camera=camera, size=(96, 72), scene=sky_only(Sky(image=str(source))))
    sky = Sky(faces=back) if layout == "faces" else Sky(image=str(back))
    again = render(camera=camera, size=(96, 72), scene=sky_only(sky))
    diff = np.abs(original.astype(int) - again.astype(int))
    if layout == "equirect":  # resampled twice: cube -> panorama -> cube
        assert diff.mean() <= 0.6 and np.percentile(diff, 99) <= 3, (diff.mean(), diff.max())
    else:  # the texels themselves, in each format's precision: within a level
        assert diff.max() <= 1, diff.max()


def test_an_8_bit_file_of_an_hdr_sky_needs_a_tone_map(device, tmp_path, cli):
    source = write_exr(tmp_path / "sky.exr", real_panorama(), "zip", channels="RGB")
    refused = cli("export-sky", tmp_path / "out.png", "--layout", "cross", "--sky-image", source)
    assert refused.returncode == 2 and "--tone-map" in refused.stderr
    assert not (tmp_path / "out.png").exists()
    made = cli(
        "export-sky", tmp_path / "faces8", "--layout", "faces", "--sky-image", source,
        "--image-format", "png", "--tone-map", "agx", "--exposure", "0.5",
    )  # fmt: skip
    assert made.returncode == 0, made.stderr
    assert sorted(p.name for p in (tmp_path / "faces8").iterdir()) == sorted(
        f"{n}.png" for n in FACE_NAMES
    )
    cross = cli(
        "export-sky", tmp_path / "cross.png", "--layout", "cross", "--sky-image", source,
        "--tone-map", "reinhard", "--exposure", "2",
    )  # fmt: skip
    assert cross.returncode == 0, cross.stderr
    # Each texel: the float cube's value, exposed, Reinhard, sRGB-encoded.
    from helpers.colour_reference import srgb_encode, tone_map

    image = np.asarray(Image.open(tmp_path / "cross.png").convert("RGB")).astype(float)
    layers = read_cube(device, _cube_of(device, Sky(image=str(source))))
    n = layers.shape[1]
    pz = layers[4, :, ::-1, :3].astype(np.float64)  # layer +Z holds pz mirrored
    expected = 255 * srgb_encode(tone_map("reinhard", pz, 2.0))
    assert np.abs(image[n : 2 * n, n : 2 * n] - expected).max() <= 1.0


def _cube_of(device, sky):
    from wgpu_skybox import OffscreenRenderer

    return OffscreenRenderer(device, scene=sky_only(sky)).scene_renderer.cube_texture


def test_an_8_bit_sky_is_not_written_as_float(tmp_path, cli):
    result = cli("export-sky", tmp_path / "out.exr", "--layout", "equirect")
    assert result.returncode == 2 and "an 8-bit sky is written as PNG" in result.stderr


def test_export_help_lists_only_what_changes_the_sky(cli):
    text = cli("export-sky", "--help").stdout
    for option in ("--sky-image", "--texel-format", "--tone-map", "--exposure", "--image-format"):
        assert option in text
    for frame_only in ("--msaa", "--checker", "--edges", "--sphere", "--supersample", "--quality"):
        assert frame_only not in text, frame_only
    assert ".exr" in text and ".hdr" in text


# -- 4. inputs a viewer shows differently -------------------------------------------------


def test_exif_orientation_is_applied(tmp_path):
    upright = np.zeros((8, 16, 3), np.uint8)
    upright[:2] = 255  # a white band along the top
    # Stored turned a quarter anticlockwise, with the tag (6) that says to show it
    # turned a quarter clockwise.
    stored = np.rot90(upright, k=1)
    exif = Image.Exif()
    exif[0x0112] = 6
    Image.fromarray(stored).save(tmp_path / "camera.jpg", exif=exif, quality=100)
    image = read_image(tmp_path / "camera.jpg")
    assert image.shape == upright.shape
    assert image[:2].mean() > 240 and image[3:].mean() < 15
    from wgpu_skybox.skies.images import image_size

    assert image_size(tmp_path / "camera.jpg") == (16, 8)


@pytest.mark.parametrize("mode", ["I;16", "LA", "P", "1", "L"])
def test_grey_palette_and_1_bit_images_read_to_their_true_values(tmp_path, mode):
    levels = np.array([0, 1000, 30000, 65535]) if mode == "I;16" else np.array([0, 60, 200, 255])
    pixels = np.tile(levels, (4, 1))
    if mode == "I;16":
        image = Image.fromarray(pixels.astype(np.uint16))  # 16-bit grey
        expected = np.rint(levels * 255 / 65535)
    elif mode == "1":
        image = Image.fromarray(pixels > 100)
        expected = np.where(levels > 100, 255, 0)
    else:
        image = Image.fromarray(pixels.astype(np.uint8), "L").convert(mode)
        expected = levels
    image.save(tmp_path / "grey.png")
    read = read_image(tmp_path / "grey.png")
    assert np.array_equal(read[0, :, 0], expected) and np.all(read[..., 0] == read[..., 2])


def test_a_folder_with_two_sets_or_two_files_for_a_face_is_refused(tmp_path):
    face = Image.new("RGB", (8, 8), (10, 20, 30))
    for name in FACE_NAMES:
        face.save(tmp_path / f"{name}.png")
    face.save(tmp_path / "px.jpg")
    with pytest.raises(SkyImageError, match=r"two files for one face \(px.jpg and px.png\)"):
        Sky(faces=tmp_path)
    (tmp_path / "px.jpg").unlink()
    for name in ("posx", "negx", "posy", "negy", "posz", "negz"):
        face.save(tmp_path / f"{name}.png")
    with pytest.raises(SkyImageError, match="two sets of faces"):
        Sky(faces=tmp_path)


def test_a_4_by_3_picture_is_not_taken_for_a_cross(tmp_path, cli):
    picture = REPO / "docs" / "skybox.png"  # a 4:3 frame of the scene, not a cross
    assert Image.open(picture).size[0] * 3 == Image.open(picture).size[1] * 4
    with pytest.raises(SkyImageError, match='layout = "cross" or "panorama"'):
        Sky(image=str(picture))
    result = cli("snapshot", tmp_path / "o.png", "--sky-image", picture)
    assert result.returncode == 2 and "layout" in result.stderr
    # Said to be a cross, it is one; a real cross (empty cells flat) needs no word.
    assert Sky(image=str(picture), image_layout="cross").layout == "cross"
    cross = np.zeros((48, 64, 3), np.uint8)
    cross[16:32] = 200
    cross[:, 16:32] = 120
    Image.fromarray(cross).save(tmp_path / "cross.png")
    assert Sky(image=str(tmp_path / "cross.png")).layout == "cross"
    (tmp_path / "scene.toml").write_text('[sky]\nimage = "cross.png"\nlayout = "panorama"\n')
    result = cli("plan", "--scene", tmp_path / "scene.toml")
    assert result.returncode == 2 and "not a panorama" in result.stderr


# -- 6. memory ----------------------------------------------------------------------------


def test_the_estimate_counts_mips_and_float_panoramas(tmp_path):
    write_exr(tmp_path / "sky.exr", np.ones((256, 512, 3), np.float32), "zip", channels="RGB")
    plan = make_plan(
        Scene(sky=Sky(image=str(tmp_path / "sky.exr")), spheres=(Sphere(roughness=0.5),))
    )
    from wgpu_skybox.plan.memory import scene_allocations

    parts = {p.name: p.bytes for p in scene_allocations(plan)}
    assert parts["sky panorama"] == 512 * 256 * 8  # float16 RGBA
    levels = plan.cubemap.mip_levels
    assert levels > 1
    assert parts["sky cube map"] == 6 * 8 * sum((128 >> k) ** 2 for k in range(levels))


def test_an_export_that_cannot_fit_is_refused_before_any_work(tmp_path, cli):
    import time

    start = time.perf_counter()
    result = cli(
        "export-sky", tmp_path / "big.png", "--layout", "equirect", "--sky-image",
        _flat_panorama(tmp_path), "--memory-budget", "256",
    )  # fmt: skip
    assert result.returncode == 2 and "budget" in result.stderr
    huge = cli("export-sky", tmp_path / "faces", "--layout", "faces", "--size", "16384")
    assert huge.returncode == 2 and "16384" in huge.stderr or "MiB" in huge.stderr, huge.stderr
    assert not (tmp_path / "faces").exists() and not (tmp_path / "big.png").exists()
    assert time.perf_counter() - start < 30  # no bake of 16384-texel faces first


def _flat_panorama(tmp_path):
    Image.new("RGB", (8192, 4096), (90, 120, 200)).save(tmp_path / "wide.png")
    return tmp_path / "wide.png"


# -- 7. diffuse light from the sky --------------------------------------------------------


def _cube_irradiance(layers: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """E(n) = sum over every texel of L cos(theta) d(omega): the brute-force integral of
    the cube's texels (float64), independent of the harmonics."""
    from wgpu_skybox.skies.cube_faces import face_directions

    n = layers.shape[1]
    total = np.zeros((len(normals), 3))
    s = (np.arange(n) + 0.5) / n * 2 - 1
    ss, tt = np.meshgrid(s, s)
    solid = (2.0 / n) ** 2 / (1 + ss**2 + tt**2) ** 1.5
    for face in range(6):
        d = face_directions(face, n).reshape(-1, 3)
        cosine = np.maximum(normals @ d.T, 0.0)  # (normals, texels)
        total += cosine @ (layers[face].reshape(-1, 3) * solid.reshape(-1, 1))
    return total


def _irradiance_of(device, scene, settings=None):
    from wgpu_skybox import OffscreenRenderer

    renderer = OffscreenRenderer(device, scene=scene, settings=settings).scene_renderer
    data = device.queue.read_buffer(renderer.resources.irradiance_buffer)
    return renderer, np.frombuffer(data, np.float32).reshape(11, 4)[:9, :3].astype(np.float64)


def _evaluate(coefficients, normals):
    return _basis(normals) @ coefficients


def _basis(normals):
    x, y, z = normals.T
    return np.stack(
        [
            np.full_like(x, 0.282095), 0.488603 * y, 0.488603 * z, 0.488603 * x,
            1.092548 * x * y, 1.092548 * y * z, 0.315392 * (3 * z * z - 1),
            1.092548 * x * z, 0.546274 * (x * x - y * y),
        ],
        -1,
    )  # fmt: skip


def test_the_irradiance_matches_a_numpy_integral_of_the_cube(device, tmp_path):
    """A smooth HDR sky: its order-2 harmonics, projected on the GPU, give E(n) within
    1 % of the brute-force integral for normals all around."""
    from wgpu_skybox.skies.images import panorama_directions

    d = panorama_directions(256, 128)
    image = np.stack([1.2 + d[..., 1], 0.8 + 0.5 * d[..., 0], 0.6 + 0.4 * d[..., 2] ** 2], -1)
    write_exr(tmp_path / "sky.exr", image.astype(np.float32), "zip", half=False, channels="RGB")
    scene = Scene(sky=Sky(image=str(tmp_path / "sky.exr")), floor=Floor(lit="sky"), spheres=())
    renderer, coefficients = _irradiance_of(device, scene)
    layers = read_cube(device, renderer.cube_texture)[..., :3].astype(np.float64)
    rng = np.random.default_rng(5)
    normals = rng.normal(size=(64, 3))
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    normals = np.concatenate([normals, np.eye(3), -np.eye(3)])
    exact = _cube_irradiance(layers, normals)
    ours = _evaluate(coefficients, normals)
    assert np.max(np.abs(ours - exact) / exact) <= 0.01


def _fibonacci_normals(count: int) -> np.ndarray:
    i = np.arange(count)
    z = 1 - (2 * i + 1) / count
    r = np.sqrt(1 - z * z)
    phi = np.pi * (3 - np.sqrt(5)) * i
    return np.stack([r * np.cos(phi), r * np.sin(phi), z], -1)


def _sun_light_of(device, renderer):
    """The sun kept beside the harmonics: its direction and its light (rgb)."""
    data = device.queue.read_buffer(renderer.resources.irradiance_buffer)
    values = np.frombuffer(data, np.float32).reshape(11, 4).astype(np.float64)
    return values[9, :3], values[10, :3]


@pytest.mark.parametrize("disc", ["baked", "drawn"])
@pytest.mark.parametrize("elevation", [30.0, 70.0, 2.0])
def test_the_physical_sky_s_irradiance_is_never_negative_and_its_sun_exact(device, elevation, disc):
    """The sun's disc inside the harmonics rang them negative for 88 of these 400 normals
    at 30 degrees (97 at 70, 35 at 2) and put E(n) 8.5-9 % of its largest value off the
    integral. Kept out of them and added back as a light, every normal's harmonic part is
    positive and E(n) (harmonics + sun light x cos) is within 1 % of the largest E of the
    brute-force integral of the sky's light: the cube's, disc included where it is baked
    (0.29-0.48 % measured); where the disc is drawn per pixel the cube holds the sky alone,
    and the disc's irradiance on a surface it lies wholly above is its light x cos."""
    from wgpu_skybox import Atmosphere, RenderSettings

    sky = Sky(atmosphere=Atmosphere(sun_elevation=elevation, sun_azimuth=20.0))
    scene = Scene(sky=sky, floor=Floor(lit="sky"))
    renderer, coefficients = _irradiance_of(device, scene, RenderSettings(sun_disc=disc))
    direction, light = _sun_light_of(device, renderer)
    assert np.allclose(direction, sky.atmosphere.sun, atol=1e-6)
    assert 0 < light[2] < light[1] < light[0] < 1  # reddened by the air, dimmed
    layers = read_cube(device, renderer.cube_texture)[..., :3].astype(np.float64)
    normals = _fibonacci_normals(400)
    harmonic = _evaluate(coefficients, normals)
    assert harmonic.min() > 0, int((harmonic <= 0).any(axis=1).sum())
    sun = light * np.maximum(normals @ direction, 0)[:, None]
    ours = harmonic + sun
    exact = _cube_irradiance(layers, normals) + (sun if disc == "drawn" else 0.0)
    assert np.abs(ours - exact).max() <= 0.01 * exact.max()


def test_a_small_bright_spot_in_an_image_sky_is_windowed_never_negative(device, tmp_path):
    """An HDR panorama with a sun of its own (1e4 over a 2 x 2 patch of a dim sky) rings
    its harmonics negative over most of the far side; the window takes the least it must
    of bands 1 and 2 so that no normal's E is negative, and leaves the smooth sky of the
    test above untouched (there it is within 1 % of the integral). No sun light is kept
    beside an image sky's harmonics. (A sky that is mostly one small spot cannot be both
    non-negative and exact in nine harmonics: here the spot's side keeps about half its E.)"""
    from wgpu_skybox.skies.images import panorama_directions

    d = panorama_directions(256, 128)
    image = np.full((128, 256, 3), 0.05, np.float32) * (1.5 + d[..., 1:2])
    image[40:42, 100:102] = 1e4
    write_exr(tmp_path / "sun.exr", image, "zip", half=False, channels="RGB")
    scene = Scene(sky=Sky(image=str(tmp_path / "sun.exr")), floor=Floor(lit="sky"), spheres=())
    renderer, coefficients = _irradiance_of(device, scene)
    assert np.array_equal(_sun_light_of(device, renderer)[1], np.zeros(3))
    rng = np.random.default_rng(7)
    normals = rng.normal(size=(20000, 3))
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    layers = read_cube(device, renderer.cube_texture)[..., :3].astype(np.float64)
    unwindowed = _evaluate(_projection(layers), normals[:400])
    assert unwindowed.min() < 0  # the case is hard: without the window it rings
    assert _evaluate(coefficients, normals).min() >= 0
    # The window is Hann's at one strength t for both bands, w = (1 + cos(pi t (1/2, 1))) / 2,
    # and the least that keeps the 2048 normals the GPU tests non-negative: at a strength
    # a hundredth less, some of them are negative.
    plain = _projection(layers)
    assert np.allclose(coefficients[0], plain[0], rtol=1e-3)
    w1 = np.median(coefficients[1:4] / plain[1:4])
    w2 = np.median(coefficients[4:9] / plain[4:9])
    t = 2 * np.arccos(2 * w1 - 1) / np.pi
    assert 0 < t <= 1 and abs(w2 - (1 + np.cos(np.pi * t)) / 2) < 2e-3, (w1, w2, t)
    fibonacci = _fibonacci_normals(2048)

    def windowed(strength):
        a, b = (1 + np.cos(np.pi * strength * np.array([0.5, 1.0]))) / 2
        return _evaluate(plain * np.array([1] + [a] * 3 + [b] * 5)[:, None], fibonacci)

    assert windowed(t).min() >= -1e-4 * plain[0].min() and windowed(t - 0.01).min() < 0


def _device_srgb_decode(device) -> np.ndarray:
    """What the device's textureLoad gives for each of the 256 sRGB bytes."""
    import wgpu

    texture = device.create_texture(
        size=(256, 1, 1),
        format="rgba8unorm-srgb",
        usage=wgpu.TextureUsage.TEXTURE_BINDING | wgpu.TextureUsage.COPY_DST,
    )
    texels = np.zeros((1, 256, 4), np.uint8)
    texels[0, :, 0] = np.arange(256)
    device.queue.write_texture({"texture": texture}, texels, {"bytes_per_row": 1024}, (256, 1, 1))
    out = device.create_buffer(
        size=1024, usage=wgpu.BufferUsage.STORAGE | wgpu.BufferUsage.COPY_SRC
    )
    code = """
        @group(0) @binding(0) var levels: texture_2d<f32>;
        @group(0) @binding(1) var<storage, read_write> decoded: array<f32>;
        @compute @workgroup_size(64)
        fn main(@builtin(global_invocation_id) id: vec3u) {
            decoded[id.x] = textureLoad(levels, vec2i(i32(id.x), 0), 0).r;
        }"""
    pipeline = device.create_compute_pipeline(
        layout="auto",
        compute={"module": device.create_shader_module(code=code), "entry_point": "main"},
    )
    bind_group = device.create_bind_group(
        layout=pipeline.get_bind_group_layout(0),
        entries=[
            {"binding": 0, "resource": texture.create_view()},
            {"binding": 1, "resource": {"buffer": out}},
        ],
    )
    encoder = device.create_command_encoder()
    compute = encoder.begin_compute_pass()
    compute.set_pipeline(pipeline)
    compute.set_bind_group(0, bind_group)
    compute.dispatch_workgroups(4)
    compute.end()
    device.queue.submit([encoder.finish()])
    return np.frombuffer(device.queue.read_buffer(out), np.float32).astype(np.float64)


def _projection(layers: np.ndarray) -> np.ndarray:
    """The nine harmonics of the cube's texels with each band's lobe factor, in float64."""
    from wgpu_skybox.skies.cube_faces import face_directions

    n = layers.shape[1]
    s = (np.arange(n) + 0.5) / n * 2 - 1
    ss, tt = np.meshgrid(s, s)
    solid = ((2.0 / n) ** 2 / (1 + ss**2 + tt**2) ** 1.5).reshape(-1, 1)
    total = np.zeros((9, 3))
    for face in range(6):
        d = face_directions(face, n).reshape(-1, 3)
        basis = _basis(d)  # (texels, 9)
        total += basis.T @ (layers[face].reshape(-1, 3) * solid)
    lobe = np.array([np.pi] + [2 * np.pi / 3] * 3 + [np.pi / 4] * 5)
    return total * lobe[:, None]


def test_the_seed_sky_lights_the_floor_in_linear_light(device):
    """An 8-bit sky under linear light: the harmonics are those of the decoded texels
    (against numpy's projection), and a lit floor pixel is its decoded checker times
    E(up) / pi, encoded. (Order 2 smooths the seed's sun glow: there E(up) is 3.5 %
    above the brute-force integral, the approximation's own error, not the GPU's.)"""
    from wgpu_skybox.skies.bake import bake_faces

    from helpers.colour_reference import srgb_encode

    # Undithered: the pixel is held to the formula (test_dither.py holds the dither).
    scene = Scene(floor=Floor(lit="sky", reflection=0.0), spheres=(), color="srgb", dither=False)
    # The seed's preset: its truncating bake is bake_faces' (fine rounds, covers the sun).
    renderer, coefficients = _irradiance_of(device, scene, "seed")
    # The device decodes sRGB texels itself, lavapipe within 0.75 % of the exact curve
    # above level 50 (2.5 % below): the projection is held to the values it decodes.
    decoded = _device_srgb_decode(device)
    assert np.allclose(decoded[50:], srgb_decode(np.arange(50, 256) / 255), rtol=0.0075)
    layers = decoded[bake_faces(256)[..., :3]]
    assert np.allclose(coefficients, _projection(layers), rtol=1e-3, atol=1e-4)
    up = np.array([[0.0, 1.0, 0.0]])
    irradiance = _evaluate(coefficients, up)[0]
    camera = Camera(eye=(0.3, 3.0, 0.2), target=(0.3, 0.0, 0.0), fov=30)
    frame = render(camera=camera, size=(64, 48), scene=scene, settings="seed")
    light_cell = srgb_decode(0.85 * np.array([0.72, 0.74, 0.80]))  # x, z in [0, 2): even
    expected = 255 * srgb_encode(light_cell * irradiance / np.pi)
    assert np.abs(frame[24, 32, :3] - expected).max() <= 1


def test_a_diffuse_sphere_and_a_night_sky(device, tmp_path):
    night = np.full((32, 64, 3), 0.002, np.float32)
    write_exr(tmp_path / "night.exr", night, "zip", half=False, channels="RGB")
    sphere = Sphere(material="diffuse", albedo=(0.9, 0.9, 0.9))
    scene = Scene(
        sky=Sky(image=str(tmp_path / "night.exr"), tone_map="linear"),
        spheres=(sphere,),
        floor=Floor(lit="sky"),
        dither=False,  # held to the formula (test_dither.py holds the dither)
    )
    frame = render(time=0.0, size=(64, 48), scene=scene)
    # A uniform sky of radiance L: E = pi L everywhere, a diffuse surface shows albedo L.
    from helpers.colour_reference import srgb_encode

    assert frame[..., :3].max() <= 255 * srgb_encode(0.002) + 1
    unlit = render(time=0.0, size=(64, 48), scene=Scene(sky=scene.sky, spheres=(sphere,)))
    assert unlit[..., :3].max() > 150  # the unlit checker glares beside it


def test_nothing_is_built_for_diffuse_light_unless_asked(tmp_path):
    plain = make_plan(Scene(color="srgb"))
    assert not plain.cubemap.irradiance and plain.lit == ()
    assert all("irradiance_sh" not in p.shader for p in plain.passes)
    lit = make_plan(Scene(floor=Floor(lit="sky")))
    assert lit.cubemap.irradiance and lit.lit == ("floor",)
    assert "spherical harmonics" in lit.describe()
    floor = lit.pass_named("floor")
    assert "lit-sky" in floor.features and "irradiance_sh" in floor.shader
    assert "irradiance_none" in lit.pass_named("sphere").shader
    with pytest.raises(ValueError, match="leave out --sky analytic"):
        from wgpu_skybox import RenderSettings

        make_plan(Scene(floor=Floor(lit="sky")), RenderSettings(sky="analytic"))
