"""``wgpu-skybox web OUTDIR``: the scene as a static WebGPU site."""

from __future__ import annotations

from ..runtime.messages import shown_path
from .options import add_scene_options, scene_and_settings

NAME = "web"


def add_parser(commands) -> None:
    """The web command's options."""
    web = commands.add_parser(
        "web",
        help="write the scene as a static web site (WebGPU in the browser)",
        description="Write a static site drawing the scene with the same WGSL in a browser "
        "with WebGPU: index.html, the page's ES modules (skybox.js and its imports), "
        "shaders/*.wgsl and scene.json. Serve the "
        "folder with any static web server, or use 'wgpu-skybox serve'.",
    )
    web.add_argument(
        "outdir", metavar="OUTDIR", help="a new or empty folder, or a site written before"
    )
    add_scene_options(web, "web")


def run(args) -> None:
    from ..web.site import write_site

    folder = write_site(args.outdir, *scene_and_settings(args))
    print(f"wrote the site to {shown_path(folder)}: serve that folder and open index.html")
