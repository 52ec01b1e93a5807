"""HDR skies: Radiance and OpenEXR images read exactly, kept in a float cube, and the
frame exposed and tone mapped; an 8-bit sky builds no tone-mapping stage at all."""

from __future__ import annotations

import numpy as np
import pytest

from wgpu_skybox import Camera, Scene, Sky, make_plan, render
from wgpu_skybox.skies.hdr_image import HDRImageError, read_radiance
from wgpu_skybox.skies.images import FACE_NAMES, SkyImageError

from helpers import colour_reference
from helpers.processes import run_cli

# In `make test-quick` (the representative subset), as well as in `make test`.
pytestmark = pytest.mark.quick


def rgbe(image: np.ndarray) -> np.ndarray:
    """Float colours as Radiance RGBE bytes (Ward's encoding, written independently)."""
    m = image.max(axis=-1)
    exponent = np.where(m > 1e-32, np.floor(np.log2(np.maximum(m, 1e-32))) + 1, 0)
    scale = np.where(m > 1e-32, 256.0 / np.exp2(exponent), 0.0)
    out = np.zeros((*image.shape[:2], 4), np.uint8)
    out[..., :3] = np.clip(image * scale[..., None], 0, 255).astype(np.uint8)
    out[..., 3] = np.where(m > 1e-32, exponent + 128, 0).astype(np.uint8)
    return out


def _runs(values: np.ndarray) -> bytes:
    """One channel of a scanline, run-length encoded as Radiance does."""
    out, i, n = bytearray(), 0, len(values)
    while i < n:
        run = 1
        while i + run < n and run < 127 and values[i + run] == values[i]:
            run += 1
        if run >= 3:
            out += bytes((128 + run, values[i]))
            i += run
            continue
        start = i
        while (
            i < n
            and i - start < 128
            and not (i + 2 < n and values[i] == values[i + 1] == values[i + 2])
        ):
            i += 1
        out += bytes((i - start,)) + bytes(values[start:i])
    return bytes(out)


def write_hdr(path, image: np.ndarray, rle: bool = True) -> None:
    height, width = image.shape[:2]
    body = bytearray()
    for row in rgbe(image):
        if rle:
            body += bytes((2, 2, width >> 8, width & 255))
            for channel in range(4):
                body += _runs(row[:, channel])
        else:
            body += row.tobytes()
    header = b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n" + f"-Y {height} +X {width}\n".encode()
    path.write_bytes(header + bytes(body))


def gradient(width=64, height=32) -> np.ndarray:
    y, x = np.mgrid[0:height, 0:width]
    return np.stack([0.05 + x / width * 6.0, 0.5 + y / height, np.full(x.shape, 0.02)], -1)


@pytest.mark.parametrize("rle", [True, False], ids=["run-length", "flat"])
def test_radiance_files_read_back_within_rgbe_precision(tmp_path, rle):
    image = gradient()
    write_hdr(tmp_path / "sky.hdr", image, rle)
    back = read_radiance((tmp_path / "sky.hdr").read_bytes())
    assert back.shape == image.shape and back.dtype == np.float32
    # RGBE keeps 8 bits of mantissa against the largest channel.
    assert np.all(np.abs(back - image) <= image.max(axis=-1, keepdims=True) / 128)


def test_damaged_radiance_files_are_refused(tmp_path):
    image = gradient()
    write_hdr(tmp_path / "sky.hdr", image)
    data = (tmp_path / "sky.hdr").read_bytes()
    for damaged, words in (
        (b"P6\n" + data, "not a Radiance file"),
        (data.replace(b"\n\n", b"\n", 1)[:200], "header does not end"),
        (data.replace(b"-Y 32 +X 64", b"+Y 32 +X 64"), "usual orientation"),
        (data[: len(data) // 2], "scanline|too short"),
        (data.replace(b"FORMAT=32-bit_rle_rgbe", b"FORMAT=32-bit_rle_xyze"), "unsupported format"),
        (data.replace(b"-Y 32 +X 64", b"-Y 9000 +X 9000"), "too short for 9000x9000"),
        (data.replace(b"-Y 32 +X 64", b"-Y 60000 +X 60000"), "more pixels than a sky needs"),
    ):
        with pytest.raises(HDRImageError, match=words):
            read_radiance(damaged)


def test_an_exr_and_an_hdr_of_the_same_sky_give_the_same_frame(device, tmp_path):
    import OpenEXR

    write_hdr(tmp_path / "sky.hdr", gradient(256, 128))
    # The EXR holds exactly the colours the .hdr decodes to: the same sky, two formats.
    panorama = read_radiance((tmp_path / "sky.hdr").read_bytes())
    header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
    with OpenEXR.File(header, {"RGB": panorama}) as file:
        file.write(str(tmp_path / "sky.exr"))
    camera = Camera(eye=(0, 1, 0), target=(1, 1.2, 0.5), fov=80)
    empty = {"spheres": (), "floor": None}
    frames = [
        render(camera=camera, size=(64, 48), scene=Scene(sky=Sky(image=str(p)), **empty))
        for p in (tmp_path / "sky.hdr", tmp_path / "sky.exr")
    ]
    assert np.abs(frames[0].astype(int) - frames[1].astype(int)).max() == 0


def _uniform_hdr_faces(folder, value):
    folder.mkdir()
    for name in FACE_NAMES:
        write_hdr(folder / f"{name}.hdr", np.full((16, 16, 3), value))
    return folder


@pytest.mark.parametrize(
    "tone_map, exposure",
    [
        ("aces", 1.0),
        ("aces", 0.25),
        ("reinhard", 2.0),
        ("agx", 1.0),
        ("neutral", 0.5),
        ("linear", 0.3),
        ("none", 4.0),
    ],
)
@pytest.mark.parametrize("color", ["srgb", "seed"])
def test_the_frame_is_exposed_tone_mapped_and_encoded(device, tmp_path, tone_map, exposure, color):
    """Each operator as three.js writes it (tests/helpers/colour_reference.py), then sRGB-encoded
    (the default), or written linear under [output] color = "seed"."""
    value = np.array([3.0, 1.5, 0.25])  # brighter than white: only a tone map shows it
    faces = _uniform_hdr_faces(tmp_path / "sky", value)
    sky = Sky(faces=faces, exposure=exposure, tone_map=tone_map)
    image = render(
        camera=Camera(eye=(0, 0, 0), target=(1, 0.2, 0.3)),
        size=(32, 24),
        # Undithered: the frame is held to the formula (test_dither.py holds the dither).
        scene=Scene(sky=sky, spheres=(), floor=None, color=color, dither=False),
    )
    stored = read_radiance((faces / "px.hdr").read_bytes())[0, 0]  # RGBE's own rounding
    mapped = colour_reference.tone_map(tone_map, stored.astype(np.float16), exposure)
    expected = 255.0 * (colour_reference.srgb_encode(mapped) if color == "srgb" else mapped)
    assert np.abs(image[..., :3] - expected).max() <= 1.0


def test_only_an_hdr_sky_builds_a_tone_map(tmp_path, cli):
    faces = _uniform_hdr_faces(tmp_path / "sky", np.array([2.0, 2.0, 2.0]))
    hdr = make_plan(Scene(sky=Sky(faces=faces)))
    assert hdr.cubemap.format == "rgba16float" and hdr.tone_map == ("aces", 1.0)
    assert hdr.passes[-1].name == "tone map" and hdr.scene_format == "rgba16float"
    ldr = make_plan(Scene())
    assert ldr.tone_map is None and ldr.scene_format is None
    assert "tone map" not in [p.name for p in ldr.passes]
    text = cli("plan", "--sky-image", faces).stdout
    assert "pass tone map: pipeline 'tone map (aces, srgb out)'" in text
    assert "rgba16float" in text
    assert hdr.memory_bytes()["frame"] > ldr.memory_bytes()["frame"]  # the float frame


def test_exposure_and_tone_map_belong_to_hdr_skies(tmp_path):
    with pytest.raises(ValueError, match="apply to HDR skies"):
        Sky(exposure=2.0)
    with pytest.raises(ValueError, match="apply to HDR skies"):
        Sky(tone_map="aces")
    faces = _uniform_hdr_faces(tmp_path / "sky", np.array([1.0, 1.0, 1.0]))
    with pytest.raises(ValueError, match="tone_map must be one of aces, reinhard, agx"):
        Sky(faces=faces, tone_map="filmic")
    (faces / "nz.hdr").unlink()
    from PIL import Image

    Image.new("RGB", (16, 16)).save(faces / "nz.png")
    with pytest.raises(SkyImageError, match="all HDR"):
        Sky(faces=faces)  # five .hdr faces and one .png


def test_a_broken_hdr_sky_is_exit_2(tmp_path, cli):
    (tmp_path / "sky.hdr").write_bytes(b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 8 +X 16\n\x02")
    result = cli("snapshot", tmp_path / "out.png", "--sky-image", tmp_path / "sky.hdr")
    assert result.returncode == 2 and "sky.hdr: the file is too short" in result.stderr
    assert not (tmp_path / "out.png").exists()


@pytest.mark.window
def test_an_hdr_sky_in_the_window_is_its_snapshot(device, display, tmp_path, cli):
    from helpers.images import read_png

    write_hdr(tmp_path / "sky.hdr", gradient(256, 128))
    shot, snap = tmp_path / "window.png", tmp_path / "snapshot.png"
    options = ["--sky-image", tmp_path / "sky.hdr", "--size", "160x120"]
    result = run_cli(
        "window", "--max-frames", "3", "--screenshot", shot, *options, env={"DISPLAY": display}
    )
    assert result.returncode == 0, result.stderr
    assert cli("snapshot", snap, "--frame", "2", *options).returncode == 0
    assert np.abs(read_png(shot).astype(int) - read_png(snap).astype(int)).max() <= 2
