"""Drives a real SkyboxWindow through resizes; run as a script by test_window.py.

Usage: python window_driver.py OUT.png  -> prints JSON {"frame", "size", "drawn"}.
"""

import json
import sys
import time

import glfw

from wgpu_skybox.outputs.window import SkyboxWindow, check_display


def settle(app, width, height):
    """Resize the real window and pump events until the canvas has seen the new size.

    glfw's query answers at once, but the canvas learns of the size from the X
    server's configure event, which may come a poll later.
    """
    window = app.canvas._window
    glfw.set_window_size(window, width, height)
    deadline = time.monotonic() + 15.0  # generous: the machine may be busy
    while time.monotonic() < deadline:
        glfw.poll_events()
        if glfw.get_framebuffer_size(window) == (width, height) and tuple(
            app.canvas.get_physical_size()
        ) == (width, height):
            return
        time.sleep(0.005)
    raise RuntimeError(f"the window did not reach {width}x{height}")


def main(out):
    check_display()
    app = SkyboxWindow(size=(640, 480), material="gold")
    app.canvas.force_draw()

    # Minimised: the window system reports a 0x0 framebuffer. X cannot size a
    # window to 0x0 without a window manager, so report it the way glfw's
    # framebuffer callback does when a window is iconified.
    drawn = app.frames_drawn
    app.canvas._size_info.set_physical_size(0, 0, 1.0)
    app.draw()
    app.canvas.force_draw()
    minimised_skipped = app.frames_drawn == drawn
    app.canvas._determine_size()  # restored: the canvas reads the real size again

    settle(app, 1, 1)
    app.canvas.force_draw()
    for i in range(50):  # rapid resizes, drawing without waiting for each to settle
        glfw.set_window_size(app.canvas._window, 50 + 37 * i % 700, 40 + 23 * i % 500)
        glfw.poll_events()
        app.canvas.force_draw()
    width, height = 333, 222
    settle(app, width, height)
    app.canvas.force_draw()
    frame = app.clock.frames - 1  # the frame now on screen
    app.screenshot = out
    app._finish()
    print(
        json.dumps(
            {
                "frame": frame,
                "size": [width, height],
                "drawn": app.frames_drawn,
                "minimised_skipped": minimised_skipped,
            }
        )
    )


if __name__ == "__main__":
    main(sys.argv[1])
