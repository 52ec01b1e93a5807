"""Work that would take too long or too much: the host memory a scene holds is counted
against the budget before any work, and a signal during a long GPU bake ends it in
about a second. Each is tested the way it was found: real processes, their real peak
memory, real signals."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time

import pytest
from conftest import run_cli

from wgpu_skybox.memory import HOST_BYTES_PER_DRAW, HOST_BYTES_PER_PROBE, recorded_draws
from wgpu_skybox.plan import make_plan
from wgpu_skybox.scene_file import load_scene


def probe_scene(path, count: int, size: int):
    """A scene of ``count`` mirror spheres in a grid on the floor, each with its own probe
    of ``size``; returns the path."""
    side = int(count**0.5) + 1
    lines = ["[sky]", ""]
    for i in range(count):
        x, z = (i % side) * 0.5 - side / 4, (i // side) * 0.5 - side / 4
        lines += [
            "[[sphere]]",
            f"center = [{x:.3f}, 0.2, {z:.3f}]",
            "radius = 0.2",
            'material = "chrome"',
            'reflects = "scene"',
            f"probe_size = {size}",
            "",
        ]
    lines += ["[floor]", ""]
    path.write_text("\n".join(lines))
    return path


# A snapshot in a process of its own, its peak RSS (ru_maxrss of that child alone) printed.
_PEAK = """
import json, resource, subprocess, sys
done = subprocess.run([sys.executable, "-m", "wgpu_skybox", *sys.argv[1:]], capture_output=True)
print(json.dumps([done.returncode, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss]))
"""


def peak_mib(*args) -> float:
    done = subprocess.run(
        [sys.executable, "-c", _PEAK, *map(str, args)],
        capture_output=True,
        text=True,
        timeout=300,
        env=dict(os.environ, LP_NUM_THREADS="1"),
    )
    status, kib = json.loads(done.stdout)
    assert status == 0, done.stderr
    return kib / 1024


# -- the host's memory in the budget --------------------------------------------------------


def test_recorded_draws_grow_with_the_square_of_the_probes(tmp_path):
    """Each of a probe's six faces draws every other probe sphere: P probes record
    6 P (P - 1) draws beside a part linear in P, whose second difference is 0."""

    def draws(count):
        return recorded_draws(make_plan(load_scene(probe_scene(tmp_path / "s.toml", count, 16))))

    assert draws(30) - 2 * draws(20) + draws(10) == 6 * (30 * 29 - 2 * 20 * 19 + 10 * 9)


def test_440_probe_spheres_are_refused_under_32_mib_before_any_work(tmp_path):
    """They peak at about 1.1 GiB (1.2 million recorded draws) for 4.5 MiB of GPU memory:
    refused at once with the estimate, no file written."""
    scene = probe_scene(tmp_path / "many.toml", 440, 16)
    out = tmp_path / "out.png"
    start = time.monotonic()
    done = run_cli("snapshot", "--scene", scene, "--memory-budget", "32", "--size", "64x48", out)
    seconds = time.monotonic() - start
    lines = done.stderr.strip().splitlines()
    assert done.returncode == 2 and len(lines) == 1, done.stderr
    assert "error:" in lines[0] and "recorded draws" in lines[0] and "32.0 MiB" in lines[0]
    assert "1,164,682 recorded draws" in lines[0]  # 6 x 440 x 439 of them between probes
    assert not out.exists() and seconds < 15  # the render takes 21 s and 1 GiB


def test_a_small_probe_scene_fits_32_mib(tmp_path):
    scene = probe_scene(tmp_path / "few.toml", 4, 16)
    out = tmp_path / "out.png"
    done = run_cli("snapshot", "--scene", scene, "--memory-budget", "32", "--size", "64x48", out)
    assert done.returncode == 0 and out.stat().st_size > 0, done.stderr


@pytest.mark.parametrize("count, size", [(60, 16), (110, 32)])
def test_the_estimate_bounds_the_peak_memory(tmp_path, count, size):
    """The plan's estimate (GPU and host) is at least the peak RSS a snapshot adds over
    that of the same scene without probes (less 4 MiB: that peak varies by a few MiB from
    run to run), and no more than three times it."""
    base = peak_mib(
        "snapshot",
        "--scene",
        probe_scene(tmp_path / "none.toml", 0, 16),
        "--size",
        "64x48",
        tmp_path / "base.png",
    )
    scene = probe_scene(tmp_path / "probes.toml", count, size)
    peak = peak_mib("snapshot", "--scene", scene, "--size", "64x48", tmp_path / "out.png")
    memory = make_plan(load_scene(scene)).memory_bytes((64, 48))
    estimate = (memory["scene"] + memory["frame"] + memory["host"]) / 2**20
    assert memory["host"] >= count * HOST_BYTES_PER_PROBE + 6 * count * (count - 1) * (
        HOST_BYTES_PER_DRAW
    )
    assert peak - base - 4 <= estimate <= 3 * (peak - base) + 8, (peak, base, estimate)
