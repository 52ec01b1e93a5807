"""The command line under hostile input and faults: exit 2 with one short ``error:`` line,
no traceback, no hang, nothing half-written, nothing the user had lost.

Most cases run in-process through ``main([...])``; signals, pipes and resource
limits need a real process and run as one.
"""

import os
import signal
import stat
import subprocess
import sys
import time
from pathlib import Path

import pytest

from wgpu_skybox.cli import main
from wgpu_skybox.plan.memory import set_budget

from helpers import REPO
from helpers.images import read_png
from helpers.processes import assert_clear_error, disk_full_after, run_cli, run_main


@pytest.fixture(autouse=True)
def _default_budget_and_adapter():
    from wgpu_skybox.gpu.device import prefer_adapter

    yield
    set_budget(None)  # --memory-budget and --adapter in-process set process-wide choices
    prefer_adapter(None)


# -- sizes and memory ----------------------------------------------------------------------

SIZE_AND_MEMORY = {
    "window wider than the device": (["window", "--size", "16385x10"], "16384"),
    "window of 65536x65536": (["window", "--size", "65536x65536"], "16384"),
    # Past the command line's own limit: the message says the range, not "at least 1".
    "snapshot 99999999 wide": (["snapshot", "OUT", "--size", "99999999x1"], "must lie in 1..65536"),
    "cube map of 3 GiB": (
        ["snapshot", "OUT", "--face-size", "8192", "--texel-format", "rgba16float"],
        "sky cube map",
    ),
    "16384x16384 at MSAA 4": (
        ["snapshot", "OUT", "--size", "16384x16384", "--msaa", "4"],
        "frame depth",
    ),
    "a budget of 1 MiB": (["snapshot", "OUT", "--memory-budget", "1"], "budget"),
    "a zero budget": (["snapshot", "OUT", "--memory-budget", "0"], "budget"),
    "a NaN budget": (["snapshot", "OUT", "--memory-budget", "nan"], "finite"),
    "a 4096x4096 tessellation of many spheres": (
        ["snapshot", "OUT", "--scene", "MANY", "--tessellation", "4096x4096"],
        "triangles",
    ),
    "a tessellation of the ray-cast sphere": (
        ["snapshot", "OUT", "--tessellation", "12x16", "--sphere", "analytic"],
        "mesh sphere's",
    ),
}


@pytest.mark.parametrize("args,words", SIZE_AND_MEMORY.values(), ids=SIZE_AND_MEMORY.keys())
def test_what_cannot_fit_is_refused_before_any_work(device, capsys, tmp_path, args, words):
    out = tmp_path / "out.png"
    many = tmp_path / "many.toml"
    many.write_text("[[sphere]]\n" * 4096)
    args = [str(out) if a == "OUT" else str(many) if a == "MANY" else a for a in args]
    start = time.monotonic()
    status, _, err = run_main(capsys, *args)
    assert_clear_error(status, err, words)
    assert time.monotonic() - start < 20  # refused up front, not after a bake or a render
    assert list(tmp_path.iterdir()) == [many]  # no output, no temporary file


def test_a_refused_cube_map_leaves_no_cache_file(device, capsys, tmp_path, private_cache):
    before = set(private_cache.rglob("*"))
    args = ["snapshot", tmp_path / "o.png", "--face-size", "8192", "--texel-format", "rgba16float"]
    status, _, err = run_main(capsys, *args)
    assert status == 2 and set(private_cache.rglob("*")) == before


def test_a_gpu_allocation_failure_is_reported_not_raised(device):
    import wgpu

    from wgpu_skybox.cli import _gpu_failure

    with pytest.raises(wgpu.GPUError) as caught:  # a real refusal of the device
        device.create_texture(
            size=(8192, 8192, 6),
            format="rgba16float",
            usage=wgpu.TextureUsage.TEXTURE_BINDING,
        )
    message = _gpu_failure(caught.value)
    assert message is not None and "smaller" in message and "\n" not in message
    assert _gpu_failure(KeyError("a bug")) is None  # bugs are not dressed up as input errors


def test_the_plan_prints_the_memory_estimate(capsys):
    status, out, _ = run_main(capsys, "plan", "--size", "1920x1080")
    assert status == 0 and "GPU memory:" in out and "1920x1080 frame" in out
    status, out, _ = run_main(capsys, "plan", "--json")
    import json

    memory = json.loads(out)["memory_bytes"]
    assert memory["scene"] > 6 * 256 * 256 * 4 and memory["frame"] > 640 * 480 * 8


# -- scene files ---------------------------------------------------------------------------


def _fifo(tmp_path):
    path = tmp_path / "scene.fifo"
    os.mkfifo(path)
    return path


def _nested(tmp_path):
    path = tmp_path / "nested.toml"
    path.write_text("x = " + "[" * 1000 + "]" * 1000)
    return path


def _sparse(tmp_path):
    path = tmp_path / "huge.toml"
    with open(path, "wb") as file:
        file.truncate(3 * 2**30)  # 3 GB that take no disk
    return path


def _long_integer(tmp_path):
    path = tmp_path / "digits.toml"
    path.write_text("[sky]\nface_size = " + "9" * 5000 + "\n")
    return path


def _huge_tint(tmp_path):
    path = tmp_path / "tint.toml"
    path.write_text("[floor]\ntint = [" + "0.5, " * 300_000 + "0.5]\n")
    return path


SCENE_FILES = {
    "/dev/zero": (lambda tmp: "/dev/zero", "not a regular file"),
    "a FIFO": (_fifo, "not a regular file"),
    "nested 1000 deep": (_nested, "nested too deeply"),
    "3 GB": (_sparse, "at most 1024 KiB"),
    "an integer of 5000 digits": (_long_integer, "face_size"),
    "a 1.5 MB tint list": (_huge_tint, "at most 1024 KiB"),
    "an empty name": (lambda tmp: "", "empty"),
    "a folder": (lambda tmp: tmp, "folder"),
    "missing": (lambda tmp: tmp / "nope.toml", "no such scene file"),
}


@pytest.mark.parametrize("make,words", SCENE_FILES.values(), ids=SCENE_FILES.keys())
def test_bad_scene_files_are_refused_quickly(capsys, tmp_path, make, words):
    path = make(tmp_path)
    start = time.monotonic()
    status, _, err = run_main(capsys, "plan", "--scene", path)
    assert_clear_error(status, err, words)
    assert time.monotonic() - start < 10
    if words not in ("empty", "folder", "no such scene file"):
        assert str(path) in err


def test_a_long_bad_value_is_quoted_as_an_excerpt(capsys, tmp_path):
    path = tmp_path / "tint.toml"
    path.write_text("[floor]\ntint = [" + "0.5, " * 100_000 + "0.5]\n")  # 500 KB
    status, _, err = run_main(capsys, "plan", "--scene", path)
    assert_clear_error(status, err, "tint", "...")


def test_an_integer_over_the_digit_limit_names_the_file_and_key(capsys, tmp_path):
    path = _long_integer(tmp_path)
    status, _, err = run_main(capsys, "plan", "--scene", path)
    assert_clear_error(status, err, str(path), "'face_size'", "line 2")


# -- output files --------------------------------------------------------------------------


def test_a_long_file_name_is_written_and_a_too_long_one_refused_first(device, capsys, tmp_path):
    limit = os.pathconf(tmp_path, "PC_NAME_MAX")
    fits = tmp_path / ("a" * (limit - 4) + ".png")
    status, _, err = run_main(capsys, "snapshot", fits, "--size", "16x12")
    assert status == 0, err and fits.is_file()
    assert [p for p in tmp_path.iterdir() if p.name.endswith(".tmp")] == []
    too_long = tmp_path / ("b" * (limit - 3) + ".png")
    start = time.monotonic()
    status, _, err = run_main(capsys, "snapshot", too_long, "--size", "16x12")
    assert_clear_error(status, err, "longer than")
    assert time.monotonic() - start < 1.0  # checked before the device or the render


def test_replacing_a_file_keeps_its_permission_bits(device, capsys, tmp_path):
    out = tmp_path / "out.png"
    out.write_bytes(b"old")
    out.chmod(0o640)
    assert run_main(capsys, "snapshot", out, "--size", "16x12")[0] == 0
    assert stat.S_IMODE(out.stat().st_mode) == 0o640 and read_png(out).shape == (12, 16, 3)


def test_an_output_through_a_symlink_writes_its_file_and_the_link_stays(device, capsys, tmp_path):
    real = tmp_path / "real.png"
    real.write_bytes(b"old")
    real.chmod(0o640)
    (tmp_path / "link.png").symlink_to("real.png")
    (tmp_path / "dangling.png").symlink_to("new.png")
    (tmp_path / "v.mp4").symlink_to("video.mp4")
    for name in ("link.png", "dangling.png"):
        assert run_main(capsys, "snapshot", tmp_path / name, "--size", "16x12")[0] == 0
    status, _, err = run_main(
        capsys, "video", tmp_path / "v.mp4", "--seconds", "0.05", "--size", "16x12"
    )
    assert status == 0, err
    for link, target in (
        ("link.png", "real.png"),
        ("dangling.png", "new.png"),
        ("v.mp4", "video.mp4"),
    ):
        assert os.readlink(tmp_path / link) == target  # still the user's link
        assert (tmp_path / target).is_file() and not (tmp_path / target).is_symlink()
    assert read_png(real).shape == (12, 16, 3) and stat.S_IMODE(real.stat().st_mode) == 0o640
    assert (tmp_path / "video.mp4").read_bytes()[4:8] == b"ftyp"
    assert [p for p in tmp_path.iterdir() if p.name.startswith(".")] == []


def test_an_output_linked_to_a_device_is_refused(device, capsys, tmp_path):
    (tmp_path / "dev.png").symlink_to("/dev/null")
    status, _, err = run_main(capsys, "snapshot", tmp_path / "dev.png", "--size", "16x12")
    assert_clear_error(status, err, "a link to '/dev/null', which is not a file")
    assert stat.S_ISCHR(os.stat("/dev/null").st_mode)
    assert os.readlink(tmp_path / "dev.png") == "/dev/null"


def test_the_cache_replaces_a_link_in_its_folder_and_never_follows_it(device, tmp_path):
    """A cache file swapped for a link (to a user's file, to /dev/null) is a miss: the
    link is replaced by a regular file with the usual bits (not /dev/null's 0666), and
    what it pointed to is untouched."""
    cache = tmp_path / "cache"
    env = {"XDG_CACHE_HOME": str(cache)}
    assert run_cli("snapshot", tmp_path / "a.png", "--size", "8x8", env=env).returncode == 0
    (sky,) = (cache / "wgpu-skybox").glob("sky-*.sky")
    victim = tmp_path / "victim"
    victim.write_bytes(b"the user's")
    for target in (victim, Path("/dev/null")):
        sky.unlink()
        sky.symlink_to(target)
        result = subprocess.run(
            [
                sys.executable,
                "-c",
                "import os, sys; os.umask(0o022); from wgpu_skybox.cli "
                "import main; sys.exit(main(sys.argv[1:]))",
                "snapshot",
                str(tmp_path / "b.png"),
                "--size",
                "8x8",
            ],
            env={**os.environ, **env},
            capture_output=True,
            text=True,
            timeout=120,
        )
        assert result.returncode == 0 and result.stderr == "", result.stderr
        assert not sky.is_symlink() and stat.S_IMODE(sky.stat().st_mode) == 0o644
    assert victim.read_bytes() == b"the user's" and stat.S_ISCHR(os.stat("/dev/null").st_mode)


def test_a_failed_write_names_the_file_and_keeps_the_old_one(device, tmp_path):
    out = tmp_path / "out.png"
    out.write_bytes(b"the user's file")
    result = subprocess.run(
        [sys.executable, "-m", "wgpu_skybox", "snapshot", str(out)],
        capture_output=True,
        text=True,
        preexec_fn=disk_full_after(4096),  # the disk is "full" after 4 KiB
        timeout=120,
    )
    assert_clear_error(result.returncode, result.stderr, str(out), "File too large")
    assert out.read_bytes() == b"the user's file"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.png"]


def test_the_bench_checks_its_outputs_before_running(capsys, tmp_path):
    for args, words in (
        (["--json", tmp_path], "must end in .json"),
        (["--json", tmp_path / "missing" / "a.json"], "does not exist"),
        (["--plot", tmp_path / "plot.txt"], "must end in .png"),
    ):
        start = time.monotonic()
        status, _, err = run_main(capsys, "bench", "accuracy", *args)
        assert_clear_error(status, err, words)
        assert time.monotonic() - start < 2.0


# -- signals and pipes (real processes) ----------------------------------------------------


def _snapshot_process(out, *extra):
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    return subprocess.Popen(
        [sys.executable, "-m", "wgpu_skybox", "snapshot", str(out), *extra],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
    )


@pytest.mark.parametrize(
    "signum,delay",
    [
        # From 0.2 s on the program is importing numpy and wgpu or opening the
        # device; the interpreter's own first ~20 ms (before any of our code runs)
        # are Python's, which prints its KeyboardInterrupt there as for any script.
        (signal.SIGINT, 0.2),
        (signal.SIGINT, 0.4),
        (signal.SIGTERM, 0.3),
        (signal.SIGTERM, 1.5),
        (signal.SIGHUP, 1.5),
        (signal.SIGTERM, 2.5),
    ],
)
def test_a_signal_at_any_moment_ends_quietly_and_leaves_no_temporary(
    device, tmp_path, signum, delay
):
    out = tmp_path / "out.png"
    out.write_bytes(b"the user's file")
    # A large frame: its PNG encoding takes long enough for late signals to land in it.
    process = _snapshot_process(out, "--size", "3000x3000")
    time.sleep(delay)
    process.send_signal(signum)
    _, err = process.communicate(timeout=120)
    assert "Traceback" not in err, err
    assert [p.name for p in tmp_path.iterdir()] == ["out.png"]  # no temporary left
    if process.returncode == 0:  # the signal came after the rename
        assert read_png(out).shape == (3000, 3000, 3)
    else:
        # 128 + n from our handler; -n when the signal came while lavapipe's LLVM was
        # compiling (its own handler ends the process by the signal, before any write).
        assert process.returncode in (128 + signum, -signum), err
        assert out.read_bytes() == b"the user's file"


_SIGNAL_DURING_THE_IMPORTS = """
import os, signal, sys, time


class SignalOnArgparse:  # a real SIGINT, delivered while the command line is imported
    def find_spec(self, name, path, target=None):
        if name == "argparse":
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.05)
        return None


sys.meta_path.insert(0, SignalOnArgparse())
sys.argv = ["wgpu-skybox", "snapshot", sys.argv[1]]
from wgpu_skybox.entry import run

run()
"""


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_during_start_up_is_quiet(tmp_path, signum):
    # The command line's imports take a while on a busy machine; a signal then must end
    # the program as one during a command does, not with Python's traceback.
    code = _SIGNAL_DURING_THE_IMPORTS.replace("signal.SIGINT)", f"{int(signum)})")
    out = tmp_path / "out.png"
    result = subprocess.run(
        [sys.executable, "-c", code, str(out)], capture_output=True, text=True, timeout=60
    )
    assert (result.returncode, result.stderr) == (128 + signum, "")
    assert list(tmp_path.iterdir()) == []


# A real SIGINT at the K-th import of the start-up (the K-th module the import system
# looks for), in a process started as the console script starts it.
_SIGNAL_AT_AN_IMPORT = """
import os, sys

AT = int(sys.argv[1])
names = []


class SignalAtAnImport:
    def find_spec(self, name, path, target=None):
        names.append(name)
        if name == "wgpu_skybox.cli":  # entry's own handlers are in by now: the end
            print(" ".join(names[:-1]))
            os._exit(0)
        if len(names) == AT:
            os.kill(os.getpid(), 2)  # SIGINT (the signal module is one of the imports)
        return None


sys.meta_path.insert(0, SignalAtAnImport())
sys.argv = [os.path.join(os.path.dirname(sys.executable), "wgpu-skybox"), "plan"]
from wgpu_skybox.entry import run

run()
"""


def test_ctrl_c_at_every_import_before_the_handlers_is_quiet():
    """The package's first lines install a quiet handler, before the standard library's
    imports that entry and interrupts make (contextlib, signal, enum, ...)."""

    def start(at):
        return subprocess.run(
            [sys.executable, "-c", _SIGNAL_AT_AN_IMPORT, str(at)],
            capture_output=True,
            text=True,
            timeout=60,
        )

    listed = start(0)
    assert listed.returncode == 0, listed.stderr
    names = listed.stdout.split()
    assert names[0] == "wgpu_skybox", names  # what the console script imports first
    assert {"wgpu_skybox.entry", "wgpu_skybox.runtime.interrupts"} <= set(names), names
    # 1: the package itself is still being looked for, the interpreter's moment; from the
    # first import the package's own code makes, every one.
    for at in range(2, len(names) + 1):
        result = start(at)
        assert (result.returncode, result.stderr) == (130, ""), (names[at - 1], result.stderr)


def test_a_program_that_imports_the_library_keeps_its_own_signal_handlers(tmp_path):
    code = (
        "import signal, sys; import wgpu_skybox; "
        "print(signal.getsignal(signal.SIGINT) is signal.default_int_handler, "
        "signal.getsignal(signal.SIGTERM) is signal.SIG_DFL)"
    )
    (tmp_path / "user_tool").mkdir()
    (tmp_path / "user_tool" / "__init__.py").write_text(code)
    (tmp_path / "user_tool" / "__main__.py").write_text("")
    for command in (["-c", code], ["-m", "user_tool"]):
        result = subprocess.run(
            [sys.executable, *command], capture_output=True, text=True, cwd=tmp_path, timeout=60
        )
        assert result.stdout.split() == ["True", "True"], (command, result.stderr)


def _ours(text: str) -> bool:
    """A traceback through a line of ours after the package's first handler is in."""
    from wgpu_skybox import __file__ as init

    lines = Path(init).read_text().splitlines()
    first = next(n for n, line in enumerate(lines, 1) if "_signal.signal(" in line)
    for line in text.splitlines():
        if 'File "' in line and f"wgpu_skybox{os.sep}" in line:
            path, _, rest = line.strip()[len('File "') :].partition('", line ')
            number = int(rest.split(",")[0])
            if not (Path(path).name == "__init__.py" and number <= first):
                return True
    return False


@pytest.mark.parametrize("how", ["console script", "python -m"])
def test_ctrl_c_swept_over_the_first_60_ms_is_quiet(how):
    """SIGINT at 31 moments over the first 60 ms of ``plan`` (and on, 2 ms apart, until
    five have come after the interpreter's start: a loaded machine starts slower).
    Before the package's first line the interpreter is still starting (its own imports,
    site, runpy for -m) and answers as it does for every script; from that line on,
    exit 130 and not a word."""
    import shutil

    script = shutil.which("wgpu-skybox", path=os.path.dirname(sys.executable))
    command = [script] if how == "console script" else [sys.executable, "-m", "wgpu_skybox"]
    ours = step = 0
    while step < 31 or ours < 5:
        assert step < 200, f"only {ours} of {step} signals came after the interpreter's start"
        process = subprocess.Popen(
            [*command, "plan"], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE
        )
        time.sleep(step * 0.002)
        process.send_signal(signal.SIGINT)
        _, err = process.communicate(timeout=60)
        text = err.decode(errors="replace")
        step += 1
        if process.returncode == 130:
            assert text == "", (step, text)
            ours += 1
            continue
        # The interpreter's own start, never through a line of ours: killed by the signal
        # (-2, which a shell reports as 130), its own report of an interrupted start (1),
        # or, inside the import system's weakref callback, the interrupt printed as
        # "Exception ignored" and lost (0).
        assert process.returncode in (-signal.SIGINT, 1, 0), (step, process.returncode, text)
        assert not _ours(text), (step, text)


def test_ctrl_c_while_the_device_opens_is_quiet(device, tmp_path):
    # The device request and buffer maps run Python callbacks from native code; a
    # KeyboardInterrupt raised inside one would be printed and swallowed by cffi.
    # Sweep the moments of start-up in which the device opens.
    for delay in (0.25, 0.3, 0.35, 0.4, 0.45, 0.5, 0.55, 0.6):
        process = _snapshot_process(tmp_path / "out.png", "--size", "64x48")
        time.sleep(delay)
        process.send_signal(signal.SIGINT)
        _, err = process.communicate(timeout=120)
        # -2: the signal itself ended the process. While lavapipe's LLVM compiles, LLVM's
        # own handler holds SIGINT and ends the process by it; quietly, with nothing
        # written yet, and a shell reports 130 for it as for our own exit.
        assert process.returncode in (0, 130, -signal.SIGINT), (delay, process.returncode, err)
        assert err == "", (delay, err)


_SIGNAL_IN_A_WEAKREF_CALLBACK = """
import os, signal, time, weakref
from wgpu_skybox.runtime.interrupts import install_signal_handlers

install_signal_handlers()


class Thing:
    pass


def callback(_ref):
    os.kill(os.getpid(), signal.SIGINT)  # the handler runs in here
    sum(range(1000))


thing = Thing()
ref = weakref.ref(thing, callback)
try:
    del thing  # runs the callback, where Python cannot propagate an exception
    time.sleep(2.0)
    print("not interrupted")
except KeyboardInterrupt:
    print("interrupted after the callback")
"""


def test_ctrl_c_inside_a_weakref_callback_is_raised_after_it():
    # The import system's module locks are weakref callbacks: a Ctrl-C arriving in one
    # was printed as "Exception ignored" and lost, and the command ran on.
    result = subprocess.run(
        [sys.executable, "-c", _SIGNAL_IN_A_WEAKREF_CALLBACK],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert result.stdout == "interrupted after the callback\n", result
    assert result.stderr == ""


def test_a_signal_inside_the_write_removes_the_temporary(tmp_path):
    from wgpu_skybox.runtime.atomic_file import write_atomically
    from wgpu_skybox.runtime.interrupts import Interrupted, install_signal_handlers

    install_signal_handlers()
    try:
        out = tmp_path / "out.png"
        out.write_bytes(b"kept")

        def write(file):
            file.write(b"half")
            os.kill(os.getpid(), signal.SIGTERM)  # arrives in the middle of the write
            file.write(b"never")

        with pytest.raises(Interrupted):
            write_atomically(out, write)
        assert [p.name for p in tmp_path.iterdir()] == ["out.png"]
        assert out.read_bytes() == b"kept"
    finally:
        signal.signal(signal.SIGINT, signal.default_int_handler)
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
        signal.signal(signal.SIGHUP, signal.SIG_DFL)
        signal.signal(signal.SIGALRM, signal.SIG_DFL)


def test_a_closed_stdout_ends_quietly(device):
    process = subprocess.Popen(
        [sys.executable, "-m", "wgpu_skybox", "plan", "--json"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    process.stdout.close()  # the reader has gone before anything is printed
    _, err = process.communicate(timeout=60)
    assert process.returncode == 141, err
    assert err.decode() == ""


def test_plan_into_head_prints_one_line_and_no_error(device):
    result = subprocess.run(
        f"{sys.executable} -m wgpu_skybox plan --json | head -c 1",
        shell=True,
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert result.stdout == "{" and result.stderr == ""


@pytest.mark.parametrize("buffered", [False, True], ids=["unbuffered", "buffered"])
@pytest.mark.parametrize(
    "argv", [["--version"], ["--help"], ["snapshot", "--help"], [], ["plan"]], ids=" ".join
)
def test_text_for_a_full_stdout_is_an_error_not_a_silent_zero(device, argv, buffered):
    """``> /dev/full`` (a real device that is always full): argparse drops a failed help
    write and exits 0, and a buffered line fails only at exit; both are our error."""
    env = dict(os.environ)
    env.pop("PYTHONUNBUFFERED", None)
    if not buffered:
        env["PYTHONUNBUFFERED"] = "1"
    with open("/dev/full", "w") as full:
        result = subprocess.run(
            [sys.executable, "-m", "wgpu_skybox", *argv],
            stdout=full,
            stderr=subprocess.PIPE,
            text=True,
            env=env,
            timeout=60,
        )
    assert_clear_error(result.returncode, result.stderr, "No space left on device")


@pytest.mark.parametrize("stderr", ["full", "closed"])
def test_an_error_with_nowhere_to_say_it_still_exits_2(stderr):
    """A bad option with stderr full or closed: exit 2, no traceback, nothing on stdout."""
    with open("/dev/full", "w") as full:
        result = subprocess.run(
            [sys.executable, "-m", "wgpu_skybox", "snapshot", "o.png", "--fov", "999"],
            stdout=subprocess.PIPE,
            stderr=full if stderr == "full" else None,
            preexec_fn=(lambda: os.close(2)) if stderr == "closed" else None,
            text=True,
            timeout=60,
        )
    assert result.returncode == 2 and result.stdout == ""


# -- adapters, versions and usage ----------------------------------------------------------


def test_an_unknown_adapter_lists_the_adapters_there_are(device, capsys, tmp_path):
    from wgpu_skybox.gpu.device import adapter_name, list_adapters

    status, _, err = run_main(capsys, "plan", "--adapter", "no-such-gpu")
    assert status == 0  # plan needs no device
    out = tmp_path / "x.png"
    status, _, err = run_main(capsys, "snapshot", out, "--adapter", "no-such-gpu")
    assert_clear_error(status, err, "no-such-gpu", *(adapter_name(a) for a in list_adapters()))
    assert not out.exists()


def test_the_adapter_is_chosen_by_name_any_case_from_option_or_environment(device):
    result = run_cli("--version", env={"WGPU_SKYBOX_ADAPTER": " OpenGL "})
    assert result.returncode == 0 and "via OpenGL" in result.stdout
    result = run_cli("--version", "--adapter", "VULKAN", env={"WGPU_SKYBOX_ADAPTER": "opengl"})
    assert "via Vulkan" in result.stdout
    result = run_cli("--version")
    assert result.returncode == 0 and "via Vulkan" in result.stdout  # Vulkan before OpenGL


def test_hardware_adapters_come_before_software_ones():
    from wgpu_skybox.gpu.device import adapter_rank

    infos = [
        {"adapter_type": "CPU", "backend_type": "Vulkan"},
        {"adapter_type": "CPU", "backend_type": "OpenGL"},
        {"adapter_type": "IntegratedGPU", "backend_type": "Vulkan"},
        {"adapter_type": "DiscreteGPU", "backend_type": "OpenGL"},
        {"adapter_type": "DiscreteGPU", "backend_type": "Vulkan"},
        {"adapter_type": "Unknown", "backend_type": "Vulkan"},
    ]
    ranked = sorted(infos, key=adapter_rank)
    assert [(i["adapter_type"], i["backend_type"]) for i in ranked] == [
        ("DiscreteGPU", "Vulkan"),
        ("DiscreteGPU", "OpenGL"),
        ("IntegratedGPU", "Vulkan"),
        ("Unknown", "Vulkan"),
        ("CPU", "Vulkan"),
        ("CPU", "OpenGL"),
    ]


def test_an_adapter_by_its_number_is_the_nth_hardware_first():
    """WGPU_SKYBOX_ADAPTER=#N (a Ray worker's GPU): the N-th adapter in the order the
    ranking gives, from 0; past the last, an error that counts them."""
    from wgpu_skybox.gpu.device import UnknownAdapterError, choose_adapter

    class Adapter:
        def __init__(self, kind, name):
            self.info = {"adapter_type": kind, "backend_type": "Vulkan", "device": name}

    adapters = [
        Adapter("CPU", "llvmpipe"),
        Adapter("DiscreteGPU", "a"),
        Adapter("DiscreteGPU", "b"),
    ]
    assert [choose_adapter(adapters, f"#{n}").info["device"] for n in range(3)] == [
        "a",
        "b",
        "llvmpipe",
    ]
    with pytest.raises(UnknownAdapterError, match="no adapter #3 here: there are 3"):
        choose_adapter(adapters, "#3")


def test_version_names_the_package_wgpu_and_the_adapter(device, capsys):
    import wgpu

    import wgpu_skybox

    status, out, _ = run_main(capsys, "--version")
    assert status == 0
    assert f"wgpu-skybox {wgpu_skybox.__version__}" in out
    assert f"wgpu {wgpu.__version__}" in out and "adapter: llvmpipe" in out


def test_bare_command_prints_the_usage_with_the_commands(capsys):
    status, out, _ = run_main(capsys)
    assert status == 0
    for command in ("snapshot", "window", "plan", "bench"):
        assert command in out
    assert out.startswith("usage: wgpu-skybox")


def test_window_help_lists_the_keys_and_mouse_actions(capsys):
    with pytest.raises(SystemExit):
        main(["window", "--help"])
    out = capsys.readouterr().out
    for control in ("1 2 3 4", "Space", "F12", "Esc", "left-drag", "wheel", "paused"):
        assert control in out


@pytest.mark.parametrize("command", ["snapshot", "window", "plan", "bench"])
def test_every_option_has_help_that_shows_its_default(command, capsys):
    from wgpu_skybox.cli import build_parser

    parser = build_parser()
    sub = parser._subparsers._group_actions[0].choices[command]
    for action in sub._actions:
        if action.dest in ("help",) or not action.option_strings:
            continue
        assert action.help, f"{command} {action.option_strings} has no help"
        if action.nargs != 0:  # flags need no default
            assert "default" in action.help, f"{command} {action.option_strings}: {action.help}"


def test_bench_help_says_which_benchmark_runs_by_default(capsys):
    with pytest.raises(SystemExit):
        main(["bench", "--help"])
    assert "speed (the default" in capsys.readouterr().out


# -- the project's metadata ----------------------------------------------------------------


def test_python_version_and_the_version_number_are_stated_once():
    import tomllib

    import wgpu_skybox

    project = tomllib.loads((REPO / "pyproject.toml").read_text())
    assert project["project"]["requires-python"] == ">=3.11"  # tomllib is 3.11's
    assert project["tool"]["ruff"]["target-version"] == "py311"
    assert "version" not in project["project"] and project["project"]["dynamic"] == ["version"]
    assert project["tool"]["hatch"]["version"]["path"] == "wgpu_skybox/__init__.py"
    assert wgpu_skybox.__version__.count(".") == 2
    assert project["project"]["license"] == "BSD-2-Clause"
    assert "BSD 2-Clause" in (REPO / "LICENSE").read_text()


def test_ci_sets_ci_true_itself():
    script = (REPO / ".ci" / "run").read_text()
    assert "export CI=true" in script and "make test" in script


def test_the_repository_names_only_files_it_contains():
    tracked = subprocess.run(
        ["git", "ls-files"], cwd=REPO, capture_output=True, text=True, check=True
    ).stdout.split()
    for name in tracked:
        if name.endswith((".py", ".md", ".toml", ".wgsl")):
            text = (REPO / name).read_text()
            # Spelled in parts, so this test does not name them itself.
            for word in ("SPEC" + ".md", "SPEC" + " formula", ".." + "/shared"):
                assert word not in text, f"{name} mentions {word}"
    assert "docs/formulas.md" in tracked


@pytest.mark.parametrize(
    "arguments",
    [
        ["snapshot", "o.png", "--size", "64x48", "--material", "gold", "--msaa", "4"],
        ["snapshot", "o_%04d.png", "--frames", "0:3", "--sky-model", "atmosphere"],
        ["window", "--size", "320x240", "--max-frames", "3"],
        ["video", "o.mp4", "--seconds", "1", "--lossless"],
        ["web", "site", "--quality", "fine"],
        ["serve", "--port", "8001", "--quality", "fine"],
        ["export-sky", "sky.png", "--layout", "cross"],
        ["plan", "--scene", "docs/scenes/mirror.toml"],
        ["bench", "speed", "--frames", "5"],
    ],
)
def test_a_parser_of_the_named_command_alone_reads_it_as_the_whole_parser_does(arguments):
    """Start-up builds only the command it is given: the same options, defaults and
    values as the parser of every command."""
    from wgpu_skybox.cli import build_parser

    alone = build_parser(arguments)
    assert list(alone._subparsers._group_actions[0].choices) == [arguments[0]]
    assert vars(alone.parse_args(arguments)) == vars(build_parser().parse_args(arguments))


@pytest.mark.parametrize("arguments", [["--version"], ["--version", "--adapter", "vulkan"]])
def test_version_alone_builds_no_command_and_reads_as_the_whole_parser_does(arguments):
    from wgpu_skybox.cli import build_parser

    alone = build_parser(arguments)
    assert not alone._subparsers._group_actions[0].choices
    assert vars(alone.parse_args(arguments)) == vars(build_parser().parse_args(arguments))
