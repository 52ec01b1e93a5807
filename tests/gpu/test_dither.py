"""The tone map's dither (docs/formulas.md, section 16): triangular noise of one level
either way added to the encoded value before the 8-bit write, on the real device.

The noise n = u1 + u2 - 1 of two uniforms in (0, 1) lies in (-1, 1), so a value v
(in levels) is written as round(v + n) where the undithered frame writes round(v): with
v = round(v) + f, |f| <= 1/2, the written level is round(v) + round(f + n) and
|f + n| < 3/2, so every pixel is within one level of the undithered frame; the mean of
n is 0, so the frame's mean is the undithered one's up to the rounding's own.
"""

from __future__ import annotations

import hashlib
from dataclasses import replace

import numpy as np
import pytest

from wgpu_skybox import OffscreenRenderer
from wgpu_skybox.gpu.offscreen import render
from wgpu_skybox.model.atmosphere import sun_direction
from wgpu_skybox.model.scene import SEED_SCENE, CameraRig, Scene
from wgpu_skybox.model.scene_file import SceneFileError, load_scene, parse_scene
from wgpu_skybox.model.settings import RenderSettings
from wgpu_skybox.plan.make import make_plan

from helpers import REPO
from helpers.images import read_png
from helpers.processes import assert_clear_error, run_main

SIZE = (640, 480)
LINES = range(80, 640, 80)  # the vertical lines the runs are counted along
# The seed's bytes (the contract): `snapshot` and render(time=1.0) of the seed's scene.
SEED_SNAPSHOT_MD5 = "7180af4aede4e100fcebc341999159d7"
SEED_RENDER_MD5 = "8d11331849b24717f98d48173f30031b"


def _glow() -> Scene:
    """sunrise.toml looking into the sun's glow at a 5 degree field of view: aimed 2.8
    degrees above the sun, so the disc lies just below the frame's bottom edge (2.5
    degrees below its centre) and every row is sky."""
    scene = load_scene(REPO / "docs" / "scenes" / "sunrise.toml")
    model = scene.sky.atmosphere
    direction = sun_direction(model.sun_elevation + 2.8, model.sun_azimuth)
    eye = (0.0, 1.6, 4.6)
    target = tuple(e + 10.0 * d for e, d in zip(eye, direction))
    return replace(scene, camera=CameraRig(eye=eye, target=target, fov=5.0))


def _longest_run(column: np.ndarray) -> int:
    """The most pixels in a row of a vertical line with identical R, G and B."""
    same = (column[1:, :3] == column[:-1, :3]).all(axis=1)
    best = run = 0
    for equal in same:
        run = run + 1 if equal else 0
        best = max(best, run)
    return best + 1


@pytest.fixture(scope="module")
def glow_frames(device):
    scene = _glow()
    dithered = OffscreenRenderer(device, scene).render(1.0, SIZE)
    plain = OffscreenRenderer(device, replace(scene, dither=False)).render(1.0, SIZE)
    return dithered, plain


def test_the_sun_s_glow_shows_no_bands_when_dithered(glow_frames):
    """The issue's figure: the longest run of identical pixels along vertical lines through
    the glow is at most 8 with the dither; without it the bands are 20 rows and more
    (measured: 23 to 25 on each line, over 22 to 23 levels, against 4 to 6 dithered)."""
    dithered, plain = glow_frames
    assert not (plain[..., :3] == 255).all(axis=2).any(), "the sun's disc is in the frame"
    levels = [int(np.abs(plain[0, x, :3].astype(int) - plain[-1, x, :3]).max()) for x in LINES]
    assert min(levels) >= 15, levels  # a smooth gradient of many levels over each line
    runs = [_longest_run(dithered[:, x]) for x in LINES]
    bands = [_longest_run(plain[:, x]) for x in LINES]
    assert max(runs) <= 8, (runs, bands)
    assert min(bands) >= 20, bands


def test_every_pixel_is_within_one_level_of_the_undithered_frame(glow_frames):
    """|round(v + n) - round(v)| <= 1 for |n| < 1 (the module's bound), the noise is
    there (about a third of the values move a level) and unbiased."""
    dithered, plain = glow_frames
    difference = dithered[..., :3].astype(int) - plain[..., :3]
    assert np.abs(difference).max() == 1
    moved = float((difference != 0).mean())
    assert 0.2 < moved < 0.5, moved
    assert abs(float(difference.mean())) < 0.02
    assert (dithered[..., 3] == 255).all()


def test_the_same_frame_is_the_same_bytes_and_another_time_other_noise(device):
    """The noise is a hash of the pixel and the frame's time: two renderers give the same
    bytes; a moving scene's next frame is dithered anew; a still one keeps its noise."""
    moving = replace(_glow(), camera=replace(_glow().camera, eye=None))  # the seed's orbit
    first = OffscreenRenderer(device, moving).render(1.0, (64, 48))
    again = OffscreenRenderer(device, moving).render(1.0, (64, 48))
    assert np.array_equal(first, again)
    assert not make_plan(moving).static
    other = OffscreenRenderer(device, replace(moving, dither=False))
    later = OffscreenRenderer(device, moving).render(1.0 + 1e-6, (64, 48))
    # The same picture (the camera moved by 1e-6 s), other noise.
    plain = other.render(1.0, (64, 48)).astype(int)
    assert np.abs(later.astype(int) - plain).max() <= 1
    assert not np.array_equal(later, first)
    still = OffscreenRenderer(device, _glow())
    assert np.array_equal(still.render(0.0, (64, 48)), still.render(7.5, (64, 48)))


def test_the_seed_s_bytes_stay(device, tmp_path, capsys):
    assert hashlib.md5(render(time=1.0).tobytes()).hexdigest() == SEED_RENDER_MD5
    status, _, err = run_main(capsys, "snapshot", tmp_path / "seed.png")
    assert status == 0, err
    assert hashlib.md5((tmp_path / "seed.png").read_bytes()).hexdigest() == SEED_SNAPSHOT_MD5
    plan = make_plan(SEED_SCENE)
    assert not plan.dither and plan.output_pass is None


def test_the_option_the_scene_key_and_the_library_turn_it_off(device, tmp_path, capsys):
    """--dither off, [output] dither = false and Scene(dither=False) draw the same bytes,
    the undithered frame's; --dither on is the default's."""
    scene = _glow()
    small = replace(scene, camera=scene.camera)
    plain = OffscreenRenderer(device, replace(small, dither=False)).render(1.0, (64, 48))
    dithered = OffscreenRenderer(device, small).render(1.0, (64, 48))
    assert not np.array_equal(plain, dithered)
    text = (REPO / "docs" / "scenes" / "sunrise.toml").read_text()
    eye, target = small.camera.eye, small.camera.target
    text = text.replace("eye = [0.0, 1.4, 5.6]", f"eye = {list(eye)}")
    text = text.replace("target = [0.0, 1.6, -1.0]", f"target = {list(target)}")
    text = text.replace("fov = 60", "fov = 5.0")
    (tmp_path / "glow.toml").write_text(text)
    (tmp_path / "off.toml").write_text(text + "\n[output]\ndither = false\n")
    frames = {}
    for name, args in {
        "option off": ["--scene", tmp_path / "glow.toml", "--dither", "off"],
        "key off": ["--scene", tmp_path / "off.toml"],
        "option on": ["--scene", tmp_path / "glow.toml", "--dither", "on"],
        "key off, option on": ["--scene", tmp_path / "off.toml", "--dither", "on"],
    }.items():
        out = tmp_path / f"{name}.png"
        status, _, err = run_main(capsys, "snapshot", out, "--size", "64x48", "--time", "1", *args)
        assert status == 0, err
        frames[name] = read_png(out)
    assert np.array_equal(frames["option off"], plain[..., :3]) or np.array_equal(
        frames["option off"], plain
    )
    assert np.array_equal(frames["key off"], frames["option off"])
    assert np.array_equal(frames["option on"], frames["key off, option on"])
    assert np.array_equal(frames["option on"][..., :3], dithered[..., :3])


def test_the_plan_says_whether_it_dithers(capsys):
    status, out, _ = run_main(capsys, "plan", "--scene", REPO / "docs" / "scenes" / "noon.toml")
    assert status == 0 and "dither: triangular noise of one level either way" in out
    assert "features [aces, exposure auto" in out and "srgb out, dither, rgba16float" in out
    status, out, _ = run_main(
        capsys, "plan", "--scene", REPO / "docs" / "scenes" / "noon.toml", "--dither", "off"
    )
    assert status == 0 and "dither: none" in out
    status, out, _ = run_main(capsys, "plan")  # the seed: no tone map, nothing said
    assert status == 0 and "dither" not in out
    plan = make_plan(_glow(), RenderSettings(supersample=3))
    assert plan.output_downsample == 3 and "dither after a 3x3 box downsample" in (
        plan.output_pass.features
    )
    assert "the 3 x 3 samples averaged in float first" in plan.describe()


def test_a_supersampled_frame_is_averaged_then_dithered_once(device):
    """Under --supersample K the tone map averages the K x K encoded values in float and
    dithers the average: no bands again (a box downsample of dithered bytes would average
    the noise away and round the mean once more), within 2 levels of the undithered
    supersampled frame (that one rounds each sample, then the mean: 1/2 + 3/2)."""
    scene = _glow()
    settings = RenderSettings(supersample=2)
    renderer = OffscreenRenderer(device, scene, settings)
    assert renderer.plan.output_downsample == 2
    dithered = renderer.render(1.0, SIZE)
    assert dithered.shape == (480, 640, 4)
    plain = OffscreenRenderer(device, replace(scene, dither=False), settings).render(1.0, SIZE)
    assert max(_longest_run(dithered[:, x]) for x in LINES) <= 8
    assert min(_longest_run(plain[:, x]) for x in LINES) >= 15
    difference = dithered[..., :3].astype(int) - plain[..., :3]
    assert np.abs(difference).max() <= 2
    assert abs(float(difference.mean())) < 0.05


@pytest.mark.parametrize(
    "value,words",
    [("yes", "true or false"), ("1", "true or false")],
)
def test_a_bad_dither_key_is_named(value, words):
    with pytest.raises(SceneFileError, match=f"\\[output\\] dither: expected {words}"):
        parse_scene(f'[output]\ndither = "{value}"\n')
    with pytest.raises(SceneFileError, match="expected one of color, dither"):
        parse_scene("[output]\ndithering = true\n")


def test_the_library_refuses_a_dither_that_is_not_a_bool():
    with pytest.raises(TypeError, match="dither must be True, False or None"):
        Scene(dither="off")
    with pytest.raises(ValueError, match="the dither is the tone map's"):
        make_plan(Scene(dither=True))  # the seed's colours: no tone map to dither in
    assert make_plan(Scene(dither=True, color="srgb")).dither


@pytest.mark.parametrize(
    "args,words",
    [
        (["--dither", "maybe"], "invalid choice: 'maybe'"),
        (["--dither", "on"], "the dither is the tone map's"),
        (["--color", "seed", "--dither", "on"], "--color srgb"),
    ],
)
def test_bad_dither_options_are_exit_2(capsys, tmp_path, args, words):
    out = tmp_path / "out.png"
    status, _, err = run_main(capsys, "snapshot", out, *args)
    assert_clear_error(status, err, words)
    assert not out.exists()


def _float_frame(device, scene, size=(64, 48)) -> np.ndarray:
    """The frame drawn into an rgba16float target, read back as float32."""
    import wgpu

    from wgpu_skybox.gpu.renderer import SceneRenderer

    renderer = SceneRenderer(device, "rgba16float", scene)
    texture = device.create_texture(
        size=(*size, 1),
        format="rgba16float",
        usage=wgpu.TextureUsage.RENDER_ATTACHMENT | wgpu.TextureUsage.COPY_SRC,
    )
    renderer.resize(*size)
    renderer.update(scene.camera.at(1.0), 1.0)
    renderer.render(texture.create_view())
    data = device.queue.read_texture(
        {"texture": texture},
        {"bytes_per_row": size[0] * 8, "rows_per_image": size[1]},
        (*size, 1),
    )
    return np.frombuffer(data, np.float16).reshape(size[1], size[0], 4).astype(np.float32)


def test_no_dither_on_a_float_target(device):
    """A float target rounds nothing: the executor drops the dither there, and the frame
    is the undithered one's values exactly."""
    scene = _glow()
    assert make_plan(scene).output_pass.state.constant("dither") == 1
    dithered = _float_frame(device, scene)
    plain = _float_frame(device, replace(scene, dither=False))
    assert np.array_equal(dithered, plain)
    # Not 8-bit levels: the values fall between them.
    assert float(np.abs(plain[..., :3] * 255 - np.round(plain[..., :3] * 255)).max()) > 0.1
