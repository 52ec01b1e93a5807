"""The benchmarks run and report every row (their timings are not asserted)."""

import json

import numpy as np
import pytest

from helpers.processes import run_cli

pytestmark = pytest.mark.slow


def test_bench_speed_reports_every_row_and_writes_json(device, tmp_path):
    out = tmp_path / "speed.json"
    result = run_cli("bench", "speed", "--frames", "5", "--json", out, timeout=300)
    assert result.returncode == 0, result.stderr
    rows = json.loads(out.read_text())["rows"]
    names = {(r["name"], r["size"]) for r in rows}
    for size in ("640x480", "1920x1080"):
        for name in (
            "seed frame",
            "sky only frame",
            "no sphere (floor + sky) frame",
            "seed frame, mesh sphere",
        ):
            assert (name, size) in names and name in result.stdout
    assert ("window frame on the CPU (camera, update, encode, submit)", "640x480") in names
    for name in (
        "frames read back while the next renders",
        "the same frames rendered and read back, a frame",
        "ffmpeg alone, a frame (H.264, frames from memory)",
        "video, a frame (rendered, read back, encoded)",
    ):
        assert any(r["name"] == name for r in rows) and name in result.stdout
    window = next(r for r in rows if r["name"].startswith("window frame on the CPU"))
    assert set(window["parts_ms"]) == {"total", "camera", "uniforms", "encode", "warm"}
    video = next(r for r in rows if r["name"].startswith("video, a frame"))
    alone = next(r for r in rows if r["name"].startswith("ffmpeg alone"))
    assert video["ratio"] == pytest.approx(video["frame_ms"] / alone["frame_ms"])
    assert video["floor_ms"] > 0 and alone["cpu_ms"] > 0
    for name in (
        "numpy bake, six 256x256 faces",
        "GPU bake, six 2048x2048 faces",
        "bare import wgpu + adapter + device (process)",
        "bare, with the same start-up fast paths (process)",
        "wgpu-skybox snapshot (process)",
        "bare, naming the adapter a command would use (process)",
        "wgpu-skybox --version (process)",
        "the snapshot's start-up, step by step (process)",
    ):
        assert (name, None) in names and name in result.stdout
    for row in rows:
        assert {"name", "size", "gpu_ms", "frame_ms", "ratio"} <= set(row)
    seed = next(r for r in rows if r["name"] == "seed frame")
    assert seed["gpu_ms"] > 0 and seed["frame_ms"] > 0 and seed["render_only_ms"] > 0
    # Medians with their spread over the repeats, and the load they were taken under.
    low, high = seed["spread"]
    assert low <= seed["gpu_ms"] <= high
    low, high = seed["frame_spread"]
    assert low <= seed["frame_ms"] <= high
    assert len(json.loads(out.read_text())["load_average"]) == 3
    assert "load average" in result.stdout
    snapshot = next(r for r in rows if r["name"] == "wgpu-skybox snapshot (process)")
    assert snapshot["ratio"] > 0 and snapshot["rss_ratio"] > 0 and snapshot["peak_rss_mb"] > 10
    assert snapshot["fast_ratio"] > 0
    # The per-pixel floor: every pixel of the frame counted once, by what it sees.
    for size, pixels in (("640x480", 640 * 480), ("1920x1080", 1920 * 1080)):
        model = next(
            r for r in rows if r["name"] == "seed frame / its per-pixel floor" and r["size"] == size
        )
        counts = model["pixels"]
        assert counts["sphere"] + counts["floor"] + counts["sky"] == pixels
        assert 0 < counts["floor behind the sphere"] < counts["sphere"]
        # The floor is its parts' sum and the ratio the seed frame's time over it (the
        # parts are differences of timings, whose sign a loaded machine can flip at a
        # few frames: their values are the benchmark's, not the test's).
        ns = model["ns_per_pixel"]
        assert set(ns) == {"sky", "floor", "sphere", "rejected"}
        assert all(np.isfinite(v) for v in ns.values())
        rejected = counts["sphere"] + counts["floor"] + counts["floor behind the sphere"]
        parts = (
            sum(ns[k] * counts[k] for k in ("sky", "floor", "sphere")) + ns["rejected"] * rejected
        )
        assert model["gpu_ms"] == pytest.approx(model["clear_ms"] + 1e-6 * parts)
        assert model["seed_gpu_ms"] > 0 and model["clear_ms"] > 0
        assert model["ratio"] == pytest.approx(model["seed_gpu_ms"] / model["gpu_ms"])


def test_the_floor_model_counts_the_pixels_the_ray_tracer_does():
    """The model's pixel classes against tests/helpers/raytrace.py's labels of the seed frame."""
    from wgpu_skybox.bench.floor_model import MODEL_TIME, pixel_classes
    from wgpu_skybox.model.scene import SEED_SCENE

    from helpers.raytrace import camera_rays, first_hits

    camera = SEED_SCENE.camera.at(MODEL_TIME)
    counts = pixel_classes(SEED_SCENE, camera, (160, 120))
    rays = camera_rays(camera.eye, camera.target, camera.fov, 160, 120).reshape(-1, 3)
    _, hit = first_hits(SEED_SCENE, np.asarray(camera.eye), rays)
    traced = {"sphere": (hit == 0).sum(), "floor": (hit == 1).sum(), "sky": (hit < 0).sum()}
    for name, count in traced.items():  # exact but for rays that graze an edge
        assert abs(counts[name] - int(count)) <= 2, (name, counts[name], count)


def test_bench_scenes_reports_every_variant(device, tmp_path):
    out = tmp_path / "scenes.json"
    link = tmp_path / "link.json"  # --json through a symlink writes its file; the link stays
    link.symlink_to(out.name)
    result = run_cli("bench", "scenes", "--frames", "5", "--json", link, timeout=300)
    assert result.returncode == 0, result.stderr
    assert link.is_symlink() and out.is_file() and not out.is_symlink()
    rows = {r["name"]: r for r in json.loads(out.read_text())["rows"]}
    assert rows["full (the seed)"]["ratio"] == 1.0
    for name in ("clear only (nothing drawn)", "floor + sky (no sphere)"):
        assert rows[name]["size"] == "640x480" and rows[name]["gpu_ms"] > 0
    assert rows["clear only (nothing drawn)"]["pipelines"] == 0
    for row in rows.values():
        assert row["frame_spread"][0] <= row["frame_ms"] <= row["frame_spread"][1]
    table = result.stdout.split("the atmosphere's passes")[0].splitlines()[2:]
    lines = {line.split("  ")[1].strip(): line for line in table}
    # The default quality ("fine": these are not the seed's own scene) draws an edge
    # pass beside each sphere and floor pass; the seed's preset does not.
    expected_pipelines = {
        "full (the seed)": 5,
        "clear only (nothing drawn)": 0,
        "floor + sky (no sphere)": 3,
        "floor without reflection": 5,
        "no floor": 3,
        "sky only": 1,
        "spheres only (no sky, no floor)": 2,
        "16 spheres": 5,
        "16 spheres, quality seed": 3,
        # The probe sphere reads its own cube with the sharp lookup (the probe's cube
        # has no radiance chain): a pipeline of its own, where the seed's preset shares
        # the other sphere's; the proxy is never culled, so mirrored face views need
        # no pipeline of their own.
        "one reflects = scene sphere": 7,
    }
    for name, pipelines in expected_pipelines.items():
        columns = lines[name].split()
        assert int(columns[-3]) == pipelines, name
    # The sun moving every frame, both ways; what a moved sun runs again is its LUT and
    # fill, the radiance chain, the prefilter and the irradiance.
    for way in ("sky-view LUT", "every texel marched"):
        assert rows[f"sunrise, the sun moving every frame ({way})"]["frame_ms"] > 0
    moved = json.loads(out.read_text())["moved_sun_steps"]
    assert list(moved)[:2] == ["sky-view LUT", "sky fill"] and "prefilter mip" in moved
    # The atmosphere's passes, each effect set's: only what the plan builds is timed.
    atmosphere = {r["effects"]: r["passes"] for r in json.loads(out.read_text())["atmosphere"]}
    everything = atmosphere["rayleigh + mie + ozone + multiple + sun_disc"]
    luts = ["transmittance LUT", "multiple-scattering LUT", "ground irradiance LUT"]
    assert list(everything) == [*luts, "sky bake"]
    assert list(atmosphere["rayleigh"]) == [
        "transmittance LUT",
        "ground irradiance LUT",
        "sky bake",
    ]
    black = atmosphere["rayleigh + mie + ozone + multiple + sun_disc, ground_albedo 0"]
    assert list(black) == ["transmittance LUT", "multiple-scattering LUT", "sky bake"]
    assert all(ms > 0 for ms in everything.values())


def test_accuracy_options_on_other_benchmarks_are_errors():
    """Each benchmark is a sub-command with its own options: --plot is accuracy's."""
    result = run_cli("bench", "scenes", "--plot", "out.png")
    assert result.returncode == 2
    assert "unrecognized arguments: --plot" in result.stderr and "Traceback" not in result.stderr
    assert "--plot" in run_cli("bench", "accuracy", "--help").stdout


def test_the_peer_draws_the_same_scene_shape_and_is_timed_beside_ours(device):
    from wgpu_skybox.bench.peer import PygfxScene, peer_rows
    from wgpu_skybox.model.scene import SEED_SCENE

    image = PygfxScene((80, 60), SEED_SCENE.camera.at(1.0), equal_work=True).frame()
    assert image.shape == (60, 80, 4) and image[..., :3].std() > 10  # a picture, not a clear
    rows = peer_rows([(64, 48)], frames=2)
    names = [r["name"] for r in rows]
    assert names == [
        "wgpu-skybox seed frame (peer run)",
        "pygfx, its defaults",
        "pygfx, equal pixel work",
    ]
    assert all(r["ratio"] > 0 for r in rows[1:])
    # Each frame in its parts: the render call is part of the frame.
    assert all(0 < r["cpu_ms"] < r["frame_ms"] for r in rows)
    from wgpu_skybox import render
    from wgpu_skybox.bench.peer import OurFrame

    camera = SEED_SCENE.camera.at(1.0)  # ours in the peer run is the frame render gives
    np.testing.assert_array_equal(OurFrame((64, 48), camera).frame(), render(1.0, (64, 48), camera))


def test_peer_without_pygfx_says_how_to_install_it(capsys, monkeypatch):
    import sys

    from wgpu_skybox.cli import main

    monkeypatch.setitem(sys.modules, "pygfx", None)  # import now fails
    assert main(["bench", "speed", "--peer"]) == 2
    assert "pip install 'wgpu-skybox[peer]'" in capsys.readouterr().err
    with pytest.raises(SystemExit) as stop:  # not an option of scenes: argparse's usage error
        main(["bench", "scenes", "--peer"])
    assert stop.value.code == 2


def test_bench_atmosphere_reports_its_knobs_and_frontier(device, tmp_path):
    """The quick study: each row's error against the float64 integral and its GPU time."""
    out, plot = tmp_path / "atmosphere.json", tmp_path / "atmosphere.png"
    result = run_cli("bench", "atmosphere", "--quick", "--json", out, "--plot", plot, timeout=900)
    assert result.returncode == 0, result.stderr
    rows = json.loads(out.read_text())["rows"]
    steps = {r["value"]: r for r in rows if r["knob"] == "atmosphere_steps"}
    # More steps along the view ray: less error (the integral converges), more time.
    assert steps["8"]["error"] > steps["16"]["error"] > steps["48"]["error"]
    assert steps["48"]["default"] and steps["48"]["error"] < 0.01
    # The sky-view LUT's rows (sky_march "lut"): a finer LUT comes closer to the integral,
    # and the default's is within 1 % of it, as the exact march's is.
    views = {r["value"]: r for r in rows if r["knob"] == "sky_view_size"}
    assert (
        views["64x32"]["error"] > views["256x128"]["error"] and views["256x128"]["default"] is False
    )
    assert views["256x128"]["error"] < 0.01 and views["256x128"]["against_exact"] < 0.01
    assert views["64x32"]["against_exact"] > views["256x128"]["against_exact"]
    assert steps["48"]["against_exact"] is None  # the exact march's own rows
    assert {r["value"] for r in rows if r["knob"] == "sky_view_steps"} == {"8", "32"}
    left_out = next(r for r in rows if r["value"] == "left out")
    assert left_out["error"] > 0.15  # without multiple scattering the sky is far too dark
    assert "Pareto frontier:" in result.stdout and plot.stat().st_size > 10_000


def test_bench_batch_times_both_ways(device, tmp_path):
    """A few jobs each way: both rates measured, the ratio theirs, the rows as JSON."""
    result = run_cli("bench", "batch", "--jobs", "2", "--json", tmp_path / "batch.json")
    assert result.returncode == 0, result.stderr
    (row,) = json.loads((tmp_path / "batch.json").read_text())["rows"]
    assert row["jobs"] == 2 and "2 rendered" in row["batch_said"]
    assert row["batch_jobs_per_second"] > 0 and row["snapshot_processes_per_second"] > 0
    ratio = row["batch_jobs_per_second"] / row["snapshot_processes_per_second"]
    assert row["ratio"] == pytest.approx(ratio)
    assert "ratio" in result.stdout
