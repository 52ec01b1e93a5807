"""The real glfw window under a real X server (Xvfb when DISPLAY is unset)."""

import numpy as np
import pytest

from helpers.images import read_png
from helpers.processes import run_cli

pytestmark = pytest.mark.window


def test_window_runs_max_frames_and_exits_0(device, display, tmp_path):
    result = run_cli("window", "--max-frames", "10", env={"DISPLAY": display})
    assert result.returncode == 0, result.stderr
    assert "Traceback" not in result.stderr


@pytest.mark.parametrize("material", ["gold", "cycle"])
def test_a_frame_grabbed_from_the_screen_equals_the_snapshot(
    device, display, tmp_path, material, cli
):
    shot, snap = tmp_path / "window.png", tmp_path / "snapshot.png"
    frames = 10
    result = run_cli(
        "window",
        "--max-frames",
        frames,
        "--material",
        material,
        "--screenshot",
        shot,
        env={"DISPLAY": display},
    )
    assert result.returncode == 0, result.stderr
    # Frames count from 0, so the last of 10 frames is frame 9 (t = 9 / 60).
    result = cli("snapshot", snap, "--frame", frames - 1, "--material", material)
    assert result.returncode == 0, result.stderr
    window, snapshot = read_png(shot).astype(int), read_png(snap).astype(int)
    assert window.shape == snapshot.shape == (480, 640, 3)
    assert np.abs(window - snapshot).max() <= 2


def test_window_size_option(device, display, tmp_path):
    shot = tmp_path / "small.png"
    result = run_cli(
        "window",
        "--size",
        "320x200",
        "--max-frames",
        "3",
        "--screenshot",
        shot,
        env={"DISPLAY": display},
    )
    assert result.returncode == 0, result.stderr
    assert read_png(shot).shape == (200, 320, 3)


def test_a_scene_file_with_quality_options_in_the_window(device, display, tmp_path, cli):
    from helpers import REPO

    shot, snap = tmp_path / "window.png", tmp_path / "snapshot.png"
    options = [
        "--scene",
        REPO / "docs" / "scenes" / "mirror.toml",
        "--msaa",
        "4",
        "--sphere",
        "analytic",
        "--size",
        "200x150",
    ]
    result = run_cli(
        "window", "--max-frames", "4", "--screenshot", shot, *options, env={"DISPLAY": display}
    )
    assert result.returncode == 0, result.stderr
    assert cli("snapshot", snap, "--frame", "3", *options).returncode == 0
    assert np.abs(read_png(shot).astype(int) - read_png(snap).astype(int)).max() <= 2


def test_an_image_sky_a_rough_sphere_and_the_fine_preset_in_the_window(
    device, display, tmp_path, cli
):
    # The panorama conversion, the prefiltered mips and the edge passes, drawn into the
    # window's surface: the frame on the screen is the snapshot of that frame.
    from helpers import REPO

    shot, snap = tmp_path / "window.png", tmp_path / "snapshot.png"
    options = ["--scene", REPO / "docs" / "scenes" / "compass.toml", "--quality", "fine"]
    options += ["--size", "200x150"]
    result = run_cli(
        "window", "--max-frames", "3", "--screenshot", shot, *options, env={"DISPLAY": display}
    )
    assert result.returncode == 0, result.stderr
    assert cli("snapshot", snap, "--frame", "2", *options).returncode == 0
    assert np.abs(read_png(shot).astype(int) - read_png(snap).astype(int)).max() <= 2


def test_no_display_is_a_clear_error():
    result = run_cli("window", "--max-frames", "1", env={"DISPLAY": "", "WAYLAND_DISPLAY": ""})
    assert result.returncode == 2
    assert "error:" in result.stderr and "display" in result.stderr
    assert "Traceback" not in result.stderr


def test_an_unreachable_display_is_a_clear_error():
    result = run_cli("window", "--max-frames", "1", env={"DISPLAY": ":239", "WAYLAND_DISPLAY": ""})
    assert result.returncode == 2
    assert "error:" in result.stderr and "Traceback" not in result.stderr


def test_screenshot_needs_max_frames(tmp_path):
    result = run_cli("window", "--screenshot", tmp_path / "x.png", env={"DISPLAY": ":239"})
    assert result.returncode == 2 and "--max-frames" in result.stderr


def test_minimise_tiny_and_50_rapid_resizes_then_a_correct_frame(device, display, tmp_path, cli):
    import json
    import os
    import subprocess
    import sys

    from helpers import REPO

    shot = tmp_path / "resized.png"
    result = subprocess.run(
        [sys.executable, REPO / "tests" / "helpers" / "window_driver.py", shot],
        capture_output=True,
        text=True,
        timeout=120,
        env={**os.environ, "DISPLAY": display},
    )
    assert result.returncode == 0, result.stderr
    assert result.stderr == ""  # no validation error, no draw error was logged
    report = json.loads(result.stdout)
    assert report["minimised_skipped"]
    assert report["drawn"] >= 52
    width, height = report["size"]
    snap = tmp_path / "snap.png"
    snapped = cli(
        "snapshot",
        snap,
        "--frame",
        report["frame"],
        "--material",
        "gold",
        "--size",
        f"{width}x{height}",
    )
    assert snapped.returncode == 0, snapped.stderr
    window, snapshot = read_png(shot).astype(int), read_png(snap).astype(int)
    assert window.shape == snapshot.shape == (height, width, 3)
    assert np.abs(window - snapshot).max() <= 2


def test_dragging_takes_over_the_orbit_without_a_jump():
    from wgpu_skybox.model.controls import OrbitControl

    control = OrbitControl()
    scripted = control.camera(7.3)
    control.drag(0.0, 0.0, scripted)  # grabbing the camera leaves it where it was
    np.testing.assert_allclose(control.camera(7.3).eye, scripted.eye, atol=1e-12)
    control.drag(30.0, 0.0, control.camera(7.3))  # then it turns about the target
    moved = control.camera(7.3)
    distance = np.linalg.norm(np.subtract(moved.eye, moved.target))
    assert distance == pytest.approx(np.linalg.norm(np.subtract(scripted.eye, scripted.target)))
    assert not np.allclose(moved.eye, scripted.eye)
    control.wheel(-100.0)  # one notch up (dy < 0) zooms in: 1 / 1.1 of the distance
    zoomed = control.camera(7.3)
    assert np.linalg.norm(np.subtract(zoomed.eye, zoomed.target)) == pytest.approx(distance / 1.1)
    control.reset()
    np.testing.assert_allclose(control.camera(7.3).eye, scripted.eye)


def _play(display, tmp_path, steps, scene=None):
    import json
    import subprocess
    import sys

    from helpers import REPO

    actions = tmp_path / "actions.json"
    actions.write_text(json.dumps(steps))
    extra = [str(scene)] if scene is not None else []
    result = subprocess.run(
        [
            sys.executable,
            str(REPO / "tests" / "helpers" / "window_events_driver.py"),
            str(actions),
            *extra,
        ],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=tmp_path,
        env={**__import__("os").environ, "DISPLAY": display},
    )
    assert result.returncode == 0, result.stderr
    return json.loads(result.stdout.splitlines()[-1])


def test_real_wheel_events_zoom_in_when_scrolling_up(device, display, tmp_path):
    report = _play(display, tmp_path, [["wheel", -3], ["wheel", 6]])
    up, down = report
    # Three notches up: 1.1 ** -3 of the distance; six down from there: 1.1 ** 3.
    assert up["zoom"] == pytest.approx(1.1**-3)
    assert down["zoom"] == pytest.approx(1.1**3)
    assert up["distance"] < down["distance"]


def test_real_drags_past_the_poles_never_turn_the_view_over(device, display, tmp_path):
    # At 0.01 rad a pixel: 800 px down is 8 radians, far past the top; the window
    # sits at the screen's top, so upward drags are 140 px each, 5.6 radians in all.
    up = ["drag", 0, -140]
    report = _play(display, tmp_path, [["drag", 0, 800], up, up, up, up, ["drag", 300, 0]])
    over_top, *_, under, sideways = report
    assert over_top["manual"] and over_top["elevation"] == pytest.approx(np.radians(89.0))
    assert under["elevation"] == pytest.approx(-np.radians(89.0))
    for step in report:
        assert step["up_y"] > 0  # the screen's up still points up the world
    assert sideways["elevation"] == under["elevation"]


def test_real_keys_pause_with_a_title_and_f12_saves_the_frame(device, display, tmp_path, cli):
    from helpers.images import read_png

    report = _play(display, tmp_path, [["key", "space"], ["key", "F12"], ["key", "space"]])
    paused, saved, resumed = report
    assert paused["paused"] and paused["titled_paused"]
    assert not resumed["paused"] and not resumed["titled_paused"]
    assert len(saved["saved"]) == 1
    path = saved["saved"][0]
    assert path.startswith(str(tmp_path)) and path.endswith(".png")
    frame = int(path[-10:-4])
    image = read_png(path)
    assert image.shape == (300, 400, 3)
    # Paused on a frame: the saved PNG is that frame exactly as the snapshot draws it.
    snap = tmp_path / "snap.png"
    result = cli("snapshot", snap, "--frame", frame, "--material", "gold", "--size", "400x300")
    assert result.returncode == 0, result.stderr
    assert np.abs(image.astype(int) - read_png(snap).astype(int)).max() <= 2


def test_f12_twice_on_a_paused_frame_keeps_both_files(device, display, tmp_path):
    """The second save of one frame overwrote the first without a word: now numbered."""
    report = _play(display, tmp_path, [["key", "space"], ["key", "F12"], ["key", "F12"]])
    first, second = report[1]["saved"], report[2]["saved"]
    assert len(first) == 1 and len(second) == 2
    assert second[1] == second[0].replace(".png", "-2.png")
    assert all(__import__("os").path.isfile(p) for p in second)


def test_a_still_scene_says_still_in_its_title(device, display, tmp_path):
    """A fixed camera and metal: drawn on demand, titled "still", not "0.1 fps"."""
    scene = tmp_path / "still.toml"
    scene.write_text('[sky]\n[camera]\neye = [4, 2, 3]\n[[sphere]]\nmaterial = "gold"\n[floor]\n')
    report = _play(display, tmp_path, [["key", "r"], ["key", "space"], ["key", "space"]], scene)
    drawn, paused, resumed = report
    assert drawn["titled_still"] and not drawn["titled_paused"]
    assert paused["titled_paused"] and not paused["titled_still"]
    assert resumed["titled_still"]


def test_the_sun_keys_move_the_atmosphere_s_sun_and_the_frame_follows(
    device, display, tmp_path, cli
):
    """ "." three times and "," once: the sun 2 degrees higher, and the frame on screen is
    the snapshot of that sun (the sky baked again, the LUTs kept)."""
    from helpers.images import read_png

    scene = tmp_path / "dawn.toml"
    scene.write_text(
        '[sky]\nmodel = "atmosphere"\nsun_elevation = 1.0\nface_size = 64\n'
        '[camera]\neye = [0, 1.5, 5]\ntarget = [0, 1.5, 0]\n[[sphere]]\nmaterial = "gold"\n'
    )
    steps = [["key", "period"]] * 3 + [["key", "comma"], ["key", "F12"]]
    report = _play(display, tmp_path, steps, scene)
    assert [step["sun_elevation"] for step in report] == [2.0, 3.0, 4.0, 3.0, 3.0]
    image = read_png(report[-1]["saved"][0])
    snap = tmp_path / "snap.png"
    result = cli("snapshot", snap, "--scene", scene, "--sun-elevation", 3, "--size", "400x300")
    assert result.returncode == 0, result.stderr
    assert np.abs(image.astype(int) - read_png(snap).astype(int)).max() <= 2
    first = tmp_path / "first.png"
    cli("snapshot", first, "--scene", scene, "--size", "400x300")
    assert np.abs(image.astype(int) - read_png(first).astype(int)).mean() > 1  # it moved


def _dawn(tmp_path, elevation=1.0, face_size=64):
    scene = tmp_path / "dawn.toml"
    scene.write_text(
        f'[sky]\nmodel = "atmosphere"\nsun_elevation = {elevation}\nface_size = {face_size}\n'
        '[camera]\neye = [0, 1.5, 5]\ntarget = [0, 1.5, 0]\n[[sphere]]\nmaterial = "gold"\n'
    )
    return scene


def _snapshot(tmp_path, scene, elevation, cli):
    from helpers.images import read_png

    out = tmp_path / f"snap-{elevation:g}.png"
    result = cli(
        "snapshot", out, "--scene", scene, "--sun-elevation", elevation, "--size", "400x300"
    )
    assert result.returncode == 0, result.stderr
    return read_png(out).astype(int)


def test_every_f12_saves_the_frame_as_it_was_when_pressed_around_a_sun_move(
    device, display, tmp_path, cli
):
    """F12, ".", F12 at once saved one PNG (the flag of the first press was still set when
    the second came): now two, the first of the sun as it was, the second of the moved sun."""
    from helpers.images import read_png

    scene = _dawn(tmp_path)
    report = _play(display, tmp_path, [["keys", "F12", "period", "F12"]], scene)
    (step,) = report
    assert step["sun_elevation"] == 2.0 and len(step["saved"]) == 2, step
    before, after = (read_png(p).astype(int) for p in step["saved"])
    assert np.abs(before - _snapshot(tmp_path, scene, 1.0, cli)).max() <= 2
    assert np.abs(after - _snapshot(tmp_path, scene, 2.0, cli)).max() <= 2


def test_forty_quick_sun_presses_merge_into_few_bakes_and_f12_follows(
    device, display, tmp_path, cli
):
    """40 "." then F12 baked the sky 40 times before F12 was answered (14.8 s): presses
    that arrive before a frame merge into one move to the last sun, so the bakes are a
    few, the sun ends 40 degrees up and the saved frame is that sun's. At face 256 a bake
    (0.65 s) outlasts the 40 presses (0.6 s), so however loaded the machine, most of them
    arrive during one."""
    from helpers.images import read_png

    scene = _dawn(tmp_path, face_size=256)
    report = _play(display, tmp_path, [["keys", *["period"] * 40, "F12"]], scene)
    (step,) = report
    assert step["sun_elevation"] == 41.0 and len(step["saved"]) == 1, step
    assert 1 <= step["sky_bakes"] <= 10, step["sky_bakes"]
    saved = read_png(step["saved"][0]).astype(int)
    assert np.abs(saved - _snapshot(tmp_path, scene, 41.0, cli)).max() <= 2
    assert "sun 41 deg" in step["title"]


def test_the_sun_stops_at_its_limit_with_a_word_in_the_title(device, display, tmp_path):
    """At 89.5 degrees "." twice: 90, then no further, and the title says so; on a sky
    whose sun no key moves the title says that instead of nothing."""
    report = _play(display, tmp_path, [["key", "period"], ["key", "period"]], _dawn(tmp_path, 89.5))
    moved, stopped = report
    assert moved["sun_elevation"] == 90.0 and "sun 90 deg" in moved["title"]
    assert stopped["sun_elevation"] == 90.0 and "sun 90 deg, its highest" in stopped["title"]
    assert stopped["sky_bakes"] == 1
    (plain,) = _play(display, tmp_path, [["key", "comma"]])
    assert "no sun to move" in plain["title"] and plain["sky_bakes"] == 0
