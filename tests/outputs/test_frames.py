"""Many frames in one run: a frame range to PNG files, and the animation as a video."""

import subprocess
import sys

import numpy as np
import pytest

from wgpu_skybox import render, render_frames
from wgpu_skybox.cli import main

from helpers.images import read_png
from helpers.processes import disk_full_after, run_cli


def test_a_frame_range_writes_each_frame_as_its_snapshot(device, tmp_path):
    result = run_cli("snapshot", tmp_path / "out_%03d.png", "--frames", "10:14", "--size", "64x48")
    assert result.returncode == 0, result.stderr
    assert result.stdout == "" and result.stderr == ""  # no bar when stderr is not a terminal
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == ["out_010.png", "out_011.png", "out_012.png", "out_013.png"]
    for frame in range(10, 14):
        expected = render(time=frame / 60, size=(64, 48))[..., :3]
        np.testing.assert_array_equal(read_png(tmp_path / f"out_{frame:03d}.png"), expected)


def test_render_frames_is_the_library_form(device):
    frames = list(render_frames(range(3, 6), (32, 24), material="gold"))
    assert [f for f, _ in frames] == [3, 4, 5]
    for frame, image in frames:
        np.testing.assert_array_equal(image, render(frame / 60, (32, 24), material="gold"))


def test_a_sequence_read_back_while_the_next_frame_renders_is_frame_for_frame_render(device):
    """render_sequence keeps a frame in flight on two targets: each image must still be
    the frame render gives alone, with probes re-rendered each frame and supersampling,
    and a sequence stopped early leaves no buffer mapped (the renderer draws on)."""
    from wgpu_skybox import RenderSettings, Scene, Sphere
    from wgpu_skybox.gpu.offscreen import OffscreenRenderer
    from wgpu_skybox.model.camera import Camera

    scene = Scene(spheres=(Sphere(reflects="scene"), Sphere(center=(2.5, 1.0, 0.0))))
    settings = RenderSettings(supersample=2)
    sequence = OffscreenRenderer(scene=scene, settings=settings)
    alone = OffscreenRenderer(scene=scene, settings=settings)
    moving = [Camera(eye=(6.0 * np.cos(t), 2.0, 6.0 * np.sin(t))) for t in (0.3, 1.1, 2.0, 2.9)]
    shots = list(zip((0.1, 0.7, 1.3, 5.0), [None, *moving[1:]]))
    images = list(sequence.render_sequence(shots, (48, 36), "copper"))
    assert len(images) == len(shots)
    for (time, camera), image in zip(shots, images):
        np.testing.assert_array_equal(image, alone.render(time, (48, 36), camera, "copper"))
    stopped = sequence.render_sequence(shots, (48, 36))
    next(stopped)
    targets = stopped.gi_frame.f_locals["targets"]
    assert {t.readback.buffer.map_state for t in targets} == {"unmapped", "pending"}
    stopped.close()  # the frame still in flight is waited for and let go
    assert {t.readback.buffer.map_state for t in targets} == {"unmapped"}
    np.testing.assert_array_equal(sequence.render(0.7, (48, 36)), alone.render(0.7, (48, 36)))


@pytest.mark.parametrize(
    "name,frames,words",
    [
        ("plain.png", "0:3", "frame-number field"),
        ("a%d_%d.png", "0:3", "frame-number field"),
        ("out_%04d.png", "3:3", "A < B"),
        ("out_%04d.png", "5:2", "A < B"),
        ("out_%04d.png", "x:y", "two whole numbers"),
        ("missing/out_%04d.png", "0:2", "does not exist"),
        ("out_%04d.jpg", "0:2", ".png"),
    ],
)
def test_bad_frame_ranges_are_refused_before_rendering(capsys, tmp_path, name, frames, words):
    status = main(["snapshot", str(tmp_path / name), "--frames", frames])
    err = capsys.readouterr().err
    assert status == 2 and words in err and "Traceback" not in err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("taken", ["folder", "link to /dev/null"])
def test_a_middle_frame_s_name_that_takes_no_file_is_refused_before_rendering(
    capsys, tmp_path, taken
):
    """Only the first and the last names were checked: with e_01.png a folder, frames 0
    and 2 were written before the error, and a link to /dev/null there was replaced by a
    PNG. Every name of the range is held to what the folder has now, before any frame."""
    middle = tmp_path / "e_01.png"
    if taken == "folder":
        middle.mkdir()
    else:
        middle.symlink_to("/dev/null")
    status = main(["snapshot", str(tmp_path / "e_%02d.png"), "--frames", "0:3", "--size", "8x6"])
    err = capsys.readouterr().err
    assert status == 2 and "e_01.png" in err and "Traceback" not in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["e_01.png"]
    assert middle.is_dir() or middle.is_symlink()


def test_frames_and_a_single_time_exclude_each_other(capsys, tmp_path):
    with pytest.raises(SystemExit) as exit:
        main(["snapshot", str(tmp_path / "o_%d.png"), "--frames", "0:2", "--time", "1"])
    assert exit.value.code == 2


def test_a_lossless_video_holds_exactly_the_snapshot_frames(device, tmp_path):
    import imageio_ffmpeg

    out = tmp_path / "seed.mp4"
    result = run_cli("video", out, "--seconds", "0.25", "--size", "64x48", "--lossless")
    assert result.returncode == 0, result.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["seed.mp4"]  # no temporary left
    reader = imageio_ffmpeg.read_frames(str(out), pix_fmt="rgb24")
    meta = next(reader)
    assert tuple(meta["size"]) == (64, 48) and meta["fps"] == 60
    decoded = [np.frombuffer(f, np.uint8).reshape(48, 64, 3) for f in reader]
    assert len(decoded) == 15  # 0.25 s of the 60 fps clock
    for frame, image in enumerate(decoded):
        np.testing.assert_array_equal(image, render(frame / 60, (64, 48))[..., :3], str(frame))


def test_a_playable_video_is_close_to_the_snapshots(device, tmp_path):
    import imageio_ffmpeg

    out = tmp_path / "seed.mp4"
    assert main(["video", str(out), "--seconds", "0.1", "--size", "96x64"]) == 0
    reader = imageio_ffmpeg.read_frames(str(out), pix_fmt="rgb24")
    next(reader)
    decoded = [np.frombuffer(f, np.uint8).reshape(64, 96, 3) for f in reader]
    assert len(decoded) == 6
    snapshots = [render(frame / 60, (96, 64))[..., :3].astype(float) for frame in range(7)]
    for frame, image in enumerate(decoded):
        errors = [np.abs(image - snapshot).mean() for snapshot in snapshots]
        # Lossy (yuv420p halves the colour resolution), yet each frame is nearest to
        # the snapshot of its own number: the video keeps the seed's clock.
        assert errors[frame] < 6.0 and int(np.argmin(errors)) == frame, errors


@pytest.mark.parametrize(
    "args,words",
    [
        (["--seconds", "0"], "seconds"),
        (["--seconds", "nan"], "finite"),
        (["--seconds", "1", "--size", "65x48"], "even"),
    ],
)
def test_bad_video_options_are_errors(capsys, tmp_path, args, words):
    try:
        status = main(["video", str(tmp_path / "v.mp4"), *args])
    except SystemExit as exit:
        status = exit.code
    err = capsys.readouterr().err
    assert status == 2 and words in err
    assert list(tmp_path.iterdir()) == []


def test_video_without_imageio_ffmpeg_says_how_to_install_it(capsys, tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "imageio_ffmpeg", None)  # import now fails
    status = main(["video", str(tmp_path / "v.mp4"), "--seconds", "1"])
    err = capsys.readouterr().err
    assert status == 2 and "pip install 'wgpu-skybox[video]'" in err


def _error_line_with_a_full_disk(*args) -> str:
    """The one stderr line of a real ``wgpu-skybox ARGS`` whose disk fills after 20 KB."""
    result = subprocess.run(
        [sys.executable, "-m", "wgpu_skybox", *map(str, args)],
        capture_output=True,
        text=True,
        preexec_fn=disk_full_after(20_000),
        timeout=120,
    )
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "error:" in lines[0], result.stderr
    return lines[0]


def test_a_full_disk_during_a_video_is_one_error_line_and_leaves_nothing(device, tmp_path):
    out = tmp_path / "v.mp4"
    assert str(out) in _error_line_with_a_full_disk("video", out, "--seconds", "3")
    assert list(tmp_path.iterdir()) == []


def test_a_full_disk_during_a_frame_range_names_the_file(device, tmp_path):
    line = _error_line_with_a_full_disk("snapshot", tmp_path / "f_%03d.png", "--frames", "0:20")
    assert "File too large" in line and "f_0" in line, line
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".tmp")]  # no temporary left


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="nice is per thread on Linux only")
def test_the_encoder_threads_run_below_the_renderer():
    # An encoder that preempts a rendering thread delays the whole frame.
    import os
    import threading

    from wgpu_skybox.outputs.frames import _yield_to_rendering

    seen = []

    def encoder():
        _yield_to_rendering()
        seen.append(os.getpriority(os.PRIO_PROCESS, threading.get_native_id()))

    thread = threading.Thread(target=encoder)
    thread.start()
    thread.join()
    assert seen == [19]
    assert os.getpriority(os.PRIO_PROCESS, threading.get_native_id()) < 19  # not the caller


def test_every_frame_gets_the_usual_permissions(device, tmp_path):
    # The encoder threads write files at once; reading the umask means setting it, so
    # a race would give some frames 0666 (the umask read as 0).
    import os
    import stat

    from wgpu_skybox.outputs.frames import write_frames

    previous = os.umask(0o022)
    try:
        assert write_frames(str(tmp_path / "f_%03d.png"), range(40), size=(8, 6)) == 40
    finally:
        os.umask(previous)
    modes = {stat.S_IMODE(p.stat().st_mode) for p in tmp_path.iterdir()}
    assert modes == {0o644}


def test_write_frames_takes_render_frames_arguments_in_their_order(device, tmp_path):
    """write_frames(pattern, frames, size, camera, material) as render_frames(frames, size,
    camera, material): a size given third is the size (it once became ``progress``)."""
    from wgpu_skybox import Camera, write_frames

    camera = Camera(eye=(0.0, 1.5, 3.0), target=(0.0, 1.0, 0.0))
    pattern = str(tmp_path / "f_%d.png")
    assert write_frames(pattern, range(2), (8, 6), camera, "gold") == 2
    for frame, image in render_frames(range(2), (8, 6), camera, "gold"):
        np.testing.assert_array_equal(read_png(tmp_path / f"f_{frame}.png"), image[..., :3])
    with pytest.raises(TypeError, match="progress must be a bool"):
        write_frames(pattern, range(2), (8, 6), progress=(8, 6))
