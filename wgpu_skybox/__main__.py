"""``python -m wgpu_skybox``: the same program as the ``wgpu-skybox`` command."""

from .entry import run

run()
