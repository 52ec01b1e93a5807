"""The program's entry: the ``wgpu-skybox`` command and ``python -m wgpu_skybox``.

The signal handlers go in before anything else is imported, so that a Ctrl-C, SIGTERM
or SIGHUP during start-up (the command line's imports take a while) ends the program
as quietly as one during a command: with 128 + the signal and no traceback.
"""

from __future__ import annotations

import sys

from .interrupts import Interrupted, ignore_late_signals, install_signal_handlers


def run() -> None:
    """Run the command line on ``sys.argv`` and exit with its status."""
    install_signal_handlers()
    try:
        from .cli import main
    except KeyboardInterrupt:
        ignore_late_signals()
        sys.exit(130)
    except Interrupted as stop:
        ignore_late_signals()
        sys.exit(128 + stop.signum)
    sys.exit(main())
