"""The command line: ``wgpu-skybox snapshot | window | video | web | serve | export-sky |
plan | bench``.

A thin layer over the library: each command is a module of ``commands/`` that parses
and validates its options, builds a Scene and RenderSettings, and calls the same render
path the library and the tests use; this module builds the parser from them, dispatches
and reports. It imports only the standard library at the top, so that an interrupt
during start-up (numpy, wgpu) is handled like any other: exit 130, no traceback.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import re
import sys

from .commands.options import UsageError
from .runtime.interrupts import Interrupted, ignore_late_signals, install_signal_handlers, settle
from .runtime.messages import shown_path

EXIT_USAGE = 2
EXIT_BROKEN_PIPE = 128 + 13  # what a shell reports for a tool killed by SIGPIPE

__all__ = ["UsageError", "build_parser", "main"]

# A word that begins as a number does (-5e-1, -.5, -1E3, -inf, -nan, -1e-1,2,3, -1:3) is
# a value, never an option: argparse's own rule (its _negative_number_matcher, which
# _parse_optional asks of every parser, sub-command parsers included) knows only -5 and
# -.5, so "--sun-elevation -5e-1" was "expected one argument". No option of ours looks
# like one, and the option's own type then says what is wrong with the value.
_NUMBER_WORD = re.compile(r"-(\.?\d|(inf|infinity|nan)(,|:|$))", re.IGNORECASE)


class _Parser(argparse.ArgumentParser):
    """argparse's parser, but a help text that cannot be written to stdout is an error:
    argparse itself drops write failures (a full disk behind ``--help > file`` exited 0
    with nothing written), and a negative number in any spelling Python reads is a
    value. Sub-command parsers are made of this class too."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = _NUMBER_WORD

    def error(self, message):
        """A usage error: one short usage line (the options are too many to list on
        every mistake; ``--help`` lists them) and the ``error:`` line; exit 2."""
        positionals = [
            action.metavar or action.dest
            for action in self._get_positional_actions()
            if action.help is not argparse.SUPPRESS
        ]
        usage = " ".join([f"usage: {self.prog} [options]", *positionals])
        self._print_message(f"{usage}  ({self.prog} --help lists them)\n", sys.stderr)
        self.exit(2, f"{self.prog}: error: {message}\n")

    def _print_message(self, message, file=None):
        if file is None or file is sys.stderr:  # nowhere else to say it: argparse's way
            return super()._print_message(message, file)
        if message:
            file.write(message)


def build_parser(argv: list[str] | None = None) -> argparse.ArgumentParser:
    """The argument parser of every sub-command, or of only the one ``argv`` starts with.

    A command line that names its command first needs no other command's options
    (building them all took about 35 ms of each start), and ``--version`` with no
    command needs none; anything else (no command, ``--help``) gets the whole parser.
    """

    parser = _Parser(
        prog="wgpu-skybox",
        description="A procedural cube-map sky and a mirror sphere, rendered with WebGPU.",
    )
    parser.add_argument(
        "--version",
        action="store_true",
        help="print the version of wgpu-skybox and wgpu, and the adapter that would be used",
    )
    parser.add_argument(
        "--adapter",
        metavar="TEXT",
        help="with --version: the adapter choice to report (as on every command)",
    )
    commands = parser.add_subparsers(dest="command", metavar="COMMAND")
    from .commands import COMMAND_NAMES, command_modules

    if argv and "--version" in argv and not set(argv) & set(COMMAND_NAMES):
        return parser  # --version alone needs no command's options
    for module in command_modules(argv[0] if argv else None):
        module.add_parser(commands)
        commands.choices[module.NAME].set_defaults(run=module.run)
    return parser


def _version(args) -> None:
    import wgpu

    from . import __version__
    from .gpu.device import adapter_name, choose_adapter, list_adapters, wanted_adapter

    wanted = args.adapter if args.adapter is not None else wanted_adapter()
    adapter = adapter_name(choose_adapter(list_adapters(), wanted))
    print(f"wgpu-skybox {__version__}\nwgpu {wgpu.__version__}\nadapter: {adapter}")


def _gpu_failure(exc: Exception) -> str | None:
    """The message for an allocation or device failure, or None for anything else."""
    if isinstance(exc, MemoryError):
        return "not enough memory: use smaller sizes (--size, --face-size, probe sizes)"
    wgpu = sys.modules.get("wgpu")
    if wgpu is not None and isinstance(exc, wgpu.GPUError):
        first = str(exc).strip().splitlines()[-1].strip() if str(exc).strip() else ""
        return (
            f"the GPU refused the work ({first or type(exc).__name__}): use smaller "
            "sizes, a lower --msaa or --memory-budget, or another --adapter"
        )
    return None


def _report(prog: str, command: str | None, message: str) -> int:
    from .runtime.messages import printable

    where = f"{prog} {command}" if command else prog
    # One line, whatever the message quotes (a path holding a newline, bytes that are
    # not UTF-8): escaped here, as a last guard behind the messages' own quoting.
    # With stderr closed (None) or full there is nowhere to say it: the status still does.
    if sys.stderr is not None:
        with contextlib.suppress(OSError):
            print(f"{where}: error: {printable(message)}", file=sys.stderr)
    return EXIT_USAGE


def _quiet_stdout() -> None:
    """Point stdout at /dev/null, so that Python's exit-time flush cannot raise again."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, sys.stdout.fileno())


def _stdout_failure(exc: OSError) -> str:
    return f"cannot write to the standard output: {exc.strerror or exc}"


def _flush_stdout() -> None:
    """Write out what stdout still buffers, inside main's handlers: a full disk behind
    ``> file`` is then an error line, not lost text and an exit status of 0."""
    if sys.stdout is not None:  # None: started with stdout closed, nothing was written
        sys.stdout.flush()


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit status (0, or 2 for bad input).

    Ctrl-C exits with 130, SIGTERM and SIGHUP with 128 + the signal, a closed
    standard output (``| head``) with 141, each without a traceback.
    """
    command = None
    try:
        install_signal_handlers()
        arguments = list(sys.argv[1:] if argv is None else argv)
        parser = build_parser(arguments)
        try:
            args = parser.parse_args(arguments)
        except SystemExit:  # --help or a usage error: what argparse printed must get out
            _flush_stdout()
            raise
        command = args.command
        status = _run(parser, args)
        _flush_stdout()
    except KeyboardInterrupt:
        status = 130
    except Interrupted as stop:
        status = 128 + stop.signum
    except BrokenPipeError:
        _quiet_stdout()  # the reader has gone: say nothing more
        status = EXIT_BROKEN_PIPE
    except OSError as exc:  # stdout's: --version, the help, the flush (a command's own: _run)
        _quiet_stdout()
        status = _report("wgpu-skybox", command, _stdout_failure(exc))
    except (UsageError, ValueError) as exc:
        status = _report("wgpu-skybox", command, str(exc))
    held = settle()  # a signal that came inside a wgpu callback and is still held
    if argv is None:  # the program itself (not a call from Python): only teardown is left
        ignore_late_signals()
    return 128 + held if held is not None else status


def _run(parser, args) -> int:
    from .gpu.device import NoGPUError, prefer_adapter, primary_backends_first
    from .plan.memory import set_budget

    if args.adapter is None and not os.environ.get("WGPU_SKYBOX_ADAPTER", "").strip():
        # No adapter named: Vulkan, Metal, D3D12 first (--version names the one that
        # a command would use, found the same way).
        primary_backends_first()
    if args.version:
        try:
            _version(args)
        except NoGPUError as exc:
            return _report(parser.prog, None, str(exc))
        return 0
    if args.command is None:
        parser.print_help()
        return 0
    if args.adapter is not None:
        prefer_adapter(args.adapter)
    if getattr(args, "memory_budget", None) is not None:
        set_budget(args.memory_budget)
    try:
        args.run(args)
    except (UsageError, ValueError, NoGPUError) as exc:
        return _report(parser.prog, args.command, str(exc))
    except OSError as exc:
        if isinstance(exc, BrokenPipeError):
            raise
        name = f": {shown_path(exc.filename)}" if exc.filename else ""
        return _report(
            parser.prog,
            args.command,
            f"{exc.strerror or exc}{name} (check the path, its permissions and free space)",
        )
    except Exception as exc:
        message = _gpu_failure(exc)
        if message is None:
            raise
        return _report(parser.prog, args.command, message)
    return 0
