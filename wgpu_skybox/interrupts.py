"""Ctrl-C, SIGTERM and SIGHUP: unwind the command (removing temporaries), at a safe moment.

The command line turns the three signals into exceptions, so ``finally`` blocks run and
a write in progress removes its temporary file. One place is not safe: wgpu-py's
callbacks, which native code calls (a device request, a buffer map). An exception
raised in one is printed by cffi as "Exception ignored from cffi callback" with a
traceback and swallowed, and the wgpu call then fails. So a signal that arrives
inside a callback is held, and raised a few milliseconds later, once the callback has
returned. Python swallows an exception in the same way wherever it cannot propagate
one (a weakref callback, such as the import system's, or a ``__del__``): when that
happens to a signal's exception, it is held and raised again in the same way.
"""

from __future__ import annotations

import signal
import sys

_RETRY_SECONDS = 0.005
_held: list[int] = []


class Interrupted(BaseException):
    """SIGTERM or SIGHUP arrived: unwind (removing temporary files) and exit quietly."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum


def _inside_a_callback(frame) -> bool:
    while frame is not None:
        code = frame.f_code
        if code.co_name.endswith("callback") and "wgpu" in code.co_filename:
            return True
        frame = frame.f_back
    return False


def _raise(signum: int):
    error = KeyboardInterrupt() if signum == signal.SIGINT else Interrupted(signum)
    error.from_signal = signum  # how the unraisable hook knows it for a signal's
    raise error


def _hold(signum: int) -> None:
    _held.append(signum)
    signal.setitimer(signal.ITIMER_REAL, _RETRY_SECONDS)


def _on_unraisable(unraisable) -> None:
    """A signal's exception raised where Python cannot propagate it: raise it again
    a moment later instead of printing it (and losing it)."""
    signum = getattr(unraisable.exc_value, "from_signal", None)
    if signum is None:
        _previous_unraisable_hook(unraisable)
        return
    _hold(signum)


_previous_unraisable_hook = sys.unraisablehook


def _on_signal(signum, frame):
    if _inside_a_callback(frame):
        _hold(signum)
        return
    _raise(signum)


def _on_retry(signum, frame):
    if not _held:
        return
    if _inside_a_callback(frame):
        signal.setitimer(signal.ITIMER_REAL, _RETRY_SECONDS)
        return
    _raise(_held.pop(0))


def install_signal_handlers() -> None:
    """Make SIGINT, SIGTERM and SIGHUP exceptions of the main thread, never of a callback."""
    for name in ("SIGINT", "SIGTERM", "SIGHUP"):
        number = getattr(signal, name, None)
        if number is not None:
            signal.signal(number, _on_signal)
    signal.signal(signal.SIGALRM, _on_retry)
    sys.unraisablehook = _on_unraisable


def settle() -> int | None:
    """Stop waiting to raise a held signal; returns it (the command should end so)."""
    signal.setitimer(signal.ITIMER_REAL, 0)
    return _held.pop(0) if _held else None


def ignore_late_signals() -> None:
    """The command has ended: a signal during the interpreter's teardown (releasing
    the GPU device can take a moment) must not turn its result into a failure."""
    for name in ("SIGINT", "SIGTERM", "SIGHUP"):
        number = getattr(signal, name, None)
        if number is not None:
            signal.signal(number, signal.SIG_IGN)
