"""The program's entry: the ``wgpu-skybox`` command and ``python -m wgpu_skybox``.

The package's first lines (``__init__.py``) put in a handler that exits quietly, before
any import; here the real handlers replace it before the command line is imported, so
that a Ctrl-C, SIGTERM or SIGHUP during start-up (the command line's imports take a
while) ends the program as quietly as one during a command: with 128 + the signal and
no traceback.
"""

from __future__ import annotations

import sys

from .runtime.interrupts import (
    Interrupted,
    exit_now,
    ignore_late_signals,
    install_signal_handlers,
    signal_behind,
)


def run() -> None:
    """Run the command line on ``sys.argv`` and exit with its status."""
    # All inside the try: a signal can come while the handlers go in (one of three is
    # in, a moment before the others), and before main's own try is entered.
    try:
        install_signal_handlers()
        from .cli import main

        status = main()
    except KeyboardInterrupt:
        status = 130
    except Interrupted as stop:
        status = 128 + stop.signum
    except Exception as error:  # a signal's exception that Python wrapped on its way out
        signum = signal_behind(error)
        if signum is None:
            raise
        status = 128 + signum
    else:
        if status >= 128:  # 128 + a signal (or a closed stdout): cut short, see exit_now
            exit_now(status)
        sys.exit(status)
    ignore_late_signals()
    exit_now(status)
