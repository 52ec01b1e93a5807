"""Drives a real SkyboxWindow with real X input events (xdotool); run by test_window.py.

Usage: python window_events_driver.py ACTIONS.json [SCENE.toml] -> prints JSON of what the window
saw after each step. The main thread runs the window's own event loop; a second
thread plays the steps through xdotool, as a person's mouse and keyboard would,
and finally presses Esc, which closes the window.
"""

import json
import subprocess
import sys
import threading
import time

import glfw
import numpy as np

from wgpu_skybox.outputs.window import SkyboxWindow, check_display


def xdotool(*args) -> str:
    return subprocess.run(
        ["xdotool", *map(str, args)], capture_output=True, text=True, timeout=10
    ).stdout.strip()


def state(app) -> dict:
    camera = app.control.camera(app.clock.seconds())
    view = camera.view()
    return {
        "manual": app.control.manual,
        "elevation": app.control.elevation,
        "zoom": app.control.zoom,
        "distance": float(np.linalg.norm(np.subtract(camera.eye, camera.target))),
        "up_y": float(view[1, 1]),  # the screen's up, in world y: > 0 is upright
        "paused": app.clock.paused,
        "sun_elevation": app.sun_elevation,
        "saved": list(app.saved_frames),
        "frames": app.frames_drawn,
        "titled_paused": bool(xdotool("search", "--name", "wgpu-skybox  paused")),
        "titled_still": bool(xdotool("search", "--name", "wgpu-skybox  still")),
        "title": xdotool("search", "--name", "wgpu-skybox", "getwindowname", "%@"),
        "sky_bakes": app.sky_bakes,
    }


def settle(app, frames: int = 3, timeout: float = 3.0) -> None:
    """Wait until the window's loop has drawn a few more frames (it then has seen the
    events), or a moment when it draws on demand and has nothing to draw."""
    start, deadline = app.frames_drawn, time.monotonic() + timeout
    time.sleep(0.2)
    while app.frames_drawn < start + frames and time.monotonic() < deadline:
        time.sleep(0.05)


def play(app, steps, centre, report):
    time.sleep(1.0)  # let the window map and draw
    xdotool("mousemove", *centre)
    for step in steps:
        kind = step[0]
        if kind == "drag":  # press, move by (dx, dy) in small moves, release
            _, dx, dy = step
            xdotool("mousemove", *centre)
            xdotool("mousedown", 1)
            for i in range(1, 21):
                xdotool("mousemove", centre[0] + dx * i // 20, centre[1] + dy * i // 20)
                time.sleep(0.02)
            xdotool("mouseup", 1)
            xdotool("mousemove", *centre)
        elif kind == "wheel":  # notches: negative scrolls up (button 4), positive down (5)
            button = 4 if step[1] < 0 else 5
            xdotool("click", "--repeat", abs(step[1]), "--delay", 30, button)
        elif kind == "key":
            xdotool("key", step[1])
        elif kind == "keys":  # several keys at once, as fast as a person's repeats
            xdotool("key", "--delay", 15, *step[1:])
        settle(app)
        report.append({"step": step, **state(app)})
    xdotool("key", "Escape")


def main(actions_path, scene_path=None):
    check_display()
    with open(actions_path) as file:
        steps = json.load(file)
    options = {}
    if scene_path is not None:
        from wgpu_skybox import load_scene

        options["scene"] = load_scene(scene_path)
    app = SkyboxWindow(size=(400, 300), material="gold", **options)
    x, y = glfw.get_window_pos(app.canvas._window)  # rendercanvas exposes no glfw handle
    report = []
    player = threading.Thread(target=play, args=(app, steps, (x + 200, y + 150), report))
    player.start()
    from rendercanvas.glfw import loop

    loop.run()
    player.join(timeout=60)
    print(json.dumps(report))


if __name__ == "__main__":
    main(*sys.argv[1:3])
