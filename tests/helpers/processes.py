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


def run_main(capsys, *args):
    """(exit status, stdout, stderr) of the command line run in this process."""
    from wgpu_skybox.cli import main

    try:
        status = main([str(a) for a in args])
    except SystemExit as exit:  # argparse's own errors
        status = exit.code
    out, err = capsys.readouterr()
    return status, out, err


def assert_clear_error(status, err, *words):
    """A clear error: exit 2, no traceback, one short line with ``error:`` naming ``words``."""
    assert status == 2, err
    assert "Traceback" not in err
    lines = [line for line in err.splitlines() if "error:" in line]
    assert len(lines) == 1, err
    assert len(err) < 2000, f"{len(err)} characters on stderr"
    for word in words:
        assert word in lines[0], lines[0]
