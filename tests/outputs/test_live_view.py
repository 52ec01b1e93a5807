"""The live view (ws.show, and the window built on it) on rendercanvas's offscreen
canvas, the real device drawing: every frame it shows, and every snapshot, is the frame
``render`` gives for the view's time, camera, metal and sun; what code sets (a slider's
callback) shows in the next frame; drags and the wheel move the camera as the orbit
control says (model/controls.py)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

import wgpu_skybox as ws
from wgpu_skybox.model.controls import DRAG_RADIANS_PER_PIXEL, OrbitControl

from helpers import REPO

SIZE = (160, 120)


def _view(scene=ws.SEED_SCENE, settings=None, **options):
    from rendercanvas.offscreen import RenderCanvas

    canvas = RenderCanvas(size=SIZE, pixel_ratio=1)
    return ws.LiveView(canvas, scene, settings, realtime=False, **options)


def _shown(view) -> np.ndarray:
    """What the canvas shows after one frame (the offscreen canvas's own image)."""
    return np.asarray(view.canvas.draw())


def test_the_canvas_shows_the_snapshot_s_frame_in_its_preferred_format(device):
    """The canvas prefers an -srgb format, taken as it is: its frames are ``render``'s
    bytes, frame after frame (1/60 s apart), and so is the view's snapshot."""
    view = _view()
    assert view.renderer.color_format.endswith("-srgb")
    for frame in range(3):
        assert view.time == frame / 60
        snapshot = view.snapshot()
        assert isinstance(snapshot, ws.Picture)
        expected = np.asarray(ws.render(time=frame / 60, size=SIZE))
        np.testing.assert_array_equal(np.asarray(snapshot), expected)
        np.testing.assert_array_equal(_shown(view), expected)


def test_what_code_sets_shows_in_the_next_frame(device):
    """time, material, camera and paused, as a slider sets them."""
    view = _view()
    view.time = 4.25
    view.material = "copper"
    camera = ws.Camera(eye=(1.0, 2.0, 4.0), target=(0.0, 1.05, 0.0), fov=50.0)
    view.camera = camera
    assert view.camera == camera
    expected = np.asarray(ws.render(time=4.25, size=SIZE, camera=camera, material="copper"))
    np.testing.assert_array_equal(_shown(view), expected)
    view.paused = True
    _shown(view)
    assert view.time == 4.25 + 1 / 60  # the frame drawn before the pause counted
    _shown(view)
    assert view.time == 4.25 + 1 / 60 and view.paused
    view.paused = False
    _shown(view)
    assert view.time == 4.25 + 2 / 60
    with pytest.raises(ValueError, match="unknown material"):
        view.material = "brass"
    assert view.material == "copper"  # refused when set, kept as it was
    with pytest.raises(TypeError):
        view.camera = "front"
    with pytest.raises(ValueError):
        view.time = -1.0
    with pytest.raises(ValueError, match="only the atmosphere's sun moves"):
        view.sun_elevation = 10.0


def test_a_sun_set_from_code_is_one_bake_and_the_moved_scene_s_frame(device):
    """Three values set before a frame (a slider dragged): one bake, to the last; the
    frame is that of the scene with its sun there, as ``render`` draws it with the
    sky-view LUT (what a view whose sun moves takes: settings sky_march "auto")."""
    scene = ws.load_scene(REPO / "docs" / "scenes" / "sunrise.toml")
    view = _view(scene)
    assert view.renderer.plan.cubemap.atmosphere.march == "lut"
    lut = replace(view.renderer.settings, sky_march="lut")
    for elevation in (12.0, 18.0, 25.0):
        view.sun_elevation = elevation
    shown = _shown(view)
    assert view.sky_bakes == 1 and view.sun_elevation == 25.0
    moved = scene.with_sky(atmosphere=replace(scene.sky.atmosphere, sun_elevation=25.0))
    expected = np.asarray(ws.render(scene=moved, time=0.0, size=SIZE, settings=lut))
    np.testing.assert_array_equal(shown, expected)
    view.sun_elevation = 40.0  # a snapshot takes what was asked, as a frame would
    moved = scene.with_sky(atmosphere=replace(scene.sky.atmosphere, sun_elevation=40.0))
    expected = np.asarray(ws.render(scene=moved, time=1 / 60, size=SIZE, settings=lut))
    np.testing.assert_array_equal(np.asarray(view.snapshot()), expected)
    assert view.sky_bakes == 2
    with pytest.raises(ValueError):
        view.sun_elevation = 91.0


def test_a_drag_and_the_wheel_move_the_camera_as_the_orbit_control_does(device):
    """Events as rendercanvas delivers them (pointer, wheel, key): the view's camera is
    the orbit control's after the same moves; R goes back to the scene's camera."""
    view = _view()
    first = view.camera
    control = OrbitControl(ws.SEED_SCENE.camera)
    events = [
        {"event_type": "pointer_down", "x": 50.0, "y": 50.0, "button": 1},
        {"event_type": "pointer_move", "x": 80.0, "y": 40.0, "button": 1},
        {"event_type": "pointer_up", "x": 80.0, "y": 40.0, "button": 1},
        {"event_type": "wheel", "dx": 0.0, "dy": -200.0, "x": 80.0, "y": 40.0},
    ]
    for event in events:
        view.canvas.submit_event(event)
    # What the canvas's scheduler does before each frame it draws (a forced draw, as the
    # offscreen canvas's, does not): the events submitted reach their handlers.
    view.canvas._process_events()
    control.drag(30.0, -10.0, first)
    control.wheel(-200.0)
    assert np.allclose(view.camera.eye, control.camera(view.time).eye)
    assert abs(control.azimuth - 30 * DRAG_RADIANS_PER_PIXEL - _azimuth(first)) < 1e-12
    view.canvas.submit_event({"event_type": "key_down", "key": "r", "modifiers": ()})
    view.canvas._process_events()
    assert view.camera == ws.SEED_SCENE.camera.at(view.time)


def _azimuth(camera) -> float:
    offset = np.subtract(camera.eye, camera.target)
    return float(np.arctan2(offset[2], offset[0]))


def test_show_without_a_display_or_a_notebook_draws_offscreen(device, monkeypatch):
    """No display and no kernel: an offscreen canvas, whose snapshot is render's frame;
    run() says what to do instead of opening nothing."""
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    view = ws.show(size=SIZE)
    assert type(view.canvas).__module__ == "rendercanvas.offscreen"
    assert view.clock.realtime  # a live view runs with the wall clock: stopped to compare
    view.paused, view.time = True, 2.0
    expected = np.asarray(ws.render(time=2.0, size=SIZE))
    np.testing.assert_array_equal(np.asarray(view.snapshot()), expected)
    with pytest.raises(ValueError, match="no display and no notebook"):
        view.run()
    with pytest.raises(ValueError):
        ws.show(size=(0, 10))
    with pytest.raises(TypeError):
        ws.show(scene="sunset")


def test_a_sun_on_its_path_moves_with_the_view_s_time_until_a_key_moves_it(device):
    """A scene's sun path moves the sun each frame with the view's clock; a sun key
    then takes it off the path, a step from where the path had it, and it stays."""
    path = {"sun_path_to": (30.0, 0.0), "sun_path_seconds": 1.0}
    sky = ws.Sky(atmosphere=ws.Atmosphere(sun_elevation=0.0, **path), face_size=32)
    view = _view(ws.Scene(sky=sky, spheres=(), floor=None))
    assert view.animated()  # the sun moves: frames are drawn continuously
    for frame in range(3):
        _shown(view)
        assert view.sun_elevation == pytest.approx(30.0 * frame / 60)
    view._ask_sun("sun up")
    _shown(view)
    assert view.sun_elevation == pytest.approx(30.0 * 2 / 60 + 1.0)
    _shown(view)
    assert view.sun_elevation == pytest.approx(30.0 * 2 / 60 + 1.0)  # off its path
