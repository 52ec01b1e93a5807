"""Exact reference modes and quality knobs: properties, not timings."""

import json
from dataclasses import replace

import numpy as np
import pytest

from wgpu_skybox import OffscreenRenderer, bake_faces, sky
from wgpu_skybox.bench.accuracy import GROUND_TRUTH, STUDY_TIME, ground_truth, image_error
from wgpu_skybox.checks.sky_eval import evaluate_sky
from wgpu_skybox.gpu.cube_texture import read_cube
from wgpu_skybox.gpu.sky_cube import baked_on_gpu
from wgpu_skybox.model.scene import SEED_SCENE
from wgpu_skybox.model.settings import SEED_SETTINGS, RenderSettings
from wgpu_skybox.skies.procedural import SUN_DIRECTION, SUN_DISC_COS

from helpers import raytrace as rt
from helpers import reference as ref
from helpers.images import assert_levels, away_from_edges, read_png
from helpers.processes import run_cli


def test_the_wgsl_sky_equals_the_numpy_sky_at_10000_directions(device):
    rng = np.random.default_rng(10)
    d = rng.normal(size=(8000, 3))
    near_sun = SUN_DIRECTION + 0.15 * rng.normal(size=(2000, 3))  # the glow's steep part
    d = np.concatenate([d, near_sun])
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    # float32 may round a direction across the disc's edge; those few are a step,
    # not an error of the formula, and are left out.
    d = d[np.abs(d @ SUN_DIRECTION - SUN_DISC_COS) > 1e-6]
    assert len(d) > 9900
    gpu = evaluate_sky(device, d.astype(np.float32), SUN_DIRECTION)
    np.testing.assert_allclose(gpu, sky(d), atol=1e-5, rtol=0)


def test_the_wgsl_sky_follows_a_moved_sun(device):
    sun = np.array([0.0, -0.6, 0.8])
    d = np.array([sun, [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]])
    np.testing.assert_allclose(evaluate_sky(device, d, sun), sky(d, sun=sun), atol=1e-5)


@pytest.mark.parametrize("fmt", ["rgba8unorm", "rgba16float", "rgba32float"])
@pytest.mark.parametrize("mode", ["truncate", "round"])
@pytest.mark.parametrize("n", [1, 7, 256])
def test_cpu_and_gpu_bakes_agree_within_one_level(device, fmt, mode, n):
    texture = baked_on_gpu(device, n, SUN_DIRECTION, fmt, mode)
    gpu = read_cube(device, texture).astype(np.float64)
    cpu = bake_faces(n, SUN_DIRECTION, mode, fmt).astype(np.float64)
    scale = 1.0 if fmt == "rgba8unorm" else 255.0
    assert np.abs(gpu - cpu).max() * scale <= 1.0


def test_float_formats_keep_more_of_the_sky_than_bytes():
    from wgpu_skybox.skies.cube_faces import cube_directions

    n = 32
    truth = sky(cube_directions(n))
    errors = {}
    for fmt in ("rgba8unorm", "rgba16float", "rgba32float"):
        texels = bake_faces(n, texel_format=fmt)[..., :3].astype(np.float64)
        if fmt == "rgba8unorm":
            texels /= 255.0
        errors[fmt] = np.abs(texels - truth).max()
    assert errors["rgba8unorm"] <= 1 / 255 + 1e-6
    # Truncation loses under one half-precision ulp, 2^-11 just below 1.0.
    assert errors["rgba16float"] <= 2**-11 + 4e-6
    assert errors["rgba32float"] <= 4e-6  # the float32 evaluation itself


def test_the_ground_truth_agrees_with_an_independent_ray_tracer(device):
    size = (64, 48)
    truth = ground_truth(device, size)
    camera = SEED_SCENE.camera.at(STUDY_TIME)
    traced, _ = rt.trace(
        camera.eye, camera.target, camera.fov, *size, ref.material(STUDY_TIME), samples=8
    )
    diff = np.abs(truth[..., :3] - 255.0 * traced)
    assert diff.mean() <= 0.5, diff.mean()


@pytest.mark.parametrize(
    "settings",
    [
        RenderSettings(sky="analytic", sphere="analytic"),
        RenderSettings(sky="analytic", sphere="analytic", msaa=4),
    ],
    ids=["1 sample", "msaa 4"],
)
def test_the_analytic_modes_are_within_one_level_of_the_ground_truth(device, settings):
    # At the study's size; what remains is aliasing, which shrinks as pixels do.
    size = (320, 240)
    truth = ground_truth(device, size)
    image = OffscreenRenderer(device, settings=settings).render(STUDY_TIME, size)
    assert image_error(image, truth)["mean"] <= 1.0


def test_the_analytic_sphere_writes_its_depth_so_the_floor_meets_it(device):
    # Low camera: the floor passes in front of the lower half of the sphere.
    from wgpu_skybox import Camera

    camera = Camera(eye=(3.0, 0.4, 2.0), target=(0.0, 0.8, 0.0))
    size = (120, 90)
    analytic = OffscreenRenderer(device, settings=RenderSettings(sphere="analytic"))
    image = analytic.render(0.0, size, camera, "gold")
    expected, kind = rt.trace(camera.eye, camera.target, 70.0, *size, ref.MATERIALS["gold"])
    assert (kind == rt.SPHERE).sum() > 500
    sphere = kind == rt.SPHERE
    inner = away_from_edges(rt.seed_labels(camera.eye, camera.target, camera.fov, *size))
    assert_levels(image, expected, sphere & inner, name="analytic-sphere")
    # Floor pixels right below the sphere are floor, not sphere, and vice versa.
    floor = (kind == rt.FLOOR) & inner
    assert_levels(image, expected, floor, name="analytic-sphere-floor")


def _study_errors(device, rows):
    size = (160, 120)
    truth = ground_truth(device, size)
    errors = []
    for scene, settings in rows:
        image = OffscreenRenderer(device, scene=scene, settings=settings).render(STUDY_TIME, size)
        errors.append(image_error(image, truth)["mean"])
    return errors


def test_the_error_does_not_rise_as_the_face_size_grows(device):
    sizes = (8, 32, 128, 512)
    errors = _study_errors(
        device, [(SEED_SCENE.with_sky(face_size=n), SEED_SETTINGS) for n in sizes]
    )
    assert all(b <= a + 1e-3 for a, b in zip(errors, errors[1:])), errors
    assert errors[0] > errors[-1] + 0.05  # and it does fall


def test_the_error_does_not_rise_as_the_tessellation_grows(device):
    grids = ((4, 6), (12, 16), (48, 64), (128, 192))
    mesh = RenderSettings(sphere="mesh")
    rows = [(SEED_SCENE, replace(mesh, sphere_bands=b, sphere_segments=s)) for b, s in grids]
    errors = _study_errors(device, rows)
    assert all(b <= a + 1e-3 for a, b in zip(errors, errors[1:])), errors
    assert errors[0] > errors[-1] + 0.05


def test_supersampling_and_msaa_reduce_the_error(device):
    rows = [
        (SEED_SCENE, SEED_SETTINGS),
        (SEED_SCENE, RenderSettings(msaa=4)),
        (SEED_SCENE, RenderSettings(supersample=4)),
    ]
    plain, msaa, supersampled = _study_errors(device, rows)
    assert msaa < plain and supersampled < msaa


def test_the_quick_study_writes_json_and_a_plot(device, tmp_path):
    out, plot = tmp_path / "study.json", tmp_path / "study.png"
    result = run_cli(
        "bench",
        "accuracy",
        "--quick",
        "--size",
        "96x72",
        "--json",
        out,
        "--plot",
        plot,
        timeout=600,
    )
    assert result.returncode == 0, result.stderr
    rows = json.loads(out.read_text())["rows"]
    keys = {
        "knob",
        "value",
        "default",
        "bake_ms",
        "frame_ms",
        "memory_bytes",
        "mean",
        "p99",
        "max",
        "psnr",
    }
    assert all(keys <= set(r) for r in rows)
    knobs = {r["knob"] for r in rows}
    from wgpu_skybox.bench.accuracy import FRAME_GROUPS, OWN_REFERENCE_ROWS
    from wgpu_skybox.bench.close_up import CLOSE_UP_ROWS
    from wgpu_skybox.model.settings import knobs as declared
    from wgpu_skybox.model.settings import study_row, study_values

    # A row series a knob of the frame's groups with study values (settings.knob), the
    # prefilter's, those of what is not one knob, and the close-up rows (each scene's
    # 4x self).
    swept = [k.name for k in declared(FRAME_GROUPS) if study_values(k.name, quick=True)]
    made = {study_row(name) for name in (*swept, "prefilter_samples")}
    assert knobs == made | {"face_size", "quality", "irradiance", "sun_disc", *CLOSE_UP_ROWS}
    # The physical sky's sun: drawn per pixel, nearer its own 4 x 4 render than baked.
    drawn, baked = (
        [r for r in rows if r["knob"] == "sun_disc" and r["value"] == v] for v in ("drawn", "baked")
    )
    assert drawn[0]["mean"] < baked[0]["mean"] and drawn[0]["default"]
    assert {"format", "prefilter", "edges", "msaa_shading"} <= knobs
    (fine,) = [r for r in rows if r["knob"] == "quality" and r["value"] == "fine"]
    (seed,) = [r for r in rows if r["knob"] == "quality" and r["value"] == "seed"]
    assert fine["mean"] < seed["mean"] and fine["max"] < seed["max"]
    from wgpu_skybox.bench.accuracy import Row, pareto_frontier

    same_truth = [r for r in rows if r["knob"] not in OWN_REFERENCE_ROWS]
    frontier = pareto_frontier([Row(**r) for r in same_truth])
    costs, errors = [r.frame_ms for r in frontier], [r.mean for r in frontier]
    assert costs == sorted(costs) and errors == sorted(errors, reverse=True)
    assert frontier[0].frame_ms == min(r["frame_ms"] for r in same_truth)
    assert frontier[-1].mean == min(r["mean"] for r in same_truth)
    prefilter = [r for r in rows if r["knob"] == "prefilter"]  # error falls with samples
    assert [r["mean"] for r in prefilter] == sorted((r["mean"] for r in prefilter), reverse=True)
    assert len([r for r in rows if r["knob"] == "face_size"]) >= 4
    # Up close (each against its own 4x self): the footprint and the fine preset are
    # nearer it than the seed's lookups, and the prefilter's error falls with samples.
    close = {(r["knob"], r["value"]): r["mean"] for r in rows if r["knob"] in CLOSE_UP_ROWS}
    assert close["reflections", "footprint"] < close["reflections", "sharp"]
    assert close["quality (mirrors)", "fine"] < close["quality (mirrors)", "seed"]
    bright = [r["mean"] for r in rows if r["knob"] == "prefilter (bright sun)"]
    assert len(bright) >= 2 and bright == sorted(bright, reverse=True)
    for knob in knobs:  # every knob marks exactly one seed default
        assert sum(r["default"] for r in rows if r["knob"] == knob) == 1, knob
    assert all(r["frame_ms"] > 0 and r["mean"] >= 0 for r in rows)
    image = read_png(plot)
    assert image.shape[0] > 300 and image.shape[1] > 600
    assert "face_size" in result.stdout and "PSNR" in result.stdout


def test_bad_knob_values_are_clear_errors(tmp_path, cli):
    for args in (
        ["--face-size", "0"],
        ["--texel-format", "rgb9e5ufloat"],
        ["--msaa", "2"],
        ["--tessellation", "1x3"],
        ["--supersample", "9"],
        ["--sky", "photo"],
    ):
        result = cli("snapshot", tmp_path / "x.png", *args)
        assert result.returncode == 2, args
        assert "error:" in result.stderr and "Traceback" not in result.stderr
    assert list(tmp_path.iterdir()) == []


def test_ground_truth_settings_are_the_analytic_modes_supersampled():
    assert GROUND_TRUTH.sky == "analytic" and GROUND_TRUTH.sphere == "analytic"
    assert GROUND_TRUTH.supersample == 8


def test_the_face_size_goes_from_1_to_the_device_limit(device):
    from wgpu_skybox import SceneRenderer

    image = OffscreenRenderer(device, scene=SEED_SCENE.with_sky(face_size=1)).render(0.0, (16, 12))
    assert not np.any(np.all(image[..., :3] == 0, axis=-1))
    limit = device.limits["max-texture-dimension-2d"]
    with pytest.raises(ValueError, match=str(limit)):
        SceneRenderer(device, scene=SEED_SCENE.with_sky(face_size=limit + 1))
