"""Serving a written site on 127.0.0.1 only: ``wgpu-skybox serve``.

A plain static file server (the site needs nothing else), bound to the loopback
address so that nothing outside this machine can reach it.
"""

from __future__ import annotations

import errno
import functools
import http.server
import os
import sys

from ..runtime.messages import printable

HOST = "127.0.0.1"
DEFAULT_PORT = 8765
_TYPES = {
    ".js": "text/javascript",
    ".wgsl": "text/plain; charset=utf-8",
    ".json": "application/json",
    ".html": "text/html; charset=utf-8",
}


class _SiteHandler(http.server.SimpleHTTPRequestHandler):
    """Static files with the page's types, never cached; only regular files whose real
    path lies inside the folder (no listing, no link followed out of it). Each bad
    request is answered with its status and one line on standard error."""

    extensions_map = {**http.server.SimpleHTTPRequestHandler.extensions_map, **_TYPES}

    def end_headers(self):
        # An edited scene must show on reload, not a cached one.
        self.send_header("Cache-Control", "no-store")
        super().end_headers()

    def send_head(self):
        try:
            path = self.translate_path(self.path)
        except ValueError:  # a path the file system cannot even name
            path = "\x00"
        if "\x00" in path:
            self.send_error(400, "Bad request path")
            return None
        root = os.path.realpath(self.directory)
        if os.path.isdir(path):
            path = os.path.join(path, "index.html")
        real = os.path.realpath(path)
        inside = real == root or real.startswith(root + os.sep)
        if not inside or not os.path.isfile(real):
            self.send_error(404, "Not found")
            return None
        return super().send_head()

    def list_directory(self, path):  # never: a folder is its index.html or nothing
        self.send_error(404, "Not found")
        return None

    def log_message(self, format, *args):  # noqa: A002 (the base class's name)
        pass

    def log_error(self, format, *args):  # noqa: A002
        pass

    def send_error(self, code, message=None, explain=None):
        request = printable(getattr(self, "requestline", "") or "(no request line)")[:200]
        print(f"serve: {code} {request}", file=sys.stderr, flush=True)
        super().send_error(code, message, explain)


def check_port(port: int) -> int:
    """Raise ValueError unless ``port`` is a TCP port number (0: any free one)."""
    if not 0 <= port <= 65535:
        raise ValueError(f"the port must lie in 0 .. 65535, not {port}")
    return port


class SiteServer(http.server.ThreadingHTTPServer):
    """An HTTP server of one folder on 127.0.0.1; ``port=0`` takes any free port."""

    daemon_threads = True

    def handle_error(self, request, client_address):
        """A client that went away mid-answer (a cancelled page load) is no error of
        ours: quiet; anything else is one line, not a traceback."""
        kind, exc = sys.exc_info()[:2]
        if kind is not None and issubclass(kind, (ConnectionError, TimeoutError)):
            return
        print(f"serve: a request failed ({printable(str(exc))[:160]})", file=sys.stderr, flush=True)

    def __init__(self, folder, port: int = DEFAULT_PORT):
        port = check_port(port)
        handler = functools.partial(_SiteHandler, directory=str(folder))
        try:
            super().__init__((HOST, port), handler)
        except OSError as exc:
            if exc.errno == errno.EADDRINUSE:
                raise ValueError(
                    f"port {port} is in use on {HOST}: choose another with --port N "
                    "(--port 0 takes any free one)"
                ) from None
            if exc.errno == errno.EACCES:
                raise ValueError(
                    f"port {port} needs privileges here: choose one above 1023 with --port N"
                ) from None
            raise

    @property
    def url(self) -> str:
        """The address of the page."""
        return f"http://{HOST}:{self.server_address[1]}/"


def serve_site(folder, port: int = DEFAULT_PORT, announce=print) -> None:
    """Serve ``folder`` until Ctrl-C (or SIGTERM), then return quietly."""
    from ..runtime.interrupts import Interrupted

    server = SiteServer(folder, port)
    try:
        announce(f"serving the scene at {server.url}  (Ctrl-C stops)")
        server.serve_forever(poll_interval=0.2)
    except (KeyboardInterrupt, Interrupted):
        pass
    finally:
        server.server_close()
