"""The desktop window: the animated scene in a glfw window through rendercanvas.

Keys: 1-4 pick a metal, C returns to the cycle, Space pauses, R resets the camera,
F12 saves the current frame as a PNG, Esc quits. Left-drag orbits the camera, the
wheel zooms (up zooms in, as in pygfx and three.js).
"""

from __future__ import annotations

import os
import sys
import time as wallclock

import numpy as np

from ..gpu.device import get_device, quiet_driver_environment
from ..model.scene import SEED_SCENE
from .live_view import LiveView

TITLE = "wgpu-skybox  $fps fps"
PAUSED_TITLE = "wgpu-skybox  paused"
STILL_TITLE = "wgpu-skybox  still"  # nothing moves: drawn on demand, no rate to show
X_MAX_WINDOW_SIDE = 32767  # X11 window sizes are signed 16-bit
SCREENSHOT_NAME = "wgpu-skybox-frame-{frame:06d}.png"


class NoDisplayError(ValueError):
    """There is no display to open a window on."""


def check_display() -> None:
    """Raise NoDisplayError unless glfw can reach a display.

    glfw must be probed before any canvas exists: creating a canvas without a
    display aborts the whole process with an uncatchable C assertion.
    """
    if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        raise NoDisplayError(
            "no display (DISPLAY is not set): run it in a desktop session or under "
            "xvfb-run, or use 'wgpu-skybox snapshot OUT.png' instead"
        )
    import warnings

    import glfw

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # glfw warns as well as failing; we explain
        opened = glfw.init()
    if not opened:
        raise NoDisplayError(
            f"cannot open the display {os.environ.get('DISPLAY', '')!r}: check that the "
            "X server is running, or use 'wgpu-skybox snapshot OUT.png' instead"
        )


def surface_format(context, adapter) -> str:
    """The canvas's preferred format without sRGB encoding, as the seed's framebuffer."""
    return context.get_preferred_format(adapter).removesuffix("-srgb")


class SkyboxWindow(LiveView):
    """The window application: a live view on a glfw canvas, with F12 (save the frame),
    Esc (quit), its title, and a run of ``max_frames`` frames (then a ``screenshot`` of
    the window as the X server shows it)."""

    def __init__(
        self,
        size=(640, 480),
        material=None,
        max_frames=None,
        realtime=False,
        screenshot=None,
        scene=SEED_SCENE,
        settings=None,
    ):
        from rendercanvas.glfw import RenderCanvas

        self.max_frames = max_frames
        self.screenshot = screenshot
        self.saved_frames: list[str] = []  # the PNGs F12 wrote
        canvas = RenderCanvas(
            size=size, title=TITLE, update_mode="ondemand", max_fps=60, vsync=False
        )
        context = canvas.get_context("wgpu")
        fmt = surface_format(context, get_device().adapter)
        super().__init__(canvas, scene, settings, material, realtime, color_format=fmt)

    def draw(self) -> None:
        """Draw one frame into the window's current texture."""
        if self.max_frames is not None and self.frames_drawn >= self.max_frames:
            self._finish()
            return
        super().draw()

    def _save(self, texture, view) -> None:
        """Write the frame as it is now into the working folder, named by its number."""
        from ..gpu.offscreen import read_texture
        from .png import write_png

        self.renderer.render(view)
        image = read_texture(self.device, texture)
        if str(texture.format).startswith("bgra"):
            image = image[..., [2, 1, 0, 3]]
        name = SCREENSHOT_NAME.format(frame=self.clock.frames)
        copy = 2
        while os.path.lexists(name):  # the same frame saved again (paused): numbered
            name = SCREENSHOT_NAME.format(frame=self.clock.frames).replace(".png", f"-{copy}.png")
            copy += 1
        try:
            write_png(name, image)
        except (OSError, ValueError) as exc:  # a full disk must not end the session
            print(f"wgpu-skybox window: error: cannot save {name}: {exc}", file=sys.stderr)
            return
        self.saved_frames.append(os.path.abspath(name))
        print(f"saved {name}", file=sys.stderr)

    def animated(self) -> bool:
        """True when frames differ over time, or a run of ``max_frames`` is drawn."""
        return super().animated() or self.max_frames is not None

    def _update_mode(self) -> None:
        super()._update_mode()
        if self.clock.paused:
            title = PAUSED_TITLE
        else:  # a still scene's rate would only count the redraws input asked for
            title = TITLE if self.update_mode == "continuous" else STILL_TITLE
        self.canvas.set_title(f"{title}  {self._note}" if self._note else title)

    def _finish(self) -> None:
        if self.screenshot is not None:
            self._grab_window(self.screenshot)
            self.screenshot = None
        self.canvas.close()

    def _grab_window(self, path) -> None:
        """Copy the window's pixels from the X server, as a person would see them."""
        import glfw
        from PIL import ImageGrab

        from .png import write_png

        window = self.canvas._window  # rendercanvas exposes no public glfw handle
        x, y = glfw.get_window_pos(window)
        width, height = glfw.get_framebuffer_size(window)
        box = (x, y, x + width, y + height)
        display = os.environ.get("DISPLAY")
        # The last frame reaches the server asynchronously: grab until two grabs
        # a moment apart agree (at most about 3 s).
        previous = None
        for _ in range(30):
            glfw.poll_events()
            wallclock.sleep(0.1)
            image = np.asarray(ImageGrab.grab(bbox=box, xdisplay=display).convert("RGB"))
            if previous is not None and np.array_equal(image, previous):
                break
            previous = image
        write_png(path, image)

    def _on_key(self, event) -> None:
        key = str(event.get("key", ""))
        if key == "Escape":
            self.canvas.close()
        elif key == "F12":
            self._pending.append("save")
            self.canvas.request_draw()
        else:
            super()._on_key(event)


def run_window(**options) -> None:
    """Open the window and run until it is closed (or after ``max_frames`` frames).

    ``options`` are SkyboxWindow's: size, material, max_frames, realtime,
    screenshot, scene and settings.
    """
    quiet_driver_environment()
    check_window_size(options.get("size", (640, 480)), get_device())
    check_display()
    from rendercanvas.glfw import loop

    SkyboxWindow(**options)
    loop.run()


def check_window_size(size, device) -> tuple[int, int]:
    """Raise ValueError for a window the device or X cannot draw, before one is opened."""
    from ..gpu.offscreen import check_size

    width, height = check_size(size, device)
    if width > X_MAX_WINDOW_SIDE or height > X_MAX_WINDOW_SIDE:
        raise ValueError(f"a window may be at most {X_MAX_WINDOW_SIDE} pixels a side")
    return width, height
