"""The commands of ``wgpu-skybox``, one module each: ``NAME``, ``add_parser(commands)``
and ``run(args)``. cli.py builds the parser from them and dispatches to ``run``.

Layer rule: modules here may import ``runtime``, ``skies``, ``model``, ``plan``,
``gpu``, ``outputs``, ``sweeps``, ``web``, ``checks``, ``bench``; never a folder above.
"""

from __future__ import annotations

import importlib

# In the order --help lists them.
MODULES = ("snapshot", "window", "video", "web", "serve", "export_sky", "batch", "plan", "bench")
COMMAND_NAMES = tuple(module.replace("_", "-") for module in MODULES)


def command_modules(name: str | None = None) -> list:
    """The command modules, imported (each imports its heavy parts only in ``run``):
    every one, or only the one of that command name when there is one."""
    chosen = [m for m, command in zip(MODULES, COMMAND_NAMES) if command == name] or MODULES
    return [importlib.import_module(f".{module}", __name__) for module in chosen]
