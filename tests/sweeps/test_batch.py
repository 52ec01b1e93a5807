"""wgpu-skybox batch: a sweep file's jobs (sweeps/sweep.py), run in one process on the
real device (sweeps/local.py), each recorded in the manifest once its files are whole
(sweeps/manifest.py); a rerun renders only what is not done."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import wgpu_skybox as ws
from wgpu_skybox.outputs.png import SNAPSHOT_LEVEL, encode_png
from wgpu_skybox.outputs.sky_export import export_sky
from wgpu_skybox.sweeps import manifest
from wgpu_skybox.sweeps.sweep import SweepError, read_sweep

from helpers import REPO
from helpers.processes import run_cli

SUNRISE = REPO / "docs" / "scenes" / "sunrise.toml"


def _sweep(tmp_path, text: str, name: str = "sweep.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


SUN_AND_FOV = f"""
scene = "{SUNRISE}"
size = [96, 72]
[outputs]
frame = "png"
[grid]
"sky.sun_elevation" = [2, 12]
"camera.fov" = [50, 70]
[list]
time = [0.0, 1.5]
material = ["gold", "steel"]
"""


def test_the_jobs_are_the_axes_combined_and_keyed_by_what_they_resolve_to(tmp_path):
    sweep = read_sweep(_sweep(tmp_path, SUN_AND_FOV))
    assert len(sweep.jobs) == 2 * 2 * 2  # the grid's 4, times the list's 2 positions
    first = sweep.jobs[0]
    assert first.parameters == {
        "sky.sun_elevation": 2,
        "camera.fov": 50,
        "time": 0.0,
        "material": "gold",
    }
    base = ws.load_scene(SUNRISE)
    assert first.scene == base.with_({"camera.fov": 50, "sky.sun_elevation": 2})
    assert (first.time, first.size, first.material) == (0.0, (96, 72), "gold")
    keys = [job.key for job in sweep.jobs]
    assert len(set(keys)) == len(keys)
    assert keys == [job.key for job in read_sweep(tmp_path / "sweep.toml").jobs]  # stable


def test_a_hypercube_puts_one_sample_in_each_stratum_of_each_axis(tmp_path):
    path = _sweep(
        tmp_path,
        f'scene = "{SUNRISE}"\n[outputs]\nframe = "png"\n[hypercube]\nsamples = 20\nseed = 3\n'
        '"sky.sun_elevation" = [0, 40]\n"sky.sun_azimuth" = [-90, 90]\n',
    )
    jobs = read_sweep(path).jobs
    assert len(jobs) == 20
    for key, (low, high) in (("sky.sun_elevation", (0, 40)), ("sky.sun_azimuth", (-90, 90))):
        values = np.array([job.parameters[key] for job in jobs])
        strata = np.floor((values - low) / (high - low) * 20).astype(int)
        assert sorted(strata) == list(range(20)), key  # each stratum once
    again = read_sweep(path).jobs
    assert [j.parameters for j in again] == [j.parameters for j in jobs]  # the seed's


BAD_SWEEPS = {
    "no outputs": ('[grid]\n"camera.fov" = [50]\n', "[outputs]: name what each job writes"),
    "a frame format": ('[outputs]\nframe = "jpg"\n', 'frame: expected "png"'),
    "a sky layout": ('[outputs]\nsky = "faces.png"\n', 'sky: expected "equirect.exr"'),
    "lists of two lengths": (
        '[outputs]\nframe = "png"\n[list]\ntime = [0, 1]\n"camera.fov" = [50]\n',
        "all of one length",
    ),
    "a range that is not one": (
        '[outputs]\nframe = "png"\n[hypercube]\nsamples = 4\n"camera.fov" = [70, 50]\n',
        "expected [low, high]",
    ),
    "an unknown key": ('[outputs]\nframe = "png"\nlights = 2\n', "unknown key 'lights'"),
    "not TOML": ("[outputs\n", "not valid TOML"),
    "a scene that is not there": ('scene = "nowhere.toml"\n[outputs]\nframe = "png"\n', "scene:"),
}


@pytest.mark.parametrize("text, words", BAD_SWEEPS.values(), ids=BAD_SWEEPS.keys())
def test_a_bad_sweep_file_is_one_error_line(tmp_path, text, words):
    path = _sweep(tmp_path, text)
    with pytest.raises(SweepError, match=words.replace("[", r"\[").replace("(", r"\(")):
        read_sweep(path)
    result = run_cli("batch", path, tmp_path / "out")
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("wgpu-skybox batch: error:"), result.stderr
    assert not (tmp_path / "out").exists()


def test_each_frame_is_the_frame_render_gives_and_a_rerun_renders_nothing(device, tmp_path):
    """Every job's PNG is the bytes of render()'s frame for its scene, settings, time, size
    and metal, written as snapshot writes it, the sun moves taken by one renderer in
    place; a value the scene refuses is one row with its reason. Run again: nothing is
    rendered; a file changed or a row cut short is rendered again, once."""
    text = SUN_AND_FOV.replace('"sky.sun_elevation" = [2, 12]', '"sky.sun_elevation" = [2, 12, 95]')
    sweep = read_sweep(_sweep(tmp_path, text))
    out = tmp_path / "out"
    counts = ws.batch(sweep, out)
    assert counts["jobs"] == 12 and counts["rendered"] == 8 and counts["failed"] == 4
    assert counts["renderers"] == 1  # the sun's and the fov's changes taken in place
    rows = manifest.read_rows(out)
    assert sorted(r["key"] for r in rows) == sorted(j.key for j in sweep.jobs)
    for job in sweep.jobs:
        row = next(r for r in rows if r["key"] == job.key)
        if job.parameters["sky.sun_elevation"] == 95:
            assert row["status"] == "failed" and "sun_elevation" in row["reason"]
            continue
        frame = ws.render(
            job.time, job.size, None, job.material, scene=job.scene, settings=job.settings
        )
        written = out / row["outputs"][0]["path"]
        assert written.read_bytes() == encode_png(np.asarray(frame), SNAPSHOT_LEVEL)
        assert row["outputs"][0]["sha256"] == manifest.sha256_of(written)
    assert ws.batch(sweep, out)["rendered"] == 0
    victim = out / next(r for r in rows if r["status"] == "done")["outputs"][0]["path"]
    victim.write_bytes(b"damaged")
    lines = (out / manifest.NAME).read_text().splitlines(keepends=True)
    last = next(i for i in range(len(lines) - 1, -1, -1) if '"done"' in lines[i])
    cut = lines[last][: len(lines[last]) // 2]  # a crash during the last append
    (out / manifest.NAME).write_text("".join(lines[:last] + lines[last + 1 :] + [cut]))
    again = ws.batch(sweep, out)
    assert again["rendered"] == 2 and again["done"] == 6  # the damaged one, the cut one
    assert len(manifest.read_rows(out)) == 12 + 2 - 1  # the row after the cut line is whole
    assert ws.batch(sweep, out)["rendered"] == 0


def test_a_sky_job_writes_what_export_sky_writes(device, tmp_path):
    """sky = "equirect.exr" on the physical sky: the panorama and its sun's record, byte
    for byte those of export_sky for the job's scene, named by the job's key."""
    path = _sweep(
        tmp_path,
        f'scene = "{SUNRISE}"\n[outputs]\nsky = "equirect.exr"\n[grid]\n"sky.face_size" = [32]\n'
        '"sky.sun_elevation" = [5]\n',
    )
    sweep = read_sweep(path)
    ws.batch(sweep, tmp_path / "out")
    job = sweep.jobs[0]
    (row,) = manifest.read_rows(tmp_path / "out")
    names = [output["path"] for output in row["outputs"]]
    assert names == [f"skies/{job.key}.equirect.exr", f"skies/{job.key}.equirect.exr.sun.json"]
    image, record = export_sky(tmp_path / "alone.exr", "equirect", job.scene, job.settings)
    assert (tmp_path / "out" / names[0]).read_bytes() == image.read_bytes()
    ours, theirs = (json.loads(p.read_text()) for p in (tmp_path / "out" / names[1], record))
    assert ours.pop("images") == [f"{job.key}.equirect.exr"] and theirs.pop("images")
    assert ours == theirs  # the same sun, but for the image it names


def test_dry_run_lists_the_jobs_and_renders_nothing(device, tmp_path):
    path = _sweep(tmp_path, SUN_AND_FOV)
    result = run_cli("batch", path, tmp_path / "out", "--dry-run")
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    assert len(lines) == 8 and all("[to render: frames/" in line for line in lines)
    assert "sky.sun_elevation=2 camera.fov=50 time=0.0 material=gold" in lines[0]
    assert not (tmp_path / "out").exists()


def test_ctrl_c_leaves_whole_files_and_a_manifest_a_rerun_completes(device, tmp_path):
    """SIGINT mid-run: exit 130, no temporary file, every row's files intact; the rerun
    renders the rest, and every job is in the manifest once."""
    path = _sweep(
        tmp_path,
        f'scene = "{SUNRISE}"\nsize = [64, 48]\n[outputs]\nframe = "png"\n[grid]\n'
        '"camera.fov" = [40, 45, 50, 55, 60, 65, 70, 75]\n"time" = [0.0, 0.5, 1.0, 1.5, 2.0]\n',
    )
    out = tmp_path / "out"
    process = subprocess.Popen(
        [sys.executable, "-m", "wgpu_skybox", "batch", str(path), str(out)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and len(manifest.read_rows(out)) < 3:
        time.sleep(0.05)
    process.send_signal(signal.SIGINT)
    _, err = process.communicate(timeout=60)
    assert process.returncode == 130, err
    assert b"Traceback" not in err
    done = manifest.read_rows(out)
    assert 3 <= len(done) < 40
    assert [p.name for p in out.rglob(".*.tmp")] == []  # no temporary
    assert set(manifest.finished(out)) == {row["key"] for row in done}  # each intact
    result = run_cli("batch", path, out)
    assert result.returncode == 0, result.stderr
    assert f"{40 - len(done)} rendered, {len(done)} already done" in result.stdout
    keys = [row["key"] for row in manifest.read_rows(out)]
    assert len(keys) == 40 == len(set(keys))


def test_a_job_named_twice_is_rendered_once(device, tmp_path):
    path = _sweep(
        tmp_path,
        f'scene = "{SUNRISE}"\nsize = [32, 24]\n[outputs]\nframe = "png"\n'
        '[list]\n"camera.fov" = [50, 60, 50]\n',
    )
    counts = ws.batch(path, tmp_path / "out")
    assert (counts["rendered"], counts["done"]) == (2, 1)
    assert len(manifest.read_rows(tmp_path / "out")) == 2


def test_an_outdir_that_cannot_be_one_is_one_error_line(tmp_path):
    path = _sweep(tmp_path, f'scene = "{SUNRISE}"\n[outputs]\nframe = "png"\n')
    (tmp_path / "a-file").write_text("mine")
    for out, words in (
        (tmp_path / "a-file", "is a file"),
        (tmp_path / "no" / "out", "does not exist"),
    ):
        result = run_cli("batch", path, out)
        assert result.returncode == 2 and words in result.stderr, result.stderr
        assert len(result.stderr.strip().splitlines()) == 1
    assert (tmp_path / "a-file").read_text() == "mine"


def test_the_manifest_s_rows(device, tmp_path):
    path = _sweep(tmp_path, f'scene = "{SUNRISE}"\nsize = [32, 24]\n[outputs]\nframe = "png"\n')
    ws.batch(path, tmp_path / "out")
    (line,) = (tmp_path / "out" / manifest.NAME).read_text().splitlines()
    row = json.loads(line)
    assert set(row) == {"key", "index", "parameters", "status", "outputs", "adapter", "seconds"}
    assert row["status"] == "done" and row["parameters"] == {} and row["adapter"]
    (output,) = row["outputs"]
    assert set(output) == {"path", "sha256", "bytes"}
    assert os.path.getsize(tmp_path / "out" / output["path"]) == output["bytes"]


def test_a_second_batch_into_the_same_folder_at_once_is_refused(tmp_path):
    """The lock a run holds on OUTDIR (flock): a second run meanwhile is a ValueError
    naming the folder, and writes nothing."""
    import fcntl

    path = _sweep(tmp_path, f'scene = "{SUNRISE}"\nsize = [32, 24]\n[outputs]\nframe = "png"\n')
    out = tmp_path / "out"
    out.mkdir()
    with open(out / ".batch.lock", "a") as held:
        fcntl.flock(held, fcntl.LOCK_EX | fcntl.LOCK_NB)
        with pytest.raises(ValueError, match="another batch is writing into"):
            ws.batch(path, out)
    assert manifest.read_rows(out) == []


def test_a_settings_axis_starts_from_the_scene_s_own_quality(tmp_path):
    """``settings.msaa`` on the seed's scene: the seed's preset with that knob changed (the
    scene's default, as render() takes it); a knob that is not one is the job's reason."""
    from dataclasses import replace

    path = _sweep(tmp_path, '[outputs]\nframe = "png"\n[list]\n"settings.msaa" = [4, 1]\n')
    jobs = read_sweep(path).jobs
    assert [job.settings for job in jobs] == [
        replace(ws.SEED_SETTINGS, msaa=4),
        replace(ws.SEED_SETTINGS, msaa=1),
    ]
    path = _sweep(tmp_path, '[outputs]\nframe = "png"\n[list]\n"settings.shininess" = [4]\n')
    (job,) = read_sweep(path).jobs
    assert job.reason == "settings.shininess: no such knob"


def test_the_example_sweeps_read_whole_and_every_job_is_good():
    """docs/sweeps: the dawn frames and the 1,000-sky dataset (docs/scale.md), each job
    with a key of its own and no value out of range."""
    from wgpu_skybox.sweeps.sweep import read_sweep

    for name, count in (("dawn.toml", 6), ("skies.toml", 1000)):
        sweep = read_sweep(REPO / "docs" / "sweeps" / name)
        assert len(sweep.jobs) == count, name
        assert len({job.key for job in sweep.jobs}) == count
        assert all(job.reason is None for job in sweep.jobs), name
    assert sweep.sky == ("equirect", "exr") and sweep.frame is None
