"""Work that would take too long or too much: the host memory a scene holds is counted
against the budget before any work, and a signal during a long GPU bake ends it in
about a second. Each is tested the way it was found: real processes, their real peak
memory, real signals."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from dataclasses import replace

import numpy as np
import pytest

from wgpu_skybox.gpu.compute import SkyBuilder, tiles
from wgpu_skybox.gpu.cube_texture import read_cube
from wgpu_skybox.model.atmosphere import Atmosphere
from wgpu_skybox.model.scene import Scene, Sky
from wgpu_skybox.model.scene_file import load_scene
from wgpu_skybox.model.settings import RenderSettings
from wgpu_skybox.plan.changes import steps_to_run_again
from wgpu_skybox.plan.compute import WORKGROUP
from wgpu_skybox.plan.make import make_plan
from wgpu_skybox.plan.memory import HOST_BYTES_PER_DRAW, HOST_BYTES_PER_PROBE, recorded_draws

from helpers.processes import run_cli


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
    # 6 x 440 x 439 of them between probes; the default quality's edge passes add one
    # draw a probe face and one for the frame (the seed's preset: 1,164,682).
    assert "1,167,323 recorded draws" in lines[0]
    assert recorded_draws(make_plan(load_scene(scene), "seed")) == 1_164_682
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


# -- a signal during the physical sky's long passes -----------------------------------------


@pytest.mark.parametrize(
    "size, steps, budget",
    [
        ((256, 64), 40, 1 << 21),
        ((4096, 1024), 4096, 1 << 21),
        ((1024, 1024), 262144, 1 << 21),
        ((72, 18), 30, 50_000),
        ((20, 20), 640, 1),
        ((1, 1), 5, 1),
    ],
)
def test_tiles_cover_every_texel_once_within_the_budget(size, steps, budget):
    width, height = size
    covered = np.zeros((height, width), np.int32)
    found = tiles(size, steps, budget)
    for x, y, w, h in found:
        covered[y : y + h, x : x + w] += 1
        assert w * h * steps <= budget or w * h <= WORKGROUP**2  # never under a workgroup
        assert x % WORKGROUP == 0 and y % WORKGROUP == 0  # whole workgroups
    assert (covered == 1).all()
    if width * height * steps <= budget:
        assert found == [(0, 0, width, height)]  # one dispatch, as before


def _lut(device, texture) -> np.ndarray:
    width, height = texture.size[:2]
    data = device.queue.read_texture(
        {"texture": texture, "origin": (0, 0, 0), "mip_level": 0},
        {"offset": 0, "bytes_per_row": width * 8, "rows_per_image": height},
        (width, height, 1),
    )
    return np.frombuffer(data, np.uint16).reshape(height, width, 4).copy()  # the half floats


@pytest.mark.parametrize("budget", [1, 20_000])
def test_the_tiles_give_the_bytes_of_one_dispatch(device, budget):
    """LUTs and cube alike, when the sun moves too: tiles of one workgroup (budget 1), of
    whole rows and of parts of rows (20,000 steps), sizes that are not whole workgroups."""
    scene = Scene(
        sky=Sky(atmosphere=Atmosphere(sun_elevation=4.0), face_size=24), spheres=(), floor=None
    )
    settings = RenderSettings(
        texel_format="rgba32float",
        transmittance_size=72,
        transmittance_steps=30,
        multiscatter_size=20,
        multiscatter_steps=10,
        atmosphere_steps=20,
    )
    cube = make_plan(scene, settings).cubemap
    assert all(len(tiles(p.size, p.steps_per_texel, budget)) > 2 for p in cube.atmosphere.passes)
    whole, tiled = SkyBuilder(device, cube.build), SkyBuilder(device, cube.build)
    faces = [builder.texture("sky cube map") for builder in (whole, tiled)]

    def dispatched_whole():
        encoder = device.create_command_encoder()
        whole.encode(encoder)
        device.queue.submit([encoder.finish()])

    dispatched_whole()
    tiled.run(budget=budget)
    for name in ("transmittance LUT", "multiple-scattering LUT", "ground irradiance LUT"):
        ours, theirs = whole.texture(name), tiled.texture(name)
        assert np.array_equal(_lut(device, ours), _lut(device, theirs)), name
    first = read_cube(device, faces[0])
    assert np.isfinite(first).all() and first[..., :3].max() > 0
    assert np.array_equal(first, read_cube(device, faces[1]))
    moved_sky = replace(scene.sky.atmosphere, sun_elevation=25.0, sun_azimuth=40.0)
    moved_cube = make_plan(scene.with_sky(atmosphere=moved_sky), settings).cubemap
    for builder in (whole, tiled):
        builder.take(moved_cube.build)
    dispatched_whole()
    again = steps_to_run_again(cube.build, moved_cube.build)
    # The LUTs hold every sun angle; the sky's light (the drawn sun's, the irradiance)
    # reads the cube.
    assert again == ("sky bake", "irradiance partial sums", "irradiance total")
    tiled.run(again, budget=budget)
    moved = read_cube(device, faces[0])
    assert not np.array_equal(moved, first) and np.array_equal(moved, read_cube(device, faces[1]))


@pytest.mark.parametrize(
    "command, signum",
    [
        (("snapshot", "--multiscatter-size", "1024", "--multiscatter-steps", "1000"), "SIGINT"),
        (
            (
                "export-sky",
                "--layout",
                "cross",
                "--transmittance-size",
                "4096",
                "--transmittance-steps",
                "4096",
            ),
            "SIGTERM",
        ),
    ],
    ids=["snapshot-multiscatter", "export-transmittance"],
)
def test_a_signal_during_an_hour_long_bake_ends_it_at_once(tmp_path, command, signum):
    """An hour (the multiple-scattering LUT) or minutes (the transmittance LUT) of GPU
    work: the signal 6 s in, once the bake runs, ends the command within 5 s (0.5 s
    measured; it had run on for minutes), quietly, with no file written."""
    out = tmp_path / "out" / ("sky.exr" if command[0] == "export-sky" else "frame.png")
    out.parent.mkdir()
    process = subprocess.Popen(
        [sys.executable, "-m", "wgpu_skybox", *command, "--sky-model", "atmosphere", str(out)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        env=dict(os.environ, LP_NUM_THREADS="1"),
    )
    try:
        time.sleep(6.0)  # start-up is about 1 s; then the bake runs for minutes
        assert process.poll() is None, process.communicate()
        number = getattr(signal, signum)
        process.send_signal(number)
        sent = time.monotonic()
        _, err = process.communicate(timeout=60)
        seconds = time.monotonic() - sent
    finally:
        if process.poll() is None:
            process.kill()
            process.communicate()
    assert process.returncode == 128 + number, err
    assert seconds < 5.0, seconds
    assert b"Traceback" not in err and not err.strip(), err
    assert list(out.parent.iterdir()) == []  # no file, no temporary


_CUT_SHORT_WAIT = """
import json, os, signal, sys, threading
from wgpu_skybox.cli import main
from wgpu_skybox.gpu.device import get_device
from wgpu_skybox.runtime import interrupts

threading.Timer(4.0, os.kill, (os.getpid(), signal.SIGTERM)).start()
status = main(["export-sky", "--layout", "cross", "--transmittance-size", "4096",
               "--transmittance-steps", "4096", "--sky-model", "atmosphere", sys.argv[1]])
kept = list(interrupts._interrupted_waits)
get_device().queue.on_submitted_work_done_sync()  # polls until the cut-short work is done
print(status, json.dumps([promise._state for promise in kept]))
"""


def test_a_gpu_wait_cut_short_by_a_signal_keeps_what_its_callback_reaches(tmp_path):
    """A signal during a wait for the GPU (a tile of the transmittance LUT) leaves
    wgpu-native a callback to call when the work ends, whose promise nothing else owns.
    The promise is kept, and the callback reaches it: pending when the wait was cut
    short, settled once the work is done. Freed instead, that late call crashed the
    program (SIGSEGV) after it had unwound cleanly; the program then ends without the
    interpreter's teardown (interrupts.exit_now), so no late call meets it half gone."""
    result = subprocess.run(
        [sys.executable, "-c", _CUT_SHORT_WAIT, str(tmp_path / "sky.exr")],
        capture_output=True,
        text=True,
        env=dict(os.environ, LP_NUM_THREADS="1"),
        timeout=300,
    )
    assert result.returncode == 0, result.stderr
    status, states = result.stdout.split(" ", 1)
    assert status == str(128 + signal.SIGTERM)
    states = json.loads(states)
    assert states and all(state in ("pending-fulfilled", "fulfilled") for state in states)
    assert list(tmp_path.iterdir()) == []


def test_the_most_multiscatter_steps_fit_one_invocation_s_loops(device):
    """lavapipe ends an invocation's loops silently after 65,535 iterations in all, and a
    multiple-scattering texel marches 64 directions: at 4096 steps (64 x 4096) the later
    directions were never marched. The knob stops at 1000 (64,000), where the LUT is the
    converged one of 500 steps; past it, a ValueError naming the knob and its bound."""
    from wgpu_skybox.model.settings import MAX_MULTISCATTER_STEPS

    scene = Scene(sky=Sky(atmosphere=Atmosphere(), face_size=8), spheres=(), floor=None)
    luts = []
    for steps in (MAX_MULTISCATTER_STEPS // 2, MAX_MULTISCATTER_STEPS):
        settings = RenderSettings(multiscatter_size=8, multiscatter_steps=steps)
        builder = SkyBuilder(device, make_plan(scene, settings).cubemap.build)
        builder.run()
        luts.append(
            _lut(device, builder.texture("multiple-scattering LUT")).view(np.float16).astype(float)
        )
    assert np.allclose(luts[0], luts[1], rtol=2e-3, atol=1e-7)
    with pytest.raises(ValueError, match=f"multiscatter_steps.*{MAX_MULTISCATTER_STEPS}"):
        RenderSettings(multiscatter_steps=MAX_MULTISCATTER_STEPS + 1)
