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
from ..gpu.renderer import SceneRenderer
from ..model.controls import KEYS, OrbitControl, stepped_elevation
from ..model.scene import SEED_SCENE
from ..model.timeline import FrameClock, check_time
from ..plan.make import make_plan

TITLE = "wgpu-skybox  $fps fps"
PAUSED_TITLE = "wgpu-skybox  paused"
STILL_TITLE = "wgpu-skybox  still"  # nothing moves: drawn on demand, no rate to show
X_MAX_WINDOW_SIDE = 32767  # X11 window sizes are signed 16-bit
SCREENSHOT_NAME = "wgpu-skybox-frame-{frame:06d}.png"


def _surface_usage() -> int:
    import wgpu

    return wgpu.TextureUsage.RENDER_ATTACHMENT | wgpu.TextureUsage.COPY_SRC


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


class SkyboxWindow:
    """The window application: owns the canvas, the renderer and the clock."""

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

        self.device = get_device()
        self.canvas = RenderCanvas(
            size=size, title=TITLE, update_mode="ondemand", max_fps=60, vsync=False
        )
        self.context = self.canvas.get_context("wgpu")
        fmt = surface_format(self.context, self.device.adapter)
        # COPY_SRC: F12 reads the frame on screen back into a PNG.
        self.context.configure(device=self.device, format=fmt, usage=_surface_usage())
        self.renderer = SceneRenderer(self.device, fmt, scene, settings)
        # Where the presses of "," and "." so far have asked the atmosphere's sun
        # (controls.KEYS); where it is drawn is the renderer's plan's.
        self._sun_asked = self.sun_elevation
        self.sky_bakes = 0  # the sky baked again for a moved sun, however many presses
        self._note = ""  # a word after the title: where the sun is, or why it did not move

        self.material = material
        self.max_frames = max_frames
        self.screenshot = screenshot
        self.clock = FrameClock(realtime)
        self.frames_drawn = 0
        self.saved_frames: list[str] = []  # the PNGs F12 wrote
        # What the keys asked since the last frame, in order: "save" (F12) and the sun's
        # elevations. Done at the next draw: each F12 saves the frame as it was when
        # pressed, and a run of sun presses costs one bake, to the last of them.
        self._pending: list = []
        self._drag_from = None
        self.control = OrbitControl(scene.camera)
        self._update_mode()
        self.canvas.add_event_handler(self._on_key, "key_down")
        self.canvas.add_event_handler(
            self._on_pointer, "pointer_down", "pointer_move", "pointer_up"
        )
        self.canvas.add_event_handler(self._on_wheel, "wheel")
        self.canvas.request_draw(self.draw)

    def draw(self) -> None:
        """Draw one frame into the window's current texture."""
        if self.max_frames is not None and self.frames_drawn >= self.max_frames:
            self._finish()
            return
        width, height = self.canvas.get_physical_size()
        if width < 1 or height < 1:
            return  # minimised: nothing to draw into
        time = check_time(self.clock.seconds())
        camera = self.control.camera(time)
        texture = self.context.get_current_texture()
        # Size the depth buffer by the texture itself: during rapid resizes the
        # canvas may report a size one event ahead of or behind the surface.
        width, height = texture.size[:2]
        self.renderer.resize(width, height)
        self.renderer.update(camera, time, self.material)
        view = texture.create_view(label="window frame view")
        pending, self._pending = self._pending, []
        for i, step in enumerate(pending):
            if step == "save":
                self.renderer.render(view)
                self._save_frame(texture)
            elif i + 1 == len(pending) or pending[i + 1] == "save":  # the last of a run
                self._move_sun(step)
        self.renderer.render(view)
        self.frames_drawn += 1
        self.clock.advance()

    @property
    def sun_elevation(self) -> float:
        """The atmosphere's sun where it is drawn: its plan's (0 without one)."""
        cube = self.renderer.plan.cubemap
        return cube.atmosphere.model.sun_elevation if cube and cube.atmosphere else 0.0

    def _move_sun(self, elevation: float) -> None:
        """Bake the sky again for the sun at ``elevation`` (the scene's azimuth): the
        renderer takes the moved scene's plan."""
        if elevation != self.sun_elevation:
            model = self.renderer.plan.cubemap.atmosphere.model
            self.renderer.move_sun(elevation, model.sun_azimuth)
            self.sky_bakes += 1

    def _ask_sun(self, action: str) -> None:
        """A sun key: the sun asked one step further, or a word why it does not move."""
        if self.renderer.atmosphere is None:
            self._note = 'no sun to move: only an atmosphere\'s ([sky] model = "atmosphere")'
            return
        elevation = stepped_elevation(self._sun_asked, action)
        if elevation == self._sun_asked:
            self._note = f"sun {elevation:g} deg, its {'highest' if elevation > 0 else 'lowest'}"
            return
        self._sun_asked = elevation
        self._pending.append(elevation)
        self._note = f"sun {elevation:g} deg"

    def _save_frame(self, texture) -> None:
        """Write the frame just drawn into the working folder, named by its number."""
        from ..gpu.offscreen import read_texture
        from .png import write_png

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
        """True when frames differ over time: something moves and time runs.

        The plan of the scene as shown (the chosen metal on every sphere) answers.
        """
        scene = self.renderer.scene
        if self.material is not None:
            scene = scene.with_material(self.material)
        moving = not make_plan(scene, self.renderer.settings).static
        return (moving and not self.clock.paused) or self.max_frames is not None

    def _update_mode(self) -> None:
        # A still scene (fixed camera and metals) is drawn on demand: on resize,
        # on input, never continuously.
        self.update_mode = "continuous" if self.animated() else "ondemand"
        self.canvas.set_update_mode(self.update_mode, max_fps=60)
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
        action = KEYS.get(key.lower() if len(key) == 1 else key, "")
        if key == "Escape":
            self.canvas.close()
        elif key == "F12":
            self._pending.append("save")
        elif action.startswith("metal "):
            self.material = action.removeprefix("metal ")
        elif action == "pause":
            self.clock.toggle_pause()
        elif action == "reset camera":
            self.control.reset()
        elif action.startswith("sun "):
            self._ask_sun(action)
        self._update_mode()
        self.canvas.request_draw()

    def _on_pointer(self, event) -> None:
        kind = event["event_type"]
        position = (event["x"], event["y"])
        if kind == "pointer_down" and event.get("button") == 1:
            self._drag_from = position
        elif kind == "pointer_up":
            self._drag_from = None
        elif kind == "pointer_move" and self._drag_from is not None:
            dx, dy = position[0] - self._drag_from[0], position[1] - self._drag_from[1]
            self._drag_from = position
            self.control.drag(dx, dy, self.control.camera(self.clock.seconds()))
            self.canvas.request_draw()

    def _on_wheel(self, event) -> None:
        self.control.wheel(event.get("dy", 0.0))
        self.canvas.request_draw()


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
