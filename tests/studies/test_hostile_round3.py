"""Round 3 of hostile input: the newer commands under full disks, file-size limits,
signals, names that are not UTF-8, hostile requests and library misuse, each tested the
way it was found (real processes, real limits, real sockets)."""

from __future__ import annotations

import itertools
import os
import resource
import signal
import socket
import struct
import subprocess
import sys
import threading
import time
import urllib.error
import urllib.request

import numpy as np
import pytest
from PIL import Image

from wgpu_skybox.skies.images import FACE_NAMES

from helpers import REPO
from helpers.processes import run_cli


def file_size_limit(limit: int):
    """A ``preexec_fn`` doing what ``prlimit --fsize=LIMIT`` does: no more than ``limit``
    bytes a file, SIGXFSZ left at its default (which kills a process that ignores it not)."""

    def apply():
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))

    return apply


def cli_process(*args, preexec_fn=None, env=None):
    environment = dict(os.environ, PYTHONUNBUFFERED="1", **(env or {}))
    return subprocess.Popen(
        [sys.executable, "-m", "wgpu_skybox", *map(str, args)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        preexec_fn=preexec_fn,
        env=environment,
    )


def face_sizes(folder) -> set:
    return {Image.open(folder / f"{name}.png").size for name in FACE_NAMES}


def hidden_leftovers(folder) -> list:
    return [p.name for p in folder.iterdir() if p.name.startswith(".")]


# -- 1. a set of faces is written whole or not at all -------------------------------------


def test_a_file_size_limit_leaves_no_partial_face_set(device, tmp_path):
    """prlimit --fsize under export-sky --layout faces: 4 of 6 faces were left; now
    none, an exit 2 saying why, and nothing hidden left behind. (At 1024 texels the
    seed's pz face takes 173 kB, the others less.)"""
    process = cli_process(
        "export-sky", tmp_path / "cc", "--layout", "faces", "--size", 1024,
        preexec_fn=file_size_limit(100_000),
    )  # fmt: skip
    _, err = process.communicate(timeout=120)
    assert process.returncode == 2, err
    assert b"error:" in err and b"Traceback" not in err
    assert not (tmp_path / "cc").exists()
    assert hidden_leftovers(tmp_path) == []


def test_replacing_a_set_when_the_disk_fills_keeps_the_old_one(device, tmp_path):
    """An 8-pixel set, then a 1024-pixel one that cannot fit: the 8-pixel set stays whole."""
    assert run_cli("export-sky", tmp_path / "cc", "--layout", "faces", "--size", 8).returncode == 0
    process = cli_process(
        "export-sky", tmp_path / "cc", "--layout", "faces", "--size", 1024,
        preexec_fn=file_size_limit(100_000),
    )  # fmt: skip
    _, err = process.communicate(timeout=120)
    assert process.returncode == 2, err
    assert face_sizes(tmp_path / "cc") == {(8, 8)}
    assert hidden_leftovers(tmp_path) == []


@pytest.mark.parametrize("delay", [1.0, 2.5, 4.0, 6.0])
def test_ctrl_c_during_an_export_leaves_the_old_set_or_the_new_one(device, tmp_path, delay):
    """WGPU_SKYBOX_CACHE=0 export-sky cc --layout faces --size 1536, Ctrl-C part way:
    never a mix of old and new faces, never a partial set, nothing hidden left."""
    assert run_cli("export-sky", tmp_path / "cc", "--layout", "faces", "--size", 8).returncode == 0
    process = cli_process(
        "export-sky", tmp_path / "cc", "--layout", "faces", "--size", 1536,
        env={"WGPU_SKYBOX_CACHE": "0"},
    )  # fmt: skip
    time.sleep(delay)
    process.send_signal(signal.SIGINT)
    _, err = process.communicate(timeout=120)
    assert b"Traceback" not in err, err
    assert process.returncode in (0, 130, -signal.SIGINT), err
    sizes = face_sizes(tmp_path / "cc")
    assert sizes in ({(8, 8)}, {(1536, 1536)}), sizes
    assert sizes == {(1536, 1536)} if process.returncode == 0 else True
    assert hidden_leftovers(tmp_path) == []


# -- 2. names that are not UTF-8, 3. messages that mislead -----------------------------------


NOT_UTF8 = os.fsdecode(b"sn\xff")


@pytest.mark.parametrize(
    "command",
    [
        ("snapshot", NOT_UTF8 + ".png", "--size", "16x12"),
        ("export-sky", NOT_UTF8, "--layout", "faces", "--size", "8"),
        ("video", NOT_UTF8 + ".mp4", "--seconds", "0.05", "--size", "16x12"),
        ("web", NOT_UTF8),
    ],
    ids=["snapshot", "export-sky", "video", "web"],
)
def test_names_that_are_not_utf8_are_written(device, tmp_path, command):
    """snapshot $'sn\\xff.png' failed with "'utf-8' codec can't encode character"."""
    result = subprocess.run(
        [sys.executable, "-m", "wgpu_skybox", *command],
        capture_output=True,
        cwd=tmp_path,
        timeout=120,
    )
    assert result.returncode == 0, result.stderr
    assert os.fsencode(command[1]) in os.listdir(os.fsencode(tmp_path))


def test_a_bad_name_that_is_not_utf8_is_shown_escaped(tmp_path):
    bad = os.fsencode(tmp_path) + b"/no\xffdir/out.png"
    result = subprocess.run(
        [sys.executable, "-m", "wgpu_skybox", "snapshot", bad], capture_output=True, timeout=60
    )
    assert result.returncode == 2
    assert b"no\\xffdir" in result.stderr and len(result.stderr.strip().splitlines()) == 1


def test_a_name_with_a_newline_gives_one_error_line(tmp_path):
    result = run_cli("snapshot", tmp_path / "no\ndir" / "out.png")
    assert result.returncode == 2
    assert result.stderr.count("\n") == 1 and "no\\ndir" in result.stderr


def test_a_folder_in_a_frames_place_is_named_not_the_temporary(device, tmp_path):
    """mkdir seq/o_0001.png; snapshot 'seq/o_%04d.png' --frames 0:3 named the temporary."""
    (tmp_path / "o_0001.png").mkdir()
    result = run_cli("snapshot", tmp_path / "o_%04d.png", "--frames", "0:3", "--size", "16x12")
    assert result.returncode == 2
    assert "o_0001.png" in result.stderr and ".tmp" not in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1


def test_video_with_a_missing_ffmpeg_says_so(tmp_path):
    """IMAGEIO_FFMPEG_EXE=/nonexistent/ffmpeg: "is the disk full?" was the message."""
    result = run_cli(
        "video", tmp_path / "o.mp4", "--seconds", "0.05", "--size", "16x12",
        env={"IMAGEIO_FFMPEG_EXE": "/nonexistent/ffmpeg"},
    )  # fmt: skip
    assert result.returncode == 2 and "disk" not in result.stderr
    assert "IMAGEIO_FFMPEG_EXE" in result.stderr and "/nonexistent/ffmpeg" in result.stderr
    assert os.listdir(tmp_path) == []


def test_video_on_a_full_disk_is_one_line_and_no_file(device, tmp_path):
    """ffmpeg's own lines stay off the terminal; its exit status decides (a full disk at
    the trailer once left a truncated file and exit 0)."""
    process = cli_process(
        "video", tmp_path / "o.mp4", "--seconds", "1", "--size", "320x240",
        preexec_fn=file_size_limit(40_000),
    )  # fmt: skip
    _, err = process.communicate(timeout=120)
    lines = err.decode().strip().splitlines()
    assert process.returncode == 2 and len(lines) == 1, lines
    assert "o.mp4" in lines[0] and "ffmpeg" in lines[0]
    assert os.listdir(tmp_path) == []


# -- 4. web and the user's files -----------------------------------------------------------


def test_web_through_a_link_writes_the_target_and_keeps_the_link(tmp_path):
    (tmp_path / "st").mkdir()
    (tmp_path / "lk").symlink_to("st")
    for _ in range(2):  # once new, once replacing its own site
        assert run_cli("web", tmp_path / "lk").returncode == 0
    assert (tmp_path / "lk").is_symlink() and os.readlink(tmp_path / "lk") == "st"
    assert (tmp_path / "st" / "index.html").is_file()
    assert sorted(os.listdir(tmp_path)) == ["lk", "st"]  # nothing hidden left


def test_web_refuses_a_folder_holding_files_it_did_not_write(tmp_path):
    site = tmp_path / "site"
    assert run_cli("web", site).returncode == 0
    (site / "notes.txt").write_text("mine")
    result = run_cli("web", site)
    assert result.returncode == 2 and "notes.txt" in result.stderr
    assert (site / "notes.txt").read_text() == "mine"
    project = tmp_path / "project"
    (project / "src").mkdir(parents=True)
    (project / "README.md").write_text("my project")
    (project / "scene.json").write_bytes((site / "scene.json").read_bytes())
    result = run_cli("web", project)
    assert result.returncode == 2 and "README.md" in result.stderr
    assert (project / "README.md").read_text() == "my project"


# -- 5. serve under bad requests -------------------------------------------------------------


@pytest.fixture
def served(tmp_path):
    from wgpu_skybox.web.server import SiteServer

    folder = tmp_path / "site"
    folder.mkdir()
    (folder / "index.html").write_text("<p>hi</p>")
    (folder / "big.bin").write_bytes(os.urandom(4 << 20))
    (tmp_path / "secret.txt").write_text("not for the web")
    (folder / "leak.txt").symlink_to(tmp_path / "secret.txt")
    server = SiteServer(folder, 0)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    yield server
    server.shutdown()
    server.server_close()


def _status(server, path) -> int:
    try:
        return urllib.request.urlopen(server.url[:-1] + path, timeout=10).status
    except urllib.error.HTTPError as error:
        return error.code


def test_serve_answers_bad_requests_with_a_status_and_one_line(served, capfd):
    assert _status(served, "/%00") == 400  # was a ValueError traceback
    assert _status(served, "/leak.txt") == 404  # a link out of the folder
    assert _status(served, "/..%2f..%2fsecret.txt") == 404
    assert _status(served, "/") == 200 and _status(served, "/index.html") == 200
    err = capfd.readouterr().err
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 3 and all(line.startswith("serve: 40") for line in lines), err
    assert "Traceback" not in err


def test_serve_is_quiet_when_a_client_goes_away(served, capfd):
    for _ in range(5):  # a cancelled page load: the connection reset mid-answer
        client = socket.create_connection(served.server_address)
        client.sendall(b"GET /big.bin HTTP/1.1\r\nHost: x\r\n\r\n")
        client.recv(100)
        client.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0))
        client.close()
    time.sleep(0.5)
    assert _status(served, "/index.html") == 200
    err = capfd.readouterr().err
    assert "Traceback" not in err and "Error" not in err, err


# -- 6. library argument checks --------------------------------------------------------------


@pytest.mark.parametrize(
    "call, kind, words",
    [
        (lambda: __import__("wgpu_skybox").Sky(image=123), TypeError, "image must be a file path"),
        (lambda: __import__("wgpu_skybox").Sky(image=b"sky.png"), TypeError, "image"),
        (lambda: __import__("wgpu_skybox").Sky(faces=[None] * 6), TypeError, "each of faces"),
        (lambda: __import__("wgpu_skybox").Sky(faces=6), TypeError, "faces must be"),
        (lambda: __import__("wgpu_skybox").Sky(faces={"px": "a"}), TypeError, "faces must be"),
        (lambda: __import__("wgpu_skybox").Sky(faces=""), ValueError, "faces must not be empty"),
        (lambda: __import__("wgpu_skybox").Sky(faces=["a.png"] * 5), ValueError, "not 5"),
        (
            lambda: __import__("wgpu_skybox").write_frames("o_%04d.png", range(0)),
            ValueError,
            "frames",
        ),
        (
            lambda: __import__("wgpu_skybox").write_frames("o_%04d.png", range(5, 1)),
            ValueError,
            "frames",
        ),
        (lambda: __import__("wgpu_skybox").write_frames(None, range(3)), TypeError, "pattern"),
        (
            lambda: __import__("wgpu_skybox").render_frames("0:3"),
            TypeError,
            "frames must be a range",
        ),
        (lambda: __import__("wgpu_skybox").sky([0, 0, 0]), ValueError, "non-zero"),
        (lambda: __import__("wgpu_skybox").parse_scene("", folder=123), TypeError, "folder"),
    ],
    ids=lambda value: value if isinstance(value, str) else "",
)
def test_library_calls_are_checked_when_made(call, kind, words):
    with pytest.raises(kind, match=words.replace("must not be empty", "must not be an empty")):
        call()


def test_the_sky_function_normalises_its_directions():
    from wgpu_skybox import sky

    assert np.array_equal(sky([0, 5, 0]), sky([0, 1, 0]))
    huge = sky([1e308, 1e308, 0])
    assert np.all(np.isfinite(huge)) and np.allclose(huge, sky([1, 1, 0]))


def test_export_sky_checks_its_scene():
    from wgpu_skybox.outputs.sky_export import export_sky

    with pytest.raises(TypeError, match="scene"):
        export_sky("out", "faces", scene="seed", settings="seed")


# -- 7. every combination the plan accepts renders ---------------------------------------------


@pytest.fixture(scope="module")
def sky_files(tmp_path_factory):
    import OpenEXR

    folder = tmp_path_factory.mktemp("skies")
    rng = np.random.default_rng(0)
    Image.fromarray((rng.random((32, 64, 3)) * 255).astype(np.uint8)).save(folder / "p8.png")
    hdr = (rng.random((32, 64, 3)) * 4).astype(np.float32)
    with OpenEXR.File({"compression": OpenEXR.ZIP_COMPRESSION}, {"RGB": hdr}) as file:
        file.write(str(folder / "p16.exr"))
    return folder


@pytest.mark.parametrize("sky_kind", ["procedural", "8-bit image", "hdr image", "none"])
def test_every_combination_the_plan_accepts_renders(device, sky_files, sky_kind):
    """A rough sphere with --texel-format rgba32float failed with "Unable to find entry
    point 'cs_prefilter_rgba32float'": the whole product, each at a small size."""
    from wgpu_skybox import RenderSettings, Scene, Sky, Sphere, make_plan, render

    sky = {
        "procedural": Sky(face_size=16),
        "8-bit image": Sky(image=str(sky_files / "p8.png")),
        "hdr image": Sky(image=str(sky_files / "p16.exr")),
        "none": None,
    }[sky_kind]
    product = itertools.product(
        ("rgba8unorm", "rgba16float", "rgba32float"), (0.0, 0.5), (1, 4), ("analytic", "mesh"),
        ("seed", "srgb"),
    )  # fmt: skip
    rendered = 0
    for texel_format, roughness, msaa, sphere, color in product:
        scene = Scene(sky=sky, spheres=(Sphere(roughness=roughness),), color=color)
        settings = RenderSettings(texel_format=texel_format, msaa=msaa, sphere=sphere)
        try:
            make_plan(scene, settings)
        except ValueError:
            continue  # refused up front, as the CLI does: not a combination it accepts
        image = render(scene=scene, settings=settings, size=(16, 12))
        assert image.shape == (12, 16, 4)
        rendered += 1
    assert rendered == 48  # every one of them is accepted, and so drawn


# -- 8. a signal inside a C extension's import ------------------------------------------------

_SIGNAL_INSIDE_NUMPY = """
import os, signal, sys, time


class SignalInsideNumpy:  # a real SIGINT while numpy's C core is being imported
    def find_spec(self, name, path, target=None):
        if name.endswith("_multiarray_umath"):
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.05)
        return None


sys.meta_path.insert(0, SignalInsideNumpy())
sys.argv = ["wgpu-skybox", "snapshot", sys.argv[1]]
from wgpu_skybox.entry import run

run()
"""


def test_a_signal_inside_numpys_import_ends_quietly(tmp_path):
    """It turned into "ImportError: PyCapsule_Import could not import module datetime"."""
    result = subprocess.run(
        [sys.executable, "-c", _SIGNAL_INSIDE_NUMPY, str(tmp_path / "out.png")],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert result.returncode == 130, result.stderr
    assert "Traceback" not in result.stderr and "ImportError" not in result.stderr
    assert os.listdir(tmp_path) == []


# A SIGINT sent from inside wgpu-py's GPUDevice constructor (a profile hook sees it called):
# a moment the start-up sweep below once hit under load (its step 116, 0.58 s in).
_SIGNAL_IN_THE_DEVICES_CONSTRUCTOR = """
import os, signal, sys
from wgpu_skybox.cli import main

def hook(frame, event, arg):
    code = frame.f_code
    if event == "call" and code.co_name == "__init__" and "wgpu" in code.co_filename:
        if type(frame.f_locals.get("self")).__name__ == "GPUDevice":
            sys.setprofile(None)
            os.kill(os.getpid(), signal.SIGINT)

sys.setprofile(hook)
status = main(["snapshot", sys.argv[1], "--size", "8x8"])
print(status, os.path.exists(sys.argv[1]))
"""


def test_ctrl_c_inside_the_devices_constructor_waits_for_it_and_is_quiet(tmp_path):
    """Raised there, the interrupt left a half-made device whose ``__del__`` printed
    "Exception ignored ... no attribute '_poller'"; it is held until the constructor
    returns, then ends the command as any Ctrl-C does."""
    out = tmp_path / "o.png"
    result = subprocess.run(
        [sys.executable, "-c", _SIGNAL_IN_THE_DEVICES_CONSTRUCTOR, str(out)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.split() == ["130", "False"]  # interrupted, nothing written
    assert result.stderr == ""


_START_CHAIN = ("__init__.py", "__main__.py", "entry.py", "interrupts.py")


def _before_the_handlers(text: str) -> bool:
    """A KeyboardInterrupt traceback from the start-up chain alone (before the handlers
    were installed), or the interpreter's own fatal report of a signal during its start."""
    if "Traceback" not in text:
        return False
    if text.startswith("Fatal Python error: init_") and "wgpu_skybox" not in text:
        # The signal came while the interpreter itself was still starting (its own
        # streams, not yet any line of ours): CPython reports that as fatal itself.
        return True
    frames = [line for line in text.splitlines() if line.strip().startswith("File ")]
    ours = [line for line in frames if "wgpu_skybox" in line]
    early = all(any(name in line for name in _START_CHAIN) for line in ours)
    return early and text.strip().endswith("KeyboardInterrupt")


_SIGNAL_IN_SET_NAME = """
import os, signal, sys, time
import wgpu_skybox.cli as cli
import wgpu_skybox.entry as entry

class Field:
    def __set_name__(self, owner, name):  # as a dataclass's fields are named
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(2)

def main():
    class Camera:
        up = Field()
    return 0

cli.main = main
entry.run()
"""


@pytest.mark.quick
def test_a_signal_inside_a_class_body_s_set_name_exits_quietly():
    """The sweep below once caught SIGINT while a dataclass was being made during an
    import: Python 3.11 wraps an exception raised in ``__set_name__`` in a RuntimeError,
    which went past the interrupt's handler and printed both tracebacks. A signal's
    exception behind another is the signal's: 130 and nothing printed."""
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    done = subprocess.run(
        [sys.executable, "-c", _SIGNAL_IN_SET_NAME], capture_output=True, timeout=60, env=env
    )
    assert done.returncode == 130, done.stderr.decode()
    assert done.stderr == b"", done.stderr.decode()


@pytest.mark.slow
def test_a_signal_swept_over_start_up_under_load_never_prints_a_traceback(device, tmp_path):
    """SIGINT every 5 ms over the first 0.6 s of a snapshot, two CPU burners beside it."""
    burners = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(2)]
    try:
        for step in range(0, 121):
            out = tmp_path / f"o{step}.png"
            process = cli_process("snapshot", out, "--size", "32x24")
            time.sleep(step * 0.005)
            process.send_signal(signal.SIGINT)
            _, err = process.communicate(timeout=60)
            text = err.decode(errors="replace")
            if process.returncode == 0:
                continue  # finished before the signal
            # Python's own first moments, before the handlers go in (the interpreter,
            # then our package's and entry's few lines), print its interrupt as for any
            # script; from then on, nothing may be printed.
            if _before_the_handlers(text):
                continue
            assert "Traceback" not in text, (step, text)
            assert process.returncode in (130, -signal.SIGINT), (step, text)
    finally:
        for burner in burners:
            burner.kill()
            burner.wait()
    leftovers = [p for p in os.listdir(tmp_path) if p.startswith(".")]
    assert leftovers == []


# -- 9. the window and the page ------------------------------------------------------------------


def test_the_page_keeps_its_status_to_one_line_and_h_hides_it():
    page = (REPO / "wgpu_skybox" / "web" / "page" / "index.html").read_text()
    assert "white-space: nowrap" in page and "text-overflow: ellipsis" in page
    assert "body.quiet #status" in page and "H hide" in page
    modules = sorted((REPO / "wgpu_skybox" / "web" / "page").glob("*.js"))
    script = "\n".join(module.read_text() for module in modules)
    assert "hide status" in script
    assert "requestAnimationFrame never ran" in script
