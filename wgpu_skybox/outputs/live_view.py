"""A live view: the animated scene on any rendercanvas canvas, with its controls wired.

The same view is the desktop window (a glfw canvas, outputs/window.py) and ``ws.show``
(rendercanvas's automatic backend: a widget in Jupyter, VS Code and marimo, a window in
a script, an offscreen canvas where there is neither). Left-drag orbits the camera, the
wheel zooms, and the keys of controls.KEYS pick a metal, pause, reset the camera and
move an atmosphere's sun. Its attributes (``sun_elevation``, ``material``, ``time``,
``paused``, ``camera``) may be set from code, a slider's callback say: each takes effect
at the next frame, and a moved sun is a new plan (SceneRenderer.move_sun).
"""

from __future__ import annotations

import sys

from ..gpu.device import get_device
from ..gpu.renderer import SceneRenderer
from ..model.camera import Camera
from ..model.controls import KEYS, OrbitControl, stepped_elevation
from ..model.materials import material_at
from ..model.scene import SEED_SCENE, Scene
from ..model.timeline import FrameClock, check_time
from ..plan.make import make_plan
from ..runtime.arguments import check_instance, check_number


def _surface_usage() -> int:
    import wgpu

    # COPY_SRC: a frame on screen may be read back (the window's F12).
    return wgpu.TextureUsage.RENDER_ATTACHMENT | wgpu.TextureUsage.COPY_SRC


class LiveView:
    """The scene drawn live on ``canvas`` (a rendercanvas canvas), as the user moves it.

    ``color_format`` None: the canvas's preferred format (an -srgb one shows the same
    picture as a plain one, SceneRenderer). ``realtime``: time runs with the wall clock;
    else it counts frames (1/60 s each), as the snapshot's frame numbers.
    """

    def __init__(
        self,
        canvas,
        scene: Scene = SEED_SCENE,
        settings=None,
        material=None,
        realtime: bool = True,
        color_format: str | None = None,
    ):
        check_instance(scene, "scene", Scene)
        if material is not None:
            material_at(material, 0.0)  # checked here, where it is given
        self.device = get_device()
        self.canvas = canvas
        # What a snapshot draws where no frontend has laid the canvas out (it stays 1 x 1
        # then): the size the canvas was made with.
        self._size_asked = tuple(max(1, round(s)) for s in canvas.get_logical_size())
        self.context = canvas.get_context("wgpu")
        fmt = color_format or self.context.get_preferred_format(self.device.adapter)
        self.context.configure(device=self.device, format=fmt, usage=_surface_usage())
        # Its sun moves (keys, setters): the plan takes the sky-view LUT where it may.
        self.renderer = SceneRenderer(self.device, fmt, scene, settings, moving_sun=True)
        self._material = material
        self.clock = FrameClock(realtime)
        self.frames_drawn = 0
        self.control = OrbitControl(scene.camera)
        # Where the sun keys and setters have asked the atmosphere's sun; where it is
        # drawn is the renderer's plan's (sun_elevation).
        self._sun_asked = self.sun_elevation
        self.sky_bakes = 0  # the sky baked again for a moved sun, however many asks
        self._note = ""  # a word for a title: where the sun is, or why it did not move
        # What was asked since the last frame, in order (the sun's elevations; the
        # window's "save"): done at the next draw, a run of sun asks costing one bake.
        self._pending: list = []
        self._drag_from = None
        self._loop = None  # the event loop show() made the canvas in
        self._snapshot_target = None  # snapshot()'s texture and read-back, of one size
        self._update_mode()
        canvas.add_event_handler(self._on_key, "key_down")
        canvas.add_event_handler(self._on_pointer, "pointer_down", "pointer_move", "pointer_up")
        canvas.add_event_handler(self._on_wheel, "wheel")
        canvas.request_draw(self.draw)

    # -- what code (a slider) may set ---------------------------------------------

    @property
    def sun_elevation(self) -> float:
        """The atmosphere's sun where it is drawn (degrees; 0 without one). Set it to move
        the sun there at the next frame (a ValueError without an atmosphere)."""
        cube = self.renderer.plan.cubemap
        return cube.atmosphere.model.sun_elevation if cube and cube.atmosphere else 0.0

    @sun_elevation.setter
    def sun_elevation(self, elevation: float) -> None:
        if self.renderer.atmosphere is None:
            raise ValueError('only the atmosphere\'s sun moves: use a [sky] model = "atmosphere"')
        self._ask_sun_at(check_number(elevation, "sun_elevation", -90.0, 90.0))

    @property
    def material(self):
        """The metal every metal sphere shows (a preset, "cycle" or 4 numbers), or None:
        each sphere's own."""
        return self._material

    @material.setter
    def material(self, material) -> None:
        if material is not None:
            material_at(material, 0.0)  # a bad one is refused now, not at the next frame
        self._material = material
        self._changed()

    @property
    def time(self) -> float:
        """The scene's time the next frame shows (seconds); set it to go there."""
        return self.clock.seconds()

    @time.setter
    def time(self, seconds: float) -> None:
        self.clock.seek(check_time(seconds))
        self._changed()

    @property
    def paused(self) -> bool:
        """True while time stands still (Space toggles it)."""
        return self.clock.paused

    @paused.setter
    def paused(self, paused: bool) -> None:
        if bool(paused) != self.clock.paused:
            self.clock.toggle_pause()
        self._changed()

    @property
    def camera(self) -> Camera:
        """The camera the next frame is drawn from. Set a ``Camera`` to look from it (a
        drag then orbits its target; R goes back to the scene's own)."""
        return self.control.camera(self.clock.seconds())

    @camera.setter
    def camera(self, camera: Camera) -> None:
        check_instance(camera, "camera", Camera)
        self.control.look_from(camera)
        self._changed()

    # -- frames ---------------------------------------------------------------------

    def draw(self) -> None:
        """Draw one frame into the canvas's current texture."""
        width, height = self.canvas.get_physical_size()
        if width < 1 or height < 1:
            return  # minimised: nothing to draw into
        texture = self.context.get_current_texture()
        # Sized by the texture itself: during rapid resizes the canvas may report a
        # size one event ahead of or behind the surface.
        self._prepare(*texture.size[:2])
        view = texture.create_view(label="live view frame")
        pending, self._pending = self._pending, []
        for i, step in enumerate(pending):
            if step == "save":  # the window's F12: the frame as it was when pressed
                self._save(texture, view)
            elif i + 1 == len(pending) or pending[i + 1] == "save":  # the last of a run
                self._move_sun(step)
        if any(step != "save" for step in pending):  # the sky is there: the title says so
            self._note = f"sun {self.sun_elevation:g} deg"
            self._update_mode()
        self.renderer.render(view)
        self.frames_drawn += 1
        self.clock.advance()

    def snapshot(self, size=None):
        """The frame as the canvas shows it now, as a ``Picture`` (HxWx4 uint8): drawn
        offscreen through the same renderer, so it works where no frontend shows the
        canvas (a headless kernel, CI). ``size``: (width, height), else the canvas's."""
        from ..gpu.offscreen import OffscreenTarget, check_size
        from .picture import as_picture

        if size is None:
            size = self.canvas.get_physical_size()
            if min(size) < 2:  # a widget no frontend has laid out yet is 1 x 1
                size = self._size_asked
        width, height = check_size(size, self.device)
        if "save" not in self._pending:  # else the next frame does all, in order
            if self._pending:
                self._move_sun(self._pending[-1])
            self._pending = []
        target = self._snapshot_target
        if target is None or target.size != (width, height):  # kept while the size stays
            target = OffscreenTarget(self.device, width, height, self.renderer.color_format)
            self._snapshot_target = target
        self._prepare(width, height)
        encoder = self.device.create_command_encoder(label="snapshot encoder")
        self.renderer.encode(encoder, target.view)
        target.encode_copy(encoder)
        self.device.queue.submit([encoder.finish()])
        image = target.read()
        if self.renderer.color_format.startswith("bgra"):
            image = image[..., [2, 1, 0, 3]]
        return as_picture(image)

    def _prepare(self, width: int, height: int) -> None:
        """Size the renderer and write this frame's uniforms."""
        time = check_time(self.clock.seconds())
        self.renderer.resize(width, height)
        self.renderer.update(self.control.camera(time), time, self._material)

    def _save(self, texture, view) -> None:
        """A "save" step: the window draws the frame and writes it (outputs/window.py)."""

    def _move_sun(self, elevation: float) -> None:
        if elevation != self.sun_elevation:
            model = self.renderer.plan.cubemap.atmosphere.model
            self.renderer.move_sun(elevation, model.sun_azimuth)
            self.sky_bakes += 1

    def _ask_sun(self, action: str) -> None:
        """A sun key: the sun asked one step further, or a word why it does not move."""
        if self.renderer.atmosphere is None:
            self._note = 'no sun to move: only an atmosphere\'s ([sky] model = "atmosphere")'
            return
        if self.renderer.sun_path is not None:  # from where its path has it now
            self._sun_asked = self.sun_elevation
        elevation = stepped_elevation(self._sun_asked, action)
        if elevation == self._sun_asked:
            self._note = f"sun {elevation:g} deg, its {'highest' if elevation > 0 else 'lowest'}"
            return
        self._ask_sun_at(elevation)

    def _ask_sun_at(self, elevation: float) -> None:
        # A sun moved by hand leaves its path (a scene's sun_path_to): it stays put.
        self.renderer.sun_path = None
        self._sun_asked = elevation
        self._pending.append(elevation)
        self._note = f"sun {elevation:g} deg · sky: updating"
        self._changed()

    def animated(self) -> bool:
        """True when frames differ over time: something moves and time runs.

        The plan of the scene as shown (the chosen metal on every sphere) answers.
        """
        scene = self.renderer.scene
        if self._material is not None:
            scene = scene.with_material(self._material)
        moving = not make_plan(scene, self.renderer.settings, moving_sun=True).static
        return moving and not self.clock.paused

    def _update_mode(self) -> None:
        # A still scene (fixed camera and metals) is drawn on demand: on resize, on
        # input, never continuously.
        self.update_mode = "continuous" if self.animated() else "ondemand"
        self.canvas.set_update_mode(self.update_mode, max_fps=60)

    def _changed(self) -> None:
        self._update_mode()
        self.canvas.request_draw()

    # -- the user's input -----------------------------------------------------------

    def _on_key(self, event) -> None:
        key = str(event.get("key", ""))
        action = KEYS.get(key.lower() if len(key) == 1 else key, "")
        if action.startswith("metal "):
            self._material = action.removeprefix("metal ")
        elif action == "pause":
            self.clock.toggle_pause()
        elif action == "reset camera":
            self.control.reset()
        elif action.startswith("sun "):
            self._ask_sun(action)
        self._changed()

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

    # -- where it shows -------------------------------------------------------------

    def _repr_mimebundle_(self, include=None, exclude=None):
        """In a notebook, the view is its canvas's widget, with the frame as a PNG
        beside it: what a notebook shows where no widget can run (a saved notebook on
        a page, nbconvert, a headless kernel's output)."""
        show = getattr(self.canvas, "_repr_mimebundle_", None)
        shown = (show(include=include, exclude=exclude) if show else None) or {}
        # IPython's protocol: a bundle, or (bundle, metadata) as ipywidgets return it.
        bundle, metadata = shown if isinstance(shown, tuple) else (shown, {})
        bundle = {**bundle, "image/png": self.snapshot()._repr_png_()}
        bundle.setdefault("text/plain", repr(self))
        return bundle, metadata

    def __repr__(self) -> str:
        width, height = self._size_asked
        sun = f", sun {self.sun_elevation:g} deg" if self.renderer.atmosphere else ""
        state = ", paused" if self.paused else ""
        return f"<LiveView {width}x{height} at {self.time:.2f} s{sun}{state}>"

    def run(self) -> None:
        """Run the window's event loop until it is closed (a view ``show`` made in a
        script); in a notebook the kernel's loop runs the widget already."""
        loop = getattr(self, "_loop", None)
        if loop is None:
            raise ValueError("run() is for a view made by show(): run your canvas's own loop")
        if type(self.canvas).__module__.endswith(".offscreen"):
            raise ValueError(
                "no display and no notebook to show the view in: use view.snapshot(), or "
                "run it in a desktop session, under xvfb-run, or in Jupyter"
            )
        loop.run()


def _in_a_notebook() -> bool:
    """True inside a Jupyter kernel (a notebook, JupyterLab, VS Code's)."""
    ipython = sys.modules.get("IPython")
    shell = ipython.get_ipython() if ipython is not None else None
    return shell is not None and shell.has_trait("kernel")


def show(scene: Scene | None = None, size=(640, 480), settings=None, material=None):
    """Show ``scene`` live (None: the seed's) and return its ``LiveView``: a widget in a
    notebook (the cell's value shows it), a window in a script (``view.run()`` runs it
    until it is closed), an offscreen canvas where there is neither (``view.snapshot()``
    draws all the same)."""
    from ..gpu.offscreen import check_size
    from .window import NoDisplayError, check_display

    scene = SEED_SCENE if scene is None else scene
    check_instance(scene, "scene", Scene)
    width, height = check_size(size, get_device())
    if _in_a_notebook():
        import rendercanvas.auto as backend
    else:
        try:
            check_display()  # glfw without a display aborts the process: asked first
        except NoDisplayError:
            import rendercanvas.offscreen as backend
        else:
            import rendercanvas.glfw as backend
    canvas = backend.RenderCanvas(size=(width, height), title="wgpu-skybox")
    view = LiveView(canvas, scene, settings, material)
    view._size_asked, view._loop = (width, height), backend.loop
    return view
