"""The commands of ``wgpu-skybox``, one module each: ``NAME``, ``add_parser(commands)``
and ``run(args)``. cli.py builds the parser from them and dispatches to ``run``."""

from __future__ import annotations

import importlib

# In the order --help lists them.
MODULES = ("snapshot", "window", "video", "web", "serve", "export_sky", "plan", "bench")


def command_modules() -> list:
    """The command modules, imported (each imports its heavy parts only in ``run``)."""
    return [importlib.import_module(f".{name}", __name__) for name in MODULES]
