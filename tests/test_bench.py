"""The benchmarks run and report every row (their timings are not asserted)."""

import pytest
from conftest import run_cli

pytestmark = pytest.mark.slow


def test_bench_speed_reports_every_row(device):
    result = run_cli("bench", "speed", "--frames", "5", timeout=300)
    assert result.returncode == 0, result.stderr
    for row in (
        "frame 640x480, render + readback",
        "GPU passes (timestamps)",
        "numpy bake, six 256x256 faces",
        "GPU bake, six 2048x2048 faces",
        "bare import wgpu + adapter + device",
        "wgpu-skybox snapshot (whole command)",
        "GPU bake speed-up over numpy at 1024",
        "snapshot / bare device start-up",
    ):
        assert row in result.stdout, row


def test_bench_scenes_reports_every_variant(device):
    result = run_cli("bench", "scenes", "--frames", "5", timeout=300)
    assert result.returncode == 0, result.stderr
    lines = {line.split("  ")[1].strip(): line for line in result.stdout.splitlines()[2:]}
    expected_pipelines = {
        "full (the seed)": 3,
        "floor without reflection": 3,
        "no floor": 2,
        "sky only": 1,
        "spheres only (no sky, no floor)": 1,
        "16 spheres": 3,
        # The probe's face views are mirrored, so in them the spheres cull the other
        # way: one more pipeline than the sphere, the floor and the skybox.
        "one reflects = scene sphere": 4,
    }
    for name, pipelines in expected_pipelines.items():
        columns = lines[name].split()
        assert int(columns[-3]) == pipelines, name


def test_accuracy_options_on_other_benchmarks_are_errors():
    result = run_cli("bench", "scenes", "--json", "out.json")
    assert result.returncode == 2
    assert "--json applies only to 'bench accuracy'" in result.stderr
