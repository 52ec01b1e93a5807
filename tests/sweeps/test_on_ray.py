"""wgpu-skybox batch on a real Ray cluster: two local nodes of one CPU each
(ray.cluster_utils, driven by tests/helpers/ray_cluster_driver.py in a process of its
own), each worker held to one core of lavapipe as a stand-in for one GPU each."""

from __future__ import annotations

import json
import subprocess
import sys
from collections import Counter

import wgpu_skybox as ws
from wgpu_skybox.sweeps import manifest
from wgpu_skybox.sweeps.sweep import read_sweep

from helpers import REPO
from helpers.processes import run_cli

SUNRISE = REPO / "docs" / "scenes" / "sunrise.toml"
SWEEP = f"""
scene = "{SUNRISE}"
size = [96, 72]
[outputs]
frame = "png"
[grid]
"camera.fov" = [40, 45, 50, 55, 60, 65, 70, 75]
time = [0.0, 1.0]
"""


def _on_cluster(sweep, out, scenario: str) -> dict:
    result = subprocess.run(
        [
            sys.executable,
            str(REPO / "tests" / "helpers" / "ray_cluster_driver.py"),
            str(sweep),
            str(out),
            scenario,
        ],
        capture_output=True,
        text=True,
        timeout=600,
        env={**__import__("os").environ, "PYTHONPATH": str(REPO / "tests")},
    )
    assert result.returncode == 0, result.stderr[-3000:]
    return json.loads(result.stdout.strip().splitlines()[-1])


def test_a_killed_worker_and_a_removed_node_lose_nothing_and_render_nothing_twice(device, tmp_path):
    """A worker SIGKILLed two jobs in and the second node removed six in: every job is
    in the manifest once and on the disk, each frame the bytes the same job gives run
    here alone; the batch run again on the cluster renders nothing."""
    (tmp_path / "sweep.toml").write_text(SWEEP)
    sweep = read_sweep(tmp_path / "sweep.toml")
    out = tmp_path / "on-ray"
    said = _on_cluster(tmp_path / "sweep.toml", out, "kill")
    assert "error" not in said, said
    assert said["events"] == ["worker killed", "node removed"], said
    assert said["counts"]["rendered"] == 16 and said["counts"]["failed"] == 0
    rows = manifest.read_rows(out)
    assert Counter(row["key"] for row in rows) == Counter(job.key for job in sweep.jobs)
    assert set(manifest.finished(out)) == {job.key for job in sweep.jobs}  # files intact
    alone = tmp_path / "alone"
    ws.batch(sweep, alone)
    for job in sweep.jobs:
        name = f"frames/{job.key}.png"
        assert (out / name).read_bytes() == (alone / name).read_bytes(), job.parameters
    assert list(out.rglob(".*.tmp")) == []
    again = _on_cluster(tmp_path / "sweep.toml", out, "plain")
    assert again["counts"]["rendered"] == 0 and again["counts"]["done"] == 16
    assert len(manifest.read_rows(out)) == 16


def test_workers_without_ray_is_a_usage_error(tmp_path):
    (tmp_path / "sweep.toml").write_text(SWEEP)
    result = run_cli("batch", tmp_path / "sweep.toml", tmp_path / "out", "--workers", "2")
    assert result.returncode == 2 and "--workers is for --ray" in result.stderr
