"""``python -m wgpu_skybox``: the same program as the ``wgpu-skybox`` command."""

import sys

from .cli import main

sys.exit(main())
