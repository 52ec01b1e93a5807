"""``wgpu-skybox serve``: the scene's site on 127.0.0.1 until Ctrl-C."""

from __future__ import annotations

from .options import add_scene_options, count, scene_and_settings

NAME = "serve"


def add_parser(commands) -> None:
    """The serve command's options."""
    serve = commands.add_parser(
        "serve",
        help="serve the scene's web site on 127.0.0.1 until Ctrl-C",
        description="Write the scene's site into a temporary folder and serve it on "
        "127.0.0.1 only; Ctrl-C stops the server and removes the folder.",
    )
    serve.add_argument(
        "--port",
        type=count,
        default=None,
        metavar="N",
        help="the port (default 8765; 0 takes any free port)",
    )
    add_scene_options(serve, "serve")


def run(args) -> None:
    import tempfile

    from ..web.server import DEFAULT_PORT, check_port, serve_site
    from ..web.site import write_site

    port = check_port(DEFAULT_PORT if args.port is None else args.port)
    scene, settings = scene_and_settings(args)
    with tempfile.TemporaryDirectory(prefix="wgpu-skybox-site-") as folder:
        site = write_site(f"{folder}/site", scene, settings)
        serve_site(site, port, announce=lambda line: print(line, flush=True))
