"""Driving the web page in Debian's headless Chromium through Playwright for Python.

Playwright cannot download browsers here, so it launches the system's ``chromium``.
WebGPU needs ``--enable-unsafe-webgpu`` and ``--enable-features=Vulkan`` (the adapter
is SwiftShader); the other flags stop Chromium's background connections, which this
machine's closed network refuses.
"""

from __future__ import annotations

import base64
import shutil
import threading
from contextlib import contextmanager
from dataclasses import dataclass, field

import numpy as np

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
QUIET_FLAGS = [
    "--no-sandbox",  # the tests may run as root
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--disable-default-apps",
    "--metrics-recording-only",
]
WEBGPU_FLAGS = ["--enable-unsafe-webgpu", "--enable-features=Vulkan"]


@dataclass
class PageLog:
    """What a page did: console messages, uncaught errors and every request's URL."""

    console: list = field(default_factory=list)
    errors: list = field(default_factory=list)
    requests: list = field(default_factory=list)

    def console_errors(self) -> list:
        return [text for kind, text in self.console if kind == "error"]


def launch(playwright, webgpu: bool = True):
    """Headless Chromium, with WebGPU unless ``webgpu`` is False."""
    flags = QUIET_FLAGS + (WEBGPU_FLAGS if webgpu else ["--disable-unsafe-webgpu"])
    return playwright.chromium.launch(executable_path=CHROMIUM, args=flags, headless=True)


def open_page(browser, url: str, *, width=320, height=240, scale=1.0):
    """A new page at ``url``, with its PageLog; the page is not awaited."""
    page = browser.new_page(viewport={"width": width, "height": height}, device_scale_factor=scale)
    log = PageLog()
    page.on("console", lambda message: log.console.append((message.type, message.text)))
    page.on("pageerror", lambda error: log.errors.append(str(error)))
    page.on("request", lambda request: log.requests.append(request.url))
    page.goto(url)
    return page, log


def ready(page) -> dict:
    """Wait for ``window.skybox.ready``; returns what it resolved with."""
    return page.evaluate("window.skybox.ready")


def snapshot(page, frame: int, width: int, height: int) -> np.ndarray:
    """``window.skybox.snapshot`` as an HxWx4 uint8 array."""
    result = page.evaluate(
        "(o) => window.skybox.snapshot(o)", {"frame": frame, "width": width, "height": height}
    )
    assert (result["width"], result["height"]) == (width, height)
    data = base64.b64decode(result["rgba"])
    return np.frombuffer(data, np.uint8).reshape(height, width, 4)


@contextmanager
def serving(folder):
    """Serve ``folder`` on 127.0.0.1 (any free port) in a thread; yields the server."""
    from wgpu_skybox.web.server import SiteServer

    server = SiteServer(folder, port=0)
    thread = threading.Thread(target=server.serve_forever, kwargs={"poll_interval": 0.05})
    thread.start()
    try:
        yield server
    finally:
        server.shutdown()
        server.server_close()
        thread.join()


def main(argv=None) -> int:
    """``python tests/helpers/browser.py OUT.png [FRAME]``: a frame of the seed's page, read back
    through ``window.skybox.snapshot`` in headless Chromium (the README's picture)."""
    import sys
    import tempfile

    from playwright.sync_api import sync_playwright

    from wgpu_skybox.outputs.png import write_png
    from wgpu_skybox.web.site import write_site

    args = sys.argv[1:] if argv is None else argv
    out, frame = args[0], int(args[1]) if len(args) > 1 else 60
    with tempfile.TemporaryDirectory() as folder, sync_playwright() as driver:
        site = write_site(f"{folder}/site")
        with serving(site) as server:
            chromium = launch(driver)
            page, _ = open_page(chromium, server.url)
            info = ready(page)
            write_png(out, snapshot(page, frame, 640, 480))
            chromium.close()
    print(f"wrote {out}: frame {frame} drawn by {info['adapter']}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())


# Headed Chromium on an X display presents through the real WebGPU canvas (headless
# loses the device once a canvas texture is taken): SwiftShader's Vulkan, on X11.
HEADED_FLAGS = [
    "--enable-unsafe-webgpu",
    "--ozone-platform=x11",
    "--enable-features=Vulkan",
    "--use-vulkan=swiftshader",
    "--enable-unsafe-swiftshader",
]


def launch_headed(playwright, display: str):
    """Chromium in a window on ``display``, drawing through its WebGPU canvas."""
    return playwright.chromium.launch(
        executable_path=CHROMIUM,
        args=QUIET_FLAGS + HEADED_FLAGS,
        headless=False,
        env={**__import__("os").environ, "DISPLAY": display},
    )
