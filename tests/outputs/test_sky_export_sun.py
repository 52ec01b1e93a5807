"""export-sky keeps a physical sky's sun apart: the images hold the sky without its disc,
and the sun (direction, size, irradiance as the GPU's build wrote it, the disc's centre
radiance and limb law) is recorded in the OpenEXR header and in a JSON record beside the
images; ``--with-sun`` bakes the disc in, and its energy is the recorded irradiance."""

from __future__ import annotations

import json
import math
import re

import numpy as np
import pytest

from wgpu_skybox import Atmosphere, Floor, Scene, Sky
from wgpu_skybox.skies.cube_faces import cube_directions
from wgpu_skybox.skies.images import FACE_NAMES, faces_to_layers, panorama_directions, read_image

from helpers import REPO

pytest.importorskip("OpenEXR", reason="the [hdr] extra (pip install OpenEXR)")
pytestmark = pytest.mark.quick

ELEVATION, AZIMUTH = 20.0, 30.0
SUN = ("--sky-model", "atmosphere", "--sun-elevation", ELEVATION, "--sun-azimuth", AZIMUTH)
ALPHA = np.array([0.397, 0.503, 0.652])  # shaders/sun.wgsl's limb law, per channel


def _texel_solid_angles(size: int) -> np.ndarray:
    """Each texel's solid angle (N, N), the same on every face: the closed form of a
    face rectangle's."""
    c = np.linspace(-1, 1, size + 1)

    def corner(x, y):
        return np.arctan2(x * y, np.sqrt(x * x + y * y + 1))

    x0, x1, y0, y1 = c[None, :-1], c[None, 1:], c[:-1, None], c[1:, None]
    return corner(x1, y1) - corner(x0, y1) - corner(x1, y0) + corner(x0, y0)


def _gpu_sun_light(device, model: Atmosphere):
    """The sun the renderer's own build leaves in the sky's light buffer (entries 9 and
    10 of shaders/sky_light.wgsl): its direction and its irradiance through the air."""
    from wgpu_skybox import OffscreenRenderer

    scene = Scene(sky=Sky(atmosphere=model, face_size=64), floor=Floor(lit="sky"))
    renderer = OffscreenRenderer(device, scene=scene).scene_renderer
    data = device.queue.read_buffer(renderer.resources.irradiance_buffer)
    values = np.frombuffer(data, np.float32).reshape(11, 4).astype(np.float64)
    return values[9, :3], values[10, :3]


def _faces(folder) -> np.ndarray:
    return faces_to_layers([read_image(str(folder / f"{n}.exr")) for n in FACE_NAMES])


def _one_error_line(result) -> None:
    assert result.returncode == 2, result.stderr
    assert result.stderr.count("\n") == 1 and "error:" in result.stderr, result.stderr
    assert "Traceback" not in result.stderr


def test_the_limb_law_recorded_is_the_shader_s():
    from wgpu_skybox.model.atmosphere import SUN_LIMB_ALPHA

    source = (REPO / "shaders" / "sun.wgsl").read_text()
    found = re.search(r"const LIMB_ALPHA: vec3f = vec3f\(([^)]*)\);", source)
    assert found is not None
    assert tuple(float(v) for v in found.group(1).split(",")) == SUN_LIMB_ALPHA


def test_an_exported_physical_sky_has_no_disc_and_records_the_gpu_s_sun(device, tmp_path, cli):
    """By default (sun_disc "drawn") the cross holds the sky alone: its brightest texel is
    far below the disc's radiance. The record beside it and the EXR header hold the sun
    the GPU's build wrote (read back here from the renderer's own sky light buffer): the
    model's direction, its angular radius, its irradiance through the air, and the centre
    radiance E / Omega (alpha + 2) / 2 of the power law."""
    from wgpu_skybox.skies.hdr_image import read_exr_attributes

    out = tmp_path / "sky.exr"
    result = cli("export-sky", out, "--layout", "cross", "--size", "64", *SUN)
    assert result.returncode == 0, result.stderr
    record_path = tmp_path / "sky.exr.sun.json"
    assert "sky.exr.sun.json" in result.stdout
    record = json.loads(record_path.read_text())
    model = Atmosphere(sun_elevation=ELEVATION, sun_azimuth=AZIMUTH)
    direction, light = _gpu_sun_light(device, model)
    assert np.array_equal(record["irradiance"], light)  # float32 values, kept exactly
    assert 0 < light[2] < light[1] < light[0] < 1  # dimmed and reddened by the air
    assert np.allclose(record["direction"], model.sun, atol=1e-6)
    assert np.array_equal(record["direction"], direction)
    assert record["elevation_degrees"] == pytest.approx(ELEVATION, abs=1e-4)
    assert record["azimuth_degrees"] == pytest.approx(AZIMUTH, abs=1e-4)
    radius = model.sun_angular_radius
    assert record["angular_radius"] == radius
    assert record["angular_radius_degrees"] == pytest.approx(math.degrees(radius))
    omega = 2 * math.pi * (1 - math.cos(radius))
    assert record["solid_angle"] == pytest.approx(omega, rel=1e-9)
    centre = light / omega * (ALPHA + 2) / 2
    assert np.allclose(record["centre_radiance"], centre, rtol=1e-6)
    assert record["limb_darkening"]["law"] == "power"
    assert record["limb_darkening"]["alpha"] == list(ALPHA)
    assert record["in_pixels"] is False and record["images"] == ["sky.exr"]

    cross = read_image(str(out))
    assert cross.max() < 1e-3 * centre.min(), (cross.max(), centre)  # 0.16 against 9000

    header = read_exr_attributes(out)
    assert np.allclose(header["sunDirection"], record["direction"], atol=1e-7)
    assert np.allclose(header["sunIrradiance"], light, rtol=1e-7)
    assert np.allclose(header["sunCentreRadiance"], centre, rtol=1e-6)
    assert np.allclose(header["sunLimbAlpha"], ALPHA, rtol=1e-6)
    assert header["sunAngularRadius"] == pytest.approx(radius, rel=1e-7)
    assert header["sunAngularRadiusDegrees"] == pytest.approx(math.degrees(radius), rel=1e-7)
    assert header["sunElevation"] == pytest.approx(ELEVATION, abs=1e-4)
    assert header["sunAzimuth"] == pytest.approx(AZIMUTH, abs=1e-4)
    assert header["sunSolidAngle"] == pytest.approx(omega, rel=1e-6)
    assert header["sunLimbLaw"].startswith("power: I(mu) / I(1) = mu ** alpha")
    assert header["sunInPixels"] == 0


def test_with_sun_bakes_the_disc_whose_energy_is_the_recorded_irradiance(tmp_path, cli):
    """--with-sun: the faces hold the disc (the same bytes as --sun-disc baked), where the
    record's direction points, and its energy, the sum over texels of (radiance with it -
    radiance without it) x the texel's solid angle, is the recorded irradiance within 2 %
    (0.03-0.18 % measured); one record for the set, saying the disc is in the pixels."""
    size = 64
    runs = {"without": (), "with": ("--with-sun",), "baked": ("--sun-disc", "baked")}
    for name, extra in runs.items():
        folder = tmp_path / name
        result = cli("export-sky", folder, "--layout", "faces", "--size", size, *SUN, *extra)
        assert result.returncode == 0, result.stderr
        assert sorted(p.name for p in folder.iterdir()) == sorted(
            [f"{n}.exr" for n in FACE_NAMES] + ["sun.json"]
        )
    record = json.loads((tmp_path / "with" / "sun.json").read_text())
    assert record["in_pixels"] is True and "uniform" in record["pixels_disc"]
    assert record["images"] == [f"{n}.exr" for n in FACE_NAMES]
    assert json.loads((tmp_path / "baked" / "sun.json").read_text()) == record
    for n in FACE_NAMES:
        assert (tmp_path / "with" / f"{n}.exr").read_bytes() == (
            tmp_path / "baked" / f"{n}.exr"
        ).read_bytes()
    without = json.loads((tmp_path / "without" / "sun.json").read_text())
    assert without["irradiance"] == record["irradiance"] and without["in_pixels"] is False

    sky = _faces(tmp_path / "without").astype(np.float64)
    lit = _faces(tmp_path / "with").astype(np.float64)
    solid = _texel_solid_angles(size)[None, :, :, None]
    energy = ((lit - sky) * solid).sum(axis=(0, 1, 2))
    assert np.allclose(energy, record["irradiance"], rtol=0.02), (energy, record["irradiance"])
    brightest = np.unravel_index(lit[..., 1].argmax(), lit.shape[:3])
    towards = cube_directions(size)[brightest]
    assert towards @ np.array(record["direction"]) > math.cos(2 * math.sqrt(2) * 2 / size)


def test_a_panorama_with_sun_has_its_disc_where_the_record_says(tmp_path, cli):
    """The record's direction is in the images' own frame: in a panorama (column
    atan2(z, x) / 2 pi + 1/2, row 1/2 - asin(y) / pi) the baked disc's brightest pixel
    is within a pixel or two of it, and the header says the disc is in the pixels."""
    from wgpu_skybox.skies.hdr_image import read_exr_attributes

    out = tmp_path / "pano.exr"
    result = cli("export-sky", out, "--layout", "equirect", "--size", "32", *SUN, "--with-sun")
    assert result.returncode == 0, result.stderr
    record = json.loads((tmp_path / "pano.exr.sun.json").read_text())
    image = read_image(str(out))
    row, column = np.unravel_index(image[..., 1].argmax(), image.shape[:2])
    d = panorama_directions(image.shape[1], image.shape[0])[row, column]
    assert d @ np.array(record["direction"]) > math.cos(2.5 * math.pi / image.shape[0])
    assert read_exr_attributes(out)["sunInPixels"] == 1 and record["in_pixels"] is True


@pytest.mark.parametrize(
    "args, named",
    [
        ((*SUN, "--with-sun", "--sun-disc", "drawn"), "give one of them"),
        (("--with-sun",), "the procedural sky's disc is always in its pixels"),
        (("--sky-model", "atmosphere", "--with-sun", "--scene", "AIR"), 'leave out "sun_disc"'),
    ],
    ids=["conflict", "procedural", "no disc"],
)
def test_bad_with_sun_combinations_are_exit_2_with_one_line(tmp_path, cli, args, named):
    scene = tmp_path / "air.toml"
    scene.write_text('[sky]\nmodel = "atmosphere"\neffects = ["rayleigh", "mie"]\n')
    args = [scene if a == "AIR" else a for a in args]
    out = tmp_path / ("sky.png" if "--sky-model" not in args else "sky.exr")
    result = cli("export-sky", out, "--layout", "cross", "--size", "16", *args)
    _one_error_line(result)
    assert named in result.stderr and "--with-sun" in result.stderr, result.stderr
    assert list(tmp_path.iterdir()) == [scene]  # nothing written


def test_an_image_sky_gets_no_sun_record_and_with_sun_is_refused(tmp_path, cli):
    """An image sky's sun is in its pixels: no record, no sun attributes in the header;
    --with-sun on it is an error. A record of ours left beside the name it replaces is
    removed with the file it described; a file of the user's by that name is kept."""
    from wgpu_skybox.skies.hdr_image import encode_exr, read_exr_attributes

    d = panorama_directions(64, 32)
    source = tmp_path / "source.exr"
    source.write_bytes(encode_exr((0.5 + 0.4 * d).astype(np.float32), half=False))
    out = tmp_path / "out.exr"
    refused = cli("export-sky", out, "--layout", "cross", "--sky-image", source, "--with-sun")
    _one_error_line(refused)
    assert "an image sky's sun is in its pixels" in refused.stderr
    assert not out.exists()

    first = cli("export-sky", out, "--layout", "cross", "--size", "16", *SUN)
    assert first.returncode == 0, first.stderr
    record = tmp_path / "out.exr.sun.json"
    assert record.exists()
    again = cli("export-sky", out, "--layout", "cross", "--sky-image", source)
    assert again.returncode == 0, again.stderr
    assert not record.exists()  # it described the physical sky now replaced
    assert not any(k.startswith("sun") for k in read_exr_attributes(out))
    record.write_text('{"mine": true}')
    assert cli("export-sky", out, "--layout", "cross", "--sky-image", source).returncode == 0
    assert record.read_text() == '{"mine": true}'

    procedural = cli("export-sky", tmp_path / "seed.png", "--layout", "cross", "--size", "16")
    assert procedural.returncode == 0, procedural.stderr
    assert not (tmp_path / "seed.png.sun.json").exists()


def test_the_library_takes_with_sun_and_refuses_bad_values(tmp_path, device):
    from wgpu_skybox.outputs.sky_export import export_sky

    scene = Scene(sky=Sky(atmosphere=Atmosphere(sun_elevation=30.0), face_size=16))
    with pytest.raises(TypeError, match="with_sun"):
        export_sky(tmp_path / "a.exr", "cross", scene, "seed", device, with_sun=1)
    with pytest.raises(ValueError, match="--with-sun"):
        export_sky(tmp_path / "a.png", "cross", Scene(), "seed", device, with_sun=True)
    written = export_sky(tmp_path / "a.exr", "cross", scene, "seed", device, with_sun=True)
    assert written == [tmp_path / "a.exr", tmp_path / "a.exr.sun.json"]
    assert json.loads(written[1].read_text())["in_pixels"] is True
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.exr", "a.exr.sun.json"]


def test_an_image_and_its_record_are_written_together_or_not_at_all(tmp_path):
    """A failure while the second file is written (a full disk) leaves both files as
    they were, and no temporary behind."""
    from wgpu_skybox.runtime.atomic_file import write_atomically_together

    image, record = tmp_path / "sky.exr", tmp_path / "sky.exr.sun.json"
    image.write_bytes(b"old image")
    record.write_bytes(b"old record")

    def full(file):
        file.write(b"half")
        raise OSError(28, "No space left on device")

    with pytest.raises(OSError, match="No space left") as caught:
        write_atomically_together([(image, lambda f: f.write(b"new image")), (record, full)])
    assert caught.value.filename == str(record)
    assert image.read_bytes() == b"old image" and record.read_bytes() == b"old record"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["sky.exr", "sky.exr.sun.json"]
    write_atomically_together(
        [(image, lambda f: f.write(b"new image")), (record, lambda f: f.write(b"new record"))]
    )
    assert image.read_bytes() == b"new image" and record.read_bytes() == b"new record"


def test_a_record_that_cannot_be_written_is_refused_before_any_work(tmp_path, cli):
    """The record's name taken by a folder: exit 2 before the sky is made, the image the
    user had kept."""
    out = tmp_path / "sky.exr"
    out.write_bytes(b"the user's")
    (tmp_path / "sky.exr.sun.json").mkdir()
    result = cli("export-sky", out, "--layout", "cross", "--size", "16", *SUN)
    _one_error_line(result)
    assert "sky.exr.sun.json" in result.stderr
    assert out.read_bytes() == b"the user's"
