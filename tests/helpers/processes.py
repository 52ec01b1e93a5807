"""Running the command line as a real process, and limits for such a process."""

from __future__ import annotations

import os
import subprocess
import sys


def disk_full_after(limit: int):
    """A ``preexec_fn`` making the child's disk "full" after ``limit`` bytes a file.

    Past the limit a write fails with EFBIG (SIGXFSZ is ignored, so it does not kill).
    """
    import resource
    import signal

    def apply():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))

    return apply


def run_cli(*args, env=None, cwd=None, timeout=120):
    """Run ``python -m wgpu_skybox ARGS`` in a subprocess and return the result."""
    environment = dict(os.environ)
    environment.update(env or {})
    return subprocess.run(
        [sys.executable, "-m", "wgpu_skybox", *map(str, args)],
        capture_output=True,
        text=True,
        env=environment,
        cwd=cwd,
        timeout=timeout,
    )
