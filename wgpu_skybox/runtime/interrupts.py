"""Ctrl-C, SIGTERM and SIGHUP: unwind the command (removing temporaries), at a safe moment.

The command line turns the three signals into exceptions, so ``finally`` blocks run and
a write in progress removes its temporary file. Two places are not safe: wgpu-py's
callbacks, which native code calls (a device request, a buffer map), and its
constructors. An exception raised in a callback is printed by cffi as "Exception
ignored from cffi callback" with a traceback and swallowed, and the wgpu call then
fails; one raised in a constructor leaves a half-made object whose ``__del__`` prints
its own traceback. So a signal that arrives inside either is held, and raised a few
milliseconds later, once that code has returned. Python swallows an exception in the
same way wherever it cannot propagate one (a weakref callback, such as the import
system's, or a ``__del__``): when that happens to a signal's exception, it is held and
raised again in the same way.

Nor is the import of a C extension: an exception raised while numpy initialises its
core turns into an ImportError of its own ("PyCapsule_Import could not import module
datetime") with a traceback. So the heavy packages are imported with the three signals
blocked (``pthread_sigmask``); one that arrives meanwhile waits, and is delivered the
moment the import is done.

A signal that cuts short a wait for the GPU (``sync_wait``: a queue's work done, a
buffer's map) leaves wgpu-native a callback it will still call, from wgpu-py's polling
thread, once the work ends; the promise the wait was for is that callback's only owner.
So the promise is kept for the rest of the process, and the program, once it has
unwound, ends without the interpreter's teardown (``exit_now``): work still running on
the GPU must not end while the interpreter is half gone, which crashed the process
(SIGSEGV) after a clean unwind.
"""

from __future__ import annotations

import contextlib
import os
import signal
import sys

_RETRY_SECONDS = 0.005
_held: list[int] = []
_interrupted_waits: list = []  # promises whose callbacks wgpu-native may still call


class Interrupted(BaseException):
    """SIGTERM or SIGHUP arrived: unwind (removing temporary files) and exit quietly."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum


def _wgpu_folder() -> str | None:
    """wgpu-py's own folder (not wgpu_skybox's), or None while it is not loaded."""
    file = getattr(sys.modules.get("wgpu"), "__file__", None)
    return os.path.dirname(file) + os.sep if file else None


def _inside_wgpu(frame) -> bool:
    """Inside one of wgpu-py's callbacks (native code called it) or constructors (an
    exception there leaves a half-made object, whose ``__del__`` then fails: "GPUDevice
    object has no attribute _poller", printed as an ignored exception)."""
    folder = _wgpu_folder()
    if folder is None:
        return False  # wgpu not loaded: none of its code can be running
    while frame is not None:
        code = frame.f_code
        name = code.co_name
        if (name.endswith("callback") or name == "__init__") and code.co_filename.startswith(
            folder
        ):
            return True
        frame = frame.f_back
    return False


def _keep_interrupted_waits(frame) -> None:
    """Keep the promise of each GPU wait the exception is about to leave (see above)."""
    folder = _wgpu_folder()
    while folder is not None and frame is not None:
        code = frame.f_code
        if code.co_name == "sync_wait" and code.co_filename.startswith(folder):
            promise = frame.f_locals.get("self")
            if promise is not None:
                _interrupted_waits.append(promise)
        frame = frame.f_back


def _raise(signum: int, frame):
    _keep_interrupted_waits(frame)
    error = KeyboardInterrupt() if signum == signal.SIGINT else Interrupted(signum)
    error.from_signal = signum  # how the unraisable hook knows it for a signal's
    raise error


def signal_behind(error: BaseException | None) -> int | None:
    """The signal whose exception ``error`` is, or was raised from (Python 3.11 wraps
    one raised inside a class body's ``__set_name__``, as a dataclass is made during an
    import, in a RuntimeError), or None."""
    seen = set()
    while error is not None and id(error) not in seen:
        seen.add(id(error))
        signum = getattr(error, "from_signal", None)
        if signum is not None:
            return signum
        error = error.__cause__ or error.__context__
    return None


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
    if _inside_wgpu(frame):
        _hold(signum)
        return
    _raise(signum, frame)


def _on_retry(signum, frame):
    if not _held:
        return
    if _inside_wgpu(frame):
        signal.setitimer(signal.ITIMER_REAL, _RETRY_SECONDS)
        return
    _raise(_held.pop(0), frame)


_SIGNALS = tuple(
    getattr(signal, name) for name in ("SIGINT", "SIGTERM", "SIGHUP") if hasattr(signal, name)
)
# Packages with C extensions that an exception must not interrupt while they load.
HEAVY_PACKAGES = frozenset(
    ("numpy", "wgpu", "cffi", "PIL", "OpenEXR", "glfw", "rendercanvas", "isal", "matplotlib")
)


@contextlib.contextmanager
def signals_blocked():
    """SIGINT, SIGTERM and SIGHUP wait (blocked for this thread) until the block ends."""
    if not hasattr(signal, "pthread_sigmask"):
        yield
        return
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, _SIGNALS)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)


class _BlockedLoader:
    """A package's own loader, its module executed with the signals blocked."""

    def __init__(self, loader):
        self._loader = loader

    def __getattr__(self, name):
        return getattr(self._loader, name)

    def create_module(self, spec):
        return self._loader.create_module(spec)

    def exec_module(self, module):
        with signals_blocked():
            self._loader.exec_module(module)


class _HeavyImports:
    """A meta path finder that only wraps the loaders of HEAVY_PACKAGES."""

    def find_spec(self, name, path=None, target=None):
        if name not in HEAVY_PACKAGES:
            return None
        for finder in sys.meta_path:
            if finder is self or not hasattr(finder, "find_spec"):
                continue
            spec = finder.find_spec(name, path, target)
            if spec is not None:
                if spec.loader is not None and hasattr(spec.loader, "exec_module"):
                    spec.loader = _BlockedLoader(spec.loader)
                return spec
        return None


def install_signal_handlers() -> None:
    """Make SIGINT, SIGTERM and SIGHUP exceptions of the main thread, never of a callback
    or of a C extension's import."""
    for number in _SIGNALS:
        signal.signal(number, _on_signal)
    signal.signal(signal.SIGALRM, _on_retry)
    if hasattr(signal, "SIGXFSZ"):
        # A file-size limit (ulimit -f, prlimit --fsize) then fails the write with
        # EFBIG, which cleans up and says so, instead of killing the process mid-write.
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    sys.unraisablehook = _on_unraisable
    if not any(isinstance(finder, _HeavyImports) for finder in sys.meta_path):
        sys.meta_path.insert(0, _HeavyImports())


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


def exit_now(status: int) -> None:
    """End the program with ``status`` once its output is out, without the interpreter's
    teardown: after a signal, GPU work may still be running (see the module's text)."""
    for stream in (sys.stdout, sys.stderr):
        if stream is not None:
            with contextlib.suppress(Exception):  # a closed pipe, a full disk: said already
                stream.flush()
    os._exit(status)
