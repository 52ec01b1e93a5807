"""The browser version: the same WGSL on Chromium's WebGPU (Dawn on SwiftShader).

The page's pixels are compared with the desktop's (wgpu-native on lavapipe) frame for
frame, its baked sky with the numpy bake, its camera and metal maths with the Python
code's, and its controls are driven with real key, mouse and wheel input.
"""

from __future__ import annotations

import base64
import json
import math
import os
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from dataclasses import replace

import numpy as np
import pytest
from PIL import Image

from wgpu_skybox import PRESETS, QUALITY_PRESETS, RenderSettings, load_scene
from wgpu_skybox import render as render_frame
from wgpu_skybox.model.camera import perspective
from wgpu_skybox.model.controls import OrbitControl
from wgpu_skybox.model.materials import material_at
from wgpu_skybox.model.scene import SEED_SCENE
from wgpu_skybox.model.settings import SEED_SETTINGS
from wgpu_skybox.web.site import PAGE_FILES, site_data, write_site

from helpers import IN_CI, REPO
from helpers.browser import launch, open_page, ready, serving, snapshot
from helpers.processes import disk_full_after, run_cli

# The example scenes the page draws: those with the procedural sky (or none).
SCENES = [path for path in sorted((REPO / "docs" / "scenes").glob("*.toml"))]
# The page against the desktop, in 8-bit levels over every channel of every pixel.
MEAN_LEVELS, P99_LEVELS = 0.5, 2.0
# At the scene files' default quality ("fine") the edges are antialiased: a pixel an edge
# crosses takes its covered share, continuous in where the edge lies, and SwiftShader
# and lavapipe interpolate positions a little differently. Measured on the example
# scenes: mean 0.08-0.25, p99 3-4, the differences on the cells' and silhouettes' edges
# (on the floor of noon.toml p99 7 with the filtered checker, 1 with the sharp one).
FINE_P99_LEVELS = 4.0


def render(*args, settings=SEED_SETTINGS, **kwargs):
    """The desktop's frame, with the seed's preset unless told: the preset site() gives
    the page by default, so that a comparison is of one preset on both sides."""
    return render_frame(*args, settings=settings, **kwargs)


@pytest.fixture
def site(tmp_path):
    """Write a site and serve it: ``site(scene, settings)`` gives the server."""
    servers = []

    def make(scene=SEED_SCENE, settings=SEED_SETTINGS, folder="site"):
        path = write_site(tmp_path / folder, scene, settings)
        context = serving(path)
        server = context.__enter__()
        servers.append(context)
        server.folder = path
        return server

    yield make
    for context in servers:
        context.__exit__(None, None, None)


def _page(browser, server, **options):
    page, log = open_page(browser, server.url, **options)
    info = ready(page)
    assert info["adapter"], info
    return page, log


def _check_clean(log, server):
    assert not log.errors, log.errors
    assert not log.console_errors(), log.console_errors()
    foreign = [url for url in log.requests if not url.startswith(server.url)]
    assert not foreign, f"requests to other hosts: {foreign}"


def _compare(page_image, desktop_image, name, p99_levels=P99_LEVELS):
    diff = np.abs(page_image[..., :3].astype(int) - desktop_image[..., :3].astype(int))
    mean, p99 = float(diff.mean()), float(np.percentile(diff, 99))
    assert mean <= MEAN_LEVELS and p99 <= p99_levels, (
        f"{name}: the page differs from the desktop by mean {mean:.3f} levels "
        f"(allowed {MEAN_LEVELS}), p99 {p99} (allowed {p99_levels}), max {diff.max()}"
    )
    return mean, p99


# -- pixels -------------------------------------------------------------------------


def test_the_scene_mounted_in_a_page_of_one_s_own_matches_the_desktop(browser, site):
    """embed.html: mount(canvas, "scene.json") draws the scene into a canvas of the page's
    own, sized by the page's layout (16:9 in its column, not the window), beside the
    page's text; its snapshot is the desktop's frame; keys reach it only once it has the
    focus, so the page's own input keeps its keys."""
    server = site()
    page, log = open_page(browser, server.url + "embed.html", width=800, height=700)
    info = page.evaluate("window.embedded.then((sky) => ({ adapter: sky.adapter }))")
    assert info["adapter"], info
    assert "A sky in a page of your own" in page.inner_text("h1")
    size = page.evaluate(
        "() => { const c = document.getElementById('sky'); const r = c.getBoundingClientRect();"
        " return [c.width, c.height, r.width, r.height, window.innerWidth]; }"
    )
    width, height, css_width, css_height, window_width = size
    assert (width, height) == (round(css_width), round(css_height)) and css_width < window_width
    assert abs(width / height - 16 / 9) < 0.01, size
    snap = page.evaluate(
        "(o) => window.embedded.then((sky) => sky.snapshot(o))",
        {"frame": 60, "width": 320, "height": 240},
    )
    image = np.frombuffer(base64.b64decode(snap["rgba"]), np.uint8).reshape(240, 320, 4)
    _compare(image, render(time=1.0, size=(320, 240), settings=SEED_SETTINGS), "embedded")
    material = "window.embedded.then((sky) => sky.state().material)"
    page.click("#notes")
    page.keyboard.press("2")
    assert page.evaluate(material) is None  # the page's input took it
    assert page.input_value("#notes") == "2"
    page.click("#sky")
    page.keyboard.press("2")
    assert page.evaluate(material) == "gold"
    caption = page.inner_text("#caption")
    assert caption.startswith("wgpu-skybox") and "gold" in caption  # its status line
    _check_clean(log, server)


def test_mount_says_what_is_wrong(browser, site):
    """A scene that is not there, and something that is not a canvas: a PageError
    saying what to do, and a TypeError naming what was given."""
    server = site()
    page, log = open_page(browser, server.url + "embed.html", width=400, height=300)
    page.evaluate("window.embedded")
    said = page.evaluate(
        "() => import('./mount.js').then(async ({ mount }) => {"
        " const c = document.createElement('canvas'); document.body.append(c);"
        " const missing = await mount(c, 'elsewhere/scene.json').catch((e) => e.message);"
        " const wrong = await mount(document.body).catch((e) => `${e.name}: ${e.message}`);"
        " return [missing, wrong]; })"
    )
    assert said[0].startswith("scene.json could not be loaded (HTTP 404)"), said
    assert said[1].startswith("TypeError: mount needs a <canvas> element"), said


@pytest.mark.parametrize("frame", [0, 60, 634])
def test_seed_frames_match_the_desktop(browser, site, frame):
    server = site()
    page, log = _page(browser, server)
    image = snapshot(page, frame, 640, 480)
    assert (image[..., 3] == 255).all()
    desktop = render(time=frame / 60, size=(640, 480))
    _compare(image, desktop, f"seed frame {frame}")
    _check_clean(log, server)


@pytest.mark.parametrize("path", SCENES, ids=lambda p: p.stem)
def test_example_scenes_match_the_desktop(browser, site, path):
    scene = load_scene(path)
    server = site(scene)
    page, log = _page(browser, server)
    image = snapshot(page, 90, 320, 240)
    desktop = render(time=1.5, size=(320, 240), scene=scene)
    _compare(image, desktop, path.stem)
    _check_clean(log, server)


@pytest.mark.parametrize("path", SCENES, ids=lambda p: p.stem)
def test_example_scenes_at_their_default_quality_match_the_desktop(browser, site, path):
    """What `web --scene` serves: the scene's own default quality on both sides."""
    scene = load_scene(path)
    server = site(scene, None)
    page, log = _page(browser, server)
    image = snapshot(page, 90, 320, 240)
    desktop = render(time=1.5, size=(320, 240), scene=scene, settings=None)
    _compare(image, desktop, f"{path.stem} (default quality)", FINE_P99_LEVELS)
    _check_clean(log, server)


@pytest.mark.parametrize(
    "settings",
    [
        RenderSettings(msaa=4, sphere="analytic"),
        RenderSettings(sky="analytic", sphere="mesh", sphere_bands=16, sphere_segments=24),
        RenderSettings(texel_format="rgba16float", quantize="round"),
        QUALITY_PRESETS["fine"],
        RenderSettings(
            sky="analytic",
            sun_edge="coverage",
            checker="filtered",
            msaa=4,
            msaa_shading="pixel",
            edges="analytic",
            sphere="analytic",
        ),
    ],
    ids=["msaa4-raycast", "analytic-sky", "half-float-cube", "fine", "analytic-everything"],
)
def test_quality_settings_match_the_desktop(browser, site, settings):
    server = site(settings=settings)
    page, log = _page(browser, server)
    image = snapshot(page, 200, 320, 240)
    desktop = render(time=200 / 60, size=(320, 240), settings=settings)
    _compare(image, desktop, str(settings))
    _check_clean(log, server)


def test_the_baked_sky_matches_the_numpy_bake(browser, site):
    from wgpu_skybox import bake_faces

    server = site()
    page, _ = _page(browser, server)
    faces = page.evaluate("window.skybox.faces()")
    size = SEED_SCENE.sky.face_size
    assert (faces["size"], faces["format"]) == (size, "rgba8unorm")
    gpu = np.frombuffer(base64.b64decode(faces["data"]), np.uint8).reshape(6, size, size, 4)
    cpu = bake_faces(size, SEED_SCENE.sky.sun)
    diff = np.abs(gpu.astype(int) - cpu.astype(int))
    assert diff.max() <= 1, f"max {diff.max()} levels, {np.count_nonzero(diff)} texels differ"
    # Not trivially equal: the faces hold the whole range of the sky's colours.
    assert len(np.unique(gpu.reshape(-1, 4), axis=0)) > 1000


# -- maths --------------------------------------------------------------------------


def _python_state(scene, frame, aspect):
    time_ = frame / 60
    camera = scene.camera.at(time_)
    projection = perspective(camera.fov, aspect, camera.near, camera.far)
    order = [s for s in scene.spheres if s.reflects == "sky"]
    order += [s for s in scene.spheres if s.reflects == "scene"]
    return {
        "eye": np.array(camera.eye),
        "viewProj": projection @ camera.view(),
        "skyViewProj": projection @ camera.sky_view(),
        # A diffuse sphere's instance: its albedo and a reflectivity of -1 (sphere.wgsl).
        "materials": np.array(
            [(*s.albedo, -1.0) if s.diffuse else material_at(s.material, time_) for s in order]
        ),
    }


@pytest.mark.parametrize("path", [None, *SCENES], ids=lambda p: "default" if p is None else p.stem)
def test_page_maths_match_python_over_100_frames(browser, site, path):
    scene = SEED_SCENE if path is None else load_scene(path)
    server = site(scene)
    page, _ = _page(browser, server)
    frames = [37 * k for k in range(100)]  # over 61 s: the orbit and the metal cycle
    states = page.evaluate("(frames) => frames.map((f) => window.skybox.state(f, 16 / 9))", frames)
    worst = 0.0
    for frame, state in zip(frames, states):
        expected = _python_state(scene, frame, 16 / 9)
        for key in ("eye", "materials"):  # no materials in a scene without spheres
            difference = np.abs(np.array(state[key]) - np.array(expected[key]))
            worst = max(worst, difference.max(initial=0.0))
        for key in ("viewProj", "skyViewProj"):
            got = np.array(state[key]).reshape(4, 4)
            worst = max(worst, np.abs(got - expected[key]).max())
    assert worst <= 1e-6, f"the page's maths differ from Python's by {worst}"


def test_scene_json_carries_the_depth_rule_of_each_pass():
    """The page builds its pipelines from scene.json alone: the depth rule of section 6
    (the sky last at depth 1.0 with less-equal and no writes; the scene with less and
    writes) and every draw must be there."""
    data = json.loads(json.dumps(site_data(SEED_SCENE, SEED_SETTINGS)))
    states = {p["name"]: p["pipeline_state"] for p in data["plan"]["passes"]}
    assert states["skybox"]["depthStencil"] == {
        "format": "depth24plus",
        "depthWriteEnabled": False,
        "depthCompare": "less-equal",
    }
    for name in ("sphere", "floor"):
        assert states[name]["depthStencil"]["depthWriteEnabled"] is True
        assert states[name]["depthStencil"]["depthCompare"] == "less"
    draws = {p["name"]: p["draws"] for p in data["plan"]["passes"]}
    assert draws["skybox"] == [
        {"mesh": "skybox", "first": 0, "count": 1, "environment": "sky", "where": "everywhere"}
    ]


# -- the page as a user sees it ------------------------------------------------------


def _state(page):
    return page.evaluate("window.skybox.state()")


def _wait(page, predicate, what, timeout=10.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        state = _state(page)
        if predicate(state):
            return state
        time.sleep(0.05)
    raise AssertionError(f"timed out waiting for {what}: {_state(page)}")


def test_keys_pick_metals_pause_and_reset(browser, site):
    server = site()
    page, log = _page(browser, server)
    _wait(page, lambda s: s["drawn"] >= 2, "the first frames")
    page.keyboard.press("2")
    state = _wait(page, lambda s: s["material"] == "gold", "gold")
    assert np.allclose(state["materials"], [PRESETS["gold"]])
    page.keyboard.press("c")
    _wait(page, lambda s: s["material"] == "cycle", "the cycle")
    page.keyboard.press(" ")
    paused = _wait(page, lambda s: s["paused"], "the pause")
    time.sleep(0.4)
    assert _state(page)["frame"] == paused["frame"], "the clock ran while paused"
    assert "paused" in page.inner_text("#status")
    page.keyboard.press(" ")
    _wait(page, lambda s: s["frame"] > paused["frame"] + 2, "the clock to run again")
    _check_clean(log, server)


def test_drag_orbits_and_wheel_zooms_as_the_window_does(browser, site):
    server = site()
    page, log = _page(browser, server, width=400, height=300)
    page.keyboard.press(" ")  # paused: the scripted camera holds still
    start = _wait(page, lambda s: s["paused"], "the pause")
    control = OrbitControl(SEED_SCENE.camera)
    t = start["time"]
    page.mouse.move(200, 150)
    page.mouse.down()
    page.mouse.move(230, 140, steps=3)
    page.mouse.move(260, 160, steps=3)
    page.mouse.up()
    control.drag(30, -10, control.camera(t))
    control.drag(30, 20, control.camera(t))
    state = _wait(page, lambda s: s["eye"] != start["eye"], "the drag")
    assert np.abs(np.array(state["eye"]) - control.camera(t).eye).max() <= 1e-9
    page.mouse.wheel(0, 100)  # one notch down, towards the user: zoom out
    control.wheel(100)
    zoomed = _wait(page, lambda s: s["eye"] != state["eye"], "the wheel")
    assert np.abs(np.array(zoomed["eye"]) - control.camera(t).eye).max() <= 1e-9
    distance = np.linalg.norm(np.subtract(zoomed["eye"], zoomed["target"]))
    before = np.linalg.norm(np.subtract(state["eye"], state["target"]))
    assert math.isclose(distance / before, 1.1, rel_tol=1e-9)
    page.keyboard.press("r")
    scripted = SEED_SCENE.camera.at(t).eye
    reset = _wait(page, lambda s: np.allclose(s["eye"], scripted), "the reset")
    assert np.allclose(reset["eye"], scripted, atol=1e-12)
    _check_clean(log, server)


def test_the_canvas_follows_the_window_and_its_pixel_ratio(browser, site):
    server = site()
    page, _ = _page(browser, server, width=200, height=150, scale=2)
    _wait(page, lambda s: s["canvas"] == [400, 300], "a 400x300 canvas at ratio 2")
    page.set_viewport_size({"width": 300, "height": 100})
    _wait(page, lambda s: s["canvas"] == [600, 200], "the canvas to follow the resize")


def test_a_still_scene_draws_on_demand_and_a_moving_one_shows_its_rate(browser, site):
    still = site(load_scene(REPO / "docs" / "scenes" / "still-life.toml"), folder="still")
    page, log = _page(browser, still)
    first = _wait(page, lambda s: s["drawn"] >= 1, "the first frame")
    time.sleep(0.6)
    assert not first["animated"]
    assert _state(page)["drawn"] <= 2, "a still scene kept drawing"
    assert "on demand" in page.inner_text("#status")
    page.keyboard.press("c")  # the metal cycle: now it moves
    _wait(page, lambda s: s["drawn"] >= 10, "frames of the cycle")
    _check_clean(log, still)

    moving = site(folder="moving")
    page, _ = _page(browser, moving)
    _wait(page, lambda s: s["drawn"] >= 5, "frames of the seed")
    time.sleep(1.2)  # the rate is shown once a second
    assert " fps" in page.inner_text("#status")


# -- failures the page explains ----------------------------------------------------------


def _failure(page):
    with pytest.raises(Exception) as rejected:
        ready(page)
    shown = page.inner_text("#message-text")
    assert shown and shown in str(rejected.value)
    assert page.evaluate("document.body.classList.contains('failed')")
    assert not page.is_visible("canvas")
    return shown


def test_without_webgpu_the_page_says_so(playwright, site):
    server = site()
    chromium = launch(playwright, webgpu=False)  # Chromium's own switch: no adapter
    try:
        page, log = open_page(chromium, server.url)
        assert "no GPU adapter" in _failure(page)
        page = chromium.new_page()
        page.add_init_script("delete Navigator.prototype.gpu")  # a browser without the API
        page.goto(server.url)
        assert "This browser has no WebGPU" in _failure(page)
    finally:
        chromium.close()


def test_a_refused_device_is_explained(browser, site):
    server = site()
    page = browser.new_page()
    page.add_init_script(
        "GPUAdapter.prototype.requestDevice = () => Promise.reject(new Error('refused here'))"
    )
    page.goto(server.url)
    shown = _failure(page)
    assert "device could not be created" in shown and "refused here" in shown


def test_a_shader_that_does_not_compile_is_explained(browser, site):
    server = site()
    floor = server.folder / "shaders" / "floor.wgsl"
    floor.write_text(floor.read_text() + "\nfn broken( {\n")
    page, _ = open_page(browser, server.url)
    shown = _failure(page)
    assert "does not compile" in shown and "floor" in shown


def test_a_damaged_scene_json_is_explained(browser, site):
    server = site()
    (server.folder / "scene.json").write_text('{"format": 1, "scene": ')
    page, _ = open_page(browser, server.url)
    assert "scene.json is not valid JSON" in _failure(page)


# -- the commands ------------------------------------------------------------------------


def test_web_writes_a_site_and_replaces_only_its_own(tmp_path):
    out = tmp_path / "site"
    result = run_cli("web", out, "--msaa", "4")
    assert result.returncode == 0, result.stderr
    assert sorted(p.name for p in out.iterdir()) == [
        ".wgpu-skybox-site",  # the marker: what wgpu-skybox wrote there
        "compute.js",  # the page's ES modules, skybox.js the entry
        "embed.html",  # an example page that embeds the scene (mount.js)
        "errors.js",
        "gpu.js",
        "index.html",
        "maths.js",
        "mirrors.js",
        "mount.js",
        "packing.js",
        "page.js",
        "renderer.js",
        "resources.js",
        "scene.js",
        "scene.json",
        "shaders",
        "skybox.js",
    ]
    for name in PAGE_FILES:
        assert (out / name).read_bytes() == (REPO / "wgpu_skybox/web/page" / name).read_bytes()
    for shader in (REPO / "shaders").glob("*.wgsl"):
        assert (out / "shaders" / shader.name).read_bytes() == shader.read_bytes()
    assert json.loads((out / "scene.json").read_text())["settings"]["msaa"] == 4
    again = run_cli("web", out)  # a site of ours is replaced
    assert again.returncode == 0, again.stderr
    assert json.loads((out / "scene.json").read_text())["settings"]["msaa"] == 1
    assert [p.name for p in tmp_path.iterdir()] == ["site"], "staging folders were left"

    other = tmp_path / "photos"
    other.mkdir()
    (other / "holiday.jpg").write_bytes(b"precious")
    refused = run_cli("web", other)
    assert refused.returncode == 2
    assert refused.stderr.count("\n") == 1 and "error: the folder" in refused.stderr
    assert [p.name for p in other.iterdir()] == ["holiday.jpg"]
    assert (other / "holiday.jpg").read_bytes() == b"precious"


def test_a_full_disk_leaves_the_earlier_site(tmp_path):
    out = tmp_path / "site"
    assert run_cli("web", out, "--msaa", "4").returncode == 0
    before = {p.relative_to(out): p.read_bytes() for p in out.rglob("*") if p.is_file()}
    result = subprocess.run(
        [sys.executable, "-m", "wgpu_skybox", "web", str(out), "--sphere", "mesh"],
        capture_output=True,
        text=True,
        # With the sphere's mesh in it, scene.json is larger than that.
        preexec_fn=disk_full_after(64 * 1024),
        timeout=60,
    )
    assert result.returncode == 2, result
    assert "File too large" in result.stderr and f"{out}/scene.json" in result.stderr
    assert "Traceback" not in result.stderr
    after = {p.relative_to(out): p.read_bytes() for p in out.rglob("*") if p.is_file()}
    assert after == before, "the earlier site changed"
    assert [p.name for p in tmp_path.iterdir()] == ["site"], "staging folders were left"


def test_the_snapshot_hook_refuses_bad_sizes(browser, site):
    server = site()
    page, _ = _page(browser, server)
    for options, words in (
        ({"width": 0, "height": 10}, "width must be a whole number"),
        ({"width": 10.5, "height": 10}, "width must be a whole number"),
        ({"width": 10, "height": 10**6}, "height must be a whole number"),
        ({"frame": -1}, "frame must be a whole number"),
    ):
        with pytest.raises(Exception, match=words):
            page.evaluate("(o) => window.skybox.snapshot(o)", options)
    assert snapshot(page, 0, 8, 6).shape == (6, 8, 4)  # and the page still draws


@pytest.mark.parametrize(
    "args, message",
    [
        (["web", "/nonexistent/folder/site"], "does not exist"),
        (["web", "FILE"], "not a folder"),
        (["web", "OUT", "--bake", "cpu"], "unrecognized arguments"),
        (["web", "OUT", "--scene", "/dev/zero"], "regular file"),
        (["serve", "--port", "70000"], "0 .. 65535"),
    ],
)
def test_bad_web_input_is_exit_2(tmp_path, args, message):
    file = tmp_path / "file.txt"
    file.write_text("mine")
    args = [str(file) if a == "FILE" else str(tmp_path / "out") if a == "OUT" else a for a in args]
    result = run_cli(*args, timeout=30)
    assert result.returncode == 2, result
    assert message in result.stderr and "Traceback" not in result.stderr
    assert file.read_text() == "mine"


def _start_serve(*args, tmp):
    process = subprocess.Popen(
        [sys.executable, "-m", "wgpu_skybox", "serve", *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, "TMPDIR": str(tmp)},  # where its temporary site goes
    )
    line = process.stdout.readline()
    return process, line


@pytest.mark.parametrize("stop", [signal.SIGINT, signal.SIGTERM])
def test_serve_serves_on_loopback_and_stops_cleanly(tmp_path, stop):
    process, line = _start_serve("--port", "0", tmp=tmp_path)
    try:
        assert line.startswith("serving the scene at http://127.0.0.1:"), line
        url = line.split()[4]
        with urllib.request.urlopen(url + "scene.json", timeout=10) as response:
            data = json.loads(response.read())
            assert response.headers["Cache-Control"] == "no-store"
        assert data["generator"] == "wgpu-skybox"
        with urllib.request.urlopen(url + "skybox.js", timeout=10) as response:
            assert response.headers["Content-Type"].startswith("text/javascript")
        port = int(url.rsplit(":", 1)[1].strip("/"))
        # Bound to the loopback address only.
        with socket.socket() as probe:
            address = socket.gethostbyname(socket.gethostname())
            if address != "127.0.0.1":
                assert probe.connect_ex((address, port)) != 0
        folders = list(tmp_path.glob("wgpu-skybox-site-*"))
        assert len(folders) == 1, "the site's temporary folder"
    finally:
        process.send_signal(stop)
        out, err = process.communicate(timeout=20)
    assert process.returncode == 0, err
    assert "Traceback" not in err
    assert not list(tmp_path.iterdir()), "the temporary site was left behind"


def test_serve_on_a_port_in_use_is_exit_2():
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        result = run_cli("serve", "--port", port, timeout=30)
    assert result.returncode == 2
    assert f"port {port} is in use" in result.stderr and "Traceback" not in result.stderr


@pytest.fixture(scope="module")
def sky_images(tmp_path_factory):
    """An 8-bit set of faces, an 8-bit cross and panorama, and an HDR panorama."""
    import OpenEXR

    from wgpu_skybox.skies.images import faces_to_cross, panorama_directions

    folder = tmp_path_factory.mktemp("web-skies")
    d = panorama_directions(256, 128)
    up = 0.5 + 0.5 * d[..., 1]
    hdr = np.stack([0.05 + 5 * up**3, 0.1 + 2 * (0.5 + 0.5 * d[..., 0]) ** 2, 0.2 + up], -1)
    with OpenEXR.File(
        {"compression": OpenEXR.ZIP_COMPRESSION}, {"RGB": hdr.astype(np.float32)}
    ) as f:
        f.write(str(folder / "sky.exr"))
    ldr = np.clip(np.rint(255 * hdr / 5.3), 0, 255).astype(np.uint8)
    Image.fromarray(ldr).save(folder / "pano.png")
    (folder / "faces").mkdir()
    y, x = np.mgrid[0:64, 0:64]
    faces = [
        np.stack([x * 4, y * 4, np.full_like(x, 40 * k)], -1).astype(np.uint8) for k in range(6)
    ]
    for name, face in zip(("px", "nx", "py", "ny", "pz", "nz"), faces):
        Image.fromarray(face).save(folder / "faces" / f"{name}.png")
    Image.fromarray(faces_to_cross(faces)).save(folder / "cross.png")
    return folder


@pytest.mark.parametrize(
    "sky, extra",
    [
        ("faces", {}),
        ("cross.png", {}),
        ("pano.png", {}),
        ("pano.png", {"rough": True}),
        ("sky.exr", {"tone_map": "aces"}),
        ("sky.exr", {"tone_map": "agx", "exposure": 0.6, "rough": True, "lit": True}),
        ("sky.exr", {"tone_map": "neutral", "color": "seed"}),
        (None, {"lit": True, "color": "srgb"}),
    ],
    ids=[
        "faces",
        "cross",
        "panorama",
        "panorama-rough",
        "hdr",
        "hdr-agx-rough-lit",
        "hdr-seed",
        "seed-lit",
    ],
)
def test_every_kind_of_sky_matches_the_desktop(browser, site, sky_images, sky, extra):
    """Image skies (converted on the GPU by the same WGSL), HDR with each colour rule,
    rough metals and diffuse light: the page draws every scene the desktop draws."""
    from wgpu_skybox import Floor, Scene, Sky, Sphere

    spheres = [
        Sphere(
            center=(-1.2, 1.0, 0.0), material="gold", roughness=0.4 if extra.get("rough") else 0.0
        )
    ]
    floor = Floor(lit="sky") if extra.get("lit") else Floor()
    if extra.get("lit"):
        spheres.append(
            Sphere(center=(1.4, 0.9, 0.3), radius=0.9, material="diffuse", albedo=(0.7, 0.7, 0.7))
        )
    if sky is None:
        made = Sky()
    else:
        hdr = {k: extra[k] for k in ("tone_map", "exposure") if k in extra}
        path = sky_images / sky
        made = Sky(faces=str(path), **hdr) if sky == "faces" else Sky(image=str(path), **hdr)
    scene = Scene(sky=made, spheres=tuple(spheres), floor=floor, color=extra.get("color"))
    server = site(scene)
    page, log = _page(browser, server)
    image = snapshot(page, 90, 320, 240)
    desktop = render(time=1.5, size=(320, 240), scene=scene)
    _compare(image, desktop, f"{sky} {extra}")
    _check_clean(log, server)


def test_the_wheel_carries_the_page(tmp_path):
    """The page's files are package data: an installed wheel can write a site."""
    from wgpu_skybox.web import site as web

    for name in web.PAGE_FILES:
        assert (web._PAGE_SOURCE / name).is_file()
    data = site_data(SEED_SCENE, replace(SEED_SETTINGS, bake="cpu"))
    assert data["plan"]["cubemap"]["bake"] == "gpu"  # the page always bakes on its GPU


def test_the_page_is_es_modules_of_at_most_400_lines():
    """The page split by concern, each module short enough to read whole; every module
    the page imports is one the site copies."""
    import re

    modules = [name for name in PAGE_FILES if name.endswith(".js")]
    for name in modules:
        text = (REPO / "wgpu_skybox/web/page" / name).read_text()
        assert text.count("\n") <= 400, f"{name}: {text.count(chr(10))} lines"
        for imported in re.findall(r'from "\./([\w-]+\.js)";', text):
            assert imported in modules, (name, imported)


def test_a_browser_that_never_draws_a_frame_is_told_so(browser, site):
    """Headed Chromium without a usable compositor never ran requestAnimationFrame and
    the page sat at "starting..." for ever: after 10 s it says what is wrong."""
    server = site()
    page = browser.new_page()
    page.add_init_script("window.requestAnimationFrame = () => 0")  # frames never come
    page.goto(server.url)
    started = time.monotonic()
    shown = _failure(page)
    assert "drew no frame in 10 s" in shown and "requestAnimationFrame" in shown
    assert time.monotonic() - started >= 9.5


def test_the_status_is_one_line_in_a_narrow_view_and_h_hides_it(browser, site):
    """At 320 pixels wide the status covered a quarter of the view."""
    server = site()
    page, _ = open_page(browser, server.url, width=320, height=240)
    ready(page)
    page.wait_for_function("document.getElementById('status').textContent.includes('fps')")
    box = page.locator("#status").bounding_box()
    line = page.evaluate(
        "parseFloat(getComputedStyle(document.getElementById('status')).lineHeight)"
    )
    assert box["height"] <= line + 10 and box["x"] + box["width"] <= 320
    for element in ("#status", "#help"):
        assert page.locator(element).bounding_box()["height"] <= line + 10
    # The seed's sky has no sun the keys move: the help line does not offer them.
    assert "sun" not in page.inner_text("#help") and "R reset" in page.inner_text("#help")
    page.keyboard.press("h")
    assert not page.is_visible("#status") and not page.is_visible("#help")
    page.keyboard.press("h")
    assert page.is_visible("#status")


@pytest.mark.window
def test_the_webgpu_canvas_in_a_headed_browser_shows_the_desktops_frame(
    playwright, site, display, tmp_path
):
    """The path a real browser takes: the frame presented through the WebGPU canvas
    (headed Chromium on Xvfb), read as the screen shows it, against the CLI's frame."""
    from wgpu_skybox import CameraRig, Scene

    from helpers.browser import launch_headed

    scene = Scene(camera=CameraRig(eye=(4.0, 2.2, 3.0)))  # still: the canvas holds one frame
    scene = scene.with_material("gold")
    server = site(scene)
    chromium = launch_headed(playwright, display)
    try:
        page, log = open_page(chromium, server.url, width=320, height=240)
        info = ready(page)
        assert info["presentation"] == "webgpu canvas", info
        page.wait_for_function("document.getElementById('status').textContent.includes('still')")
        page.keyboard.press("h")  # the status and help off the picture
        time.sleep(0.5)
        shot = np.asarray(Image.open(__import__("io").BytesIO(page.screenshot())).convert("RGB"))
    finally:
        chromium.close()
    desktop = render(time=0.0, size=(320, 240), scene=scene)
    _compare(shot, desktop, "the headed WebGPU canvas")
    _check_clean(log, server)


def test_the_page_passes_eslint():
    """The page's JavaScript under ESLint (eslint.config.mjs), as make lint runs it."""
    eslint = REPO / "tests" / ".node" / "node_modules" / ".bin" / "eslint"
    if not eslint.exists():
        if IN_CI:
            pytest.fail("CI=true and ESLint is missing (make test installs it with npm)")
        pytest.skip("ESLint is not installed: make test installs it (npm install eslint)")
    result = subprocess.run(
        [str(eslint), "--config", "eslint.config.mjs", "wgpu_skybox/web/page"],
        capture_output=True,
        text=True,
        cwd=REPO,
        timeout=120,
    )
    assert result.returncode == 0, result.stdout + result.stderr


def test_the_atmosphere_on_the_page_is_the_desktop_s_and_its_sun_keys_move_it(browser, site):
    """The same WGSL bakes the same sky on the browser's GPU from the plan's passes (its
    LUTs, its faces, the mips of a rough metal and the diffuse light); "." and ","
    move the sun by a degree, as in the window."""
    from wgpu_skybox import Floor, Scene, Sky, Sphere
    from wgpu_skybox.model.atmosphere import Atmosphere

    spheres = (
        Sphere(center=(-1.2, 1.0, 0.0), material="gold", roughness=0.3),
        Sphere(center=(1.4, 0.9, 0.3), radius=0.9, material="diffuse"),
    )
    sky = Sky(atmosphere=Atmosphere(sun_elevation=4.0, sun_azimuth=20.0), face_size=128)
    scene = Scene(sky=sky, spheres=spheres, floor=Floor(lit="sky"))
    server = site(scene)
    page, log = _page(browser, server)
    _compare(snapshot(page, 90, 320, 240), render(1.5, (320, 240), scene=scene), "atmosphere")
    _wait(page, lambda s: s["drawn"] >= 1, "the first frame")
    for _ in range(3):
        page.keyboard.press(".")
    # Each press bakes the sky again (and its mips and irradiance) on the browser's
    # software GPU: seconds apiece on a loaded machine.
    _wait(page, lambda s: s["sunElevation"] == 7.0, "the sun at 7 degrees", timeout=90)
    page.keyboard.press(",")
    _wait(page, lambda s: s["sunElevation"] == 6.0, "the sun back at 6 degrees", timeout=60)
    assert "sun 6°" in page.inner_text("#status")
    assert ", . sun" in page.inner_text("#help")
    moved = scene.with_sky(atmosphere=replace(sky.atmosphere, sun_elevation=6.0))
    _compare(snapshot(page, 90, 320, 240), render(1.5, (320, 240), scene=moved), "sun moved")
    _check_clean(log, server)


def test_a_sun_path_moves_the_page_s_sun_and_quick_keys_merge_into_one_move(browser, site):
    """The page follows a scene's sun path with its clock; a sun key takes the sun off
    it, and presses that come while the sky is made again merge into one move to the last
    sun asked, the status saying "sky: updating" meanwhile."""
    from wgpu_skybox import Scene, Sky
    from wgpu_skybox.model.atmosphere import Atmosphere

    path = {"sun_path_to": (20.0, 0.0), "sun_path_seconds": 2.0}
    sky = Sky(atmosphere=Atmosphere(sun_elevation=0.0, **path), face_size=64)
    scene = Scene(sky=sky, spheres=(), floor=None)
    assert site_data(scene)["plan"]["sun_path"] == [[0.0, 0.0], [20.0, 0.0], 2.0]
    server = site(scene)
    page, log = _page(browser, server)
    assert _state(page)["animated"]  # the sun moves: frames are drawn continuously
    _wait(page, lambda s: s["sunElevation"] > 0.0, "the sun on its path", timeout=60)
    page.keyboard.press(" ")  # paused: the clock, and so the path, hold
    page.evaluate(
        """() => {
        window.statuses = [];
        const status = document.getElementById("status");
        new MutationObserver(() => window.statuses.push(status.textContent)).observe(
          status, { childList: true, characterData: true, subtree: true });
      }"""
    )
    before = _wait(page, lambda s: not s["skyUpdating"], "the path's last move")
    for _ in range(5):
        page.keyboard.press(".")
    after = _wait(
        page,
        lambda s: (
            abs(s["sunElevation"] - before["sunElevation"] - 5) < 1e-9 and not s["skyUpdating"]
        ),
        "five degrees up",
        timeout=90,
    )
    assert 1 <= after["skyMoves"] - before["skyMoves"] < 5  # merged: fewer moves than keys
    assert any("sky: updating" in text for text in page.evaluate("() => window.statuses"))
    page.keyboard.press(" ")  # running again: off its path, the sun stays
    time.sleep(0.5)
    assert _state(page)["sunElevation"] == after["sunElevation"]
    _check_clean(log, server)


def test_auto_exposure_on_the_page_is_the_desktop_s_and_follows_the_sun(browser, site):
    """exposure = "auto" with no surface lit by the sky (a mirror, no floor): the
    irradiance is built for the tone map alone, which reads it on the browser's GPU from
    the same WGSL; a sun moved by "." exposes the frame anew there as on the desktop.
    At -2 degrees (exposure near 800): deeper in twilight the ground's radiance is a few
    half-float subnormals, which the two GPUs round apart by the exposure's thousands."""
    from wgpu_skybox import Scene, Sky, Sphere
    from wgpu_skybox.model.atmosphere import Atmosphere

    sky = Sky(atmosphere=Atmosphere(sun_elevation=-2.0), face_size=64)
    scene = Scene(sky=sky, spheres=(Sphere(material="chrome"),), floor=None)
    data = site_data(scene)
    tone = data["plan"]["passes"][-1]
    assert tone["pipeline_state"]["constants"]["auto_exposure"] == 1
    assert data["plan"]["lit"] == [] and data["plan"]["cubemap"]["irradiance"]
    server = site(scene)
    page, log = _page(browser, server)
    desktop = render(1.5, (320, 240), scene=scene)
    assert desktop[..., :3].mean() >= 20  # dusk, shown
    _compare(snapshot(page, 90, 320, 240), desktop, "auto exposure")
    _wait(page, lambda s: s["drawn"] >= 1, "the first frame")
    page.keyboard.press(",")
    _wait(page, lambda s: s["sunElevation"] == -3.0, "the sun at -3 degrees", timeout=90)
    moved = scene.with_sky(atmosphere=replace(sky.atmosphere, sun_elevation=-3.0))
    moved_frame = render(1.5, (320, 240), scene=moved)
    assert abs(moved_frame[..., :3].mean() - desktop[..., :3].mean()) < 10  # exposed anew
    _compare(snapshot(page, 90, 320, 240), moved_frame, "sun moved")
    _check_clean(log, server)


def _sky_in_view(face_size=256, **keys):
    """The physical sky ahead with its sun in view (10 degrees up, ahead along -Z), a
    mirror and a rough gold sphere (the sky's mips), on a floor lit by the sky."""
    from wgpu_skybox import CameraRig, Floor, Scene, Sky, Sphere
    from wgpu_skybox.model.atmosphere import Atmosphere

    spheres = (
        Sphere(center=(-1.2, 1.0, 0.0), material="chrome"),
        Sphere(center=(1.3, 0.9, 0.4), radius=0.9, material="gold", roughness=0.25),
    )
    sky = Sky(atmosphere=Atmosphere(sun_elevation=10.0, **keys), face_size=face_size)
    camera = CameraRig(eye=(0.0, 1.4, 5.6), target=(0.0, 1.9, -1.0), fov=75)
    return Scene(sky=sky, camera=camera, spheres=spheres, floor=Floor(lit="sky"))


@pytest.mark.parametrize("irradiance", [1e5, 1e7, 1e9])
def test_a_sky_past_half_float_range_matches_the_desktop(browser, site, irradiance):
    """The scene is drawn into rgba16float under the tone map: a float32 sky brighter
    than 65504 became infinity there, and the tone map made it NaN, black on the page
    (mean 254.8, 48.4 and 0 where the desktop shows 255). Both sides write at most the
    largest half float."""
    # Faces of 64: what overflowed was the frame target, whatever the cube's size. A
    # fixed exposure: "auto" would stop down for so bright a sun.
    scene = _sky_in_view(face_size=64, sun_irradiance=irradiance).with_sky(exposure=10.0)
    scene = replace(scene, dither=False)  # saturated is 255 exactly, not 255 dithered
    settings = RenderSettings(texel_format="rgba32float")
    server = site(scene, settings)
    page, log = _page(browser, server)
    image = snapshot(page, 0, 320, 240)
    desktop = render(time=0.0, size=(320, 240), scene=scene, settings=settings)
    _compare(image, desktop, f"sun_irradiance {irradiance:g}")
    # Light this bright saturates every pixel: a clamp cannot make any of them dark.
    assert (desktop[..., :3] == 255).all()
    dark = np.count_nonzero((image[..., :3] < 128).any(-1))
    assert dark == 0, f"{dark} pixels are dark on the page"
    _check_clean(log, server)


def _held_resources(page):
    """The textures and buffers the page holds, as its device counts them; the readback
    buffers in flight (a frame copied to the 2D canvas holds one for most of its time)
    are counted apart and left out."""
    live = page.evaluate("window.skybox.resources()")
    assert live["readbacks"] in (0, 1), f"{live['readbacks']} readbacks in flight at once"
    return {kind: live[kind] for kind in ("textures", "buffers")}


def test_a_sun_move_frees_the_mips_and_buffers_it_replaces(browser, site):
    """Each move made a new mip chain (and the prefilter's and irradiance's buffers)
    and kept the old: the page's live textures and buffers, counted where its device
    makes and destroys them, are the same after moves as before. The probe of a sphere
    that reflects the scene, drawn before the moves, sees the moved sun too."""
    from wgpu_skybox import Sphere

    scene = _sky_in_view(face_size=64)
    probed = Sphere(center=(0.0, 1.6, 2.0), radius=0.8, material="chrome", reflects="scene")
    scene = replace(scene, spheres=(*scene.spheres, probed))
    server = site(scene)
    page, log = _page(browser, server)
    _compare(snapshot(page, 0, 320, 240), render(0.0, (320, 240), scene=scene), "sun at 10")
    _wait(page, lambda s: s["drawn"] >= 1, "the first frame")
    before = _held_resources(page)
    assert before["textures"] > 0 and before["buffers"] > 0, before
    for _ in range(6):
        page.keyboard.press(".")
    _wait(page, lambda s: s["sunElevation"] == 16.0, "the sun at 16 degrees", timeout=120)
    page.keyboard.press(",")
    _wait(page, lambda s: s["sunElevation"] == 15.0, "the sun at 15 degrees", timeout=60)
    drawn = _state(page)["drawn"]
    _wait(page, lambda s: s["drawn"] > drawn, "a frame after the moves")
    after = _held_resources(page)
    assert after == before, f"live after the moves {after}, before {before}"
    moved = scene.with_sky(atmosphere=replace(scene.sky.atmosphere, sun_elevation=15.0))
    _compare(snapshot(page, 0, 320, 240), render(0.0, (320, 240), scene=moved), "sun moved")
    _check_clean(log, server)


# At face 16 the disc's share of a texel was counted on 256 x 256 points: 65,536 loop
# iterations, past the 65,535 that lavapipe (the desktop's llvmpipe) runs in one
# invocation before it ends the loop silently. The desktop then lost a quarter of the
# disc in one texel (111 of 151 points) while the page (SwiftShader) had it all: the
# floor lit by the sky and the rough metal differed by mean 2.4-5.6 levels. The count
# now stays under 64 x 64 (atmosphere_sky.wgsl, MAX_DISC_SUBSAMPLES).
@pytest.mark.parametrize(
    "keys",
    [
        {"effects": ("sun_disc",)},
        {"altitude": 1e7, "ground_albedo": 0.5},
        {"atmosphere_height": 1.0, "planet_radius": 1e9},
    ],
    ids=["sun-disc-only", "from-space-albedo", "1-m-atmosphere-large-planet"],
)
def test_the_physical_sky_at_face_16_matches_the_desktop(browser, site, keys):
    scene = _sky_in_view(face_size=16, **keys)
    if "altitude" in keys:  # from space: the planet lies below the eye
        scene = replace(scene, camera=replace(scene.camera, target=(0.0, -3.0, -1.0)))
    server = site(scene)
    page, log = _page(browser, server)
    _compare(snapshot(page, 0, 320, 240), render(0.0, (320, 240), scene=scene), str(keys))
    _check_clean(log, server)
