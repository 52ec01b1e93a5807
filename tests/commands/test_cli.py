"""The command-line contract (README, "The command line").

Successful runs and a few failures run as real subprocesses (the contract is about
what a process prints and exits with); the many bad-input cases run in-process
through ``main([...])``, which is the same code without a process start each.
"""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from wgpu_skybox import Camera, render

from helpers.images import read_png
from helpers.processes import run_cli

# In `make test-quick` (the representative subset), as well as in `make test`.
pytestmark = pytest.mark.quick

NO_GPU = {
    "VK_ICD_FILENAMES": "/nonexistent/icd.json",
    "VK_DRIVER_FILES": "/nonexistent/icd.json",
    "__EGL_VENDOR_LIBRARY_FILENAMES": "/nonexistent/egl.json",
}


def snapshot(tmp_path, *args, name="out.png"):
    """The PNG a real ``wgpu-skybox snapshot`` process writes, which prints nothing."""
    out = tmp_path / name
    result = run_cli("snapshot", out, *args)
    assert result.returncode == 0, result.stderr
    assert result.stdout == "" and result.stderr == ""
    return read_png(out)


def snapshot_in_process(tmp_path, *args, name="out.png"):
    """The same through ``main([...])`` in this process (no process start)."""
    from wgpu_skybox.cli import main

    out = tmp_path / name
    assert main(["snapshot", str(out), *map(str, args)]) == 0
    return read_png(out)


def test_defaults_write_a_640x480_png_and_print_nothing(device, tmp_path):
    image = snapshot(tmp_path)
    assert image.shape == (480, 640, 3)
    # The CLI is a thin layer: its PNG is the library's frame at t = 0, orbit camera.
    np.testing.assert_array_equal(image, render(time=0.0)[..., :3])
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.png"]  # no temp file left


def test_same_arguments_give_byte_identical_files(device, tmp_path):
    args = ("--time", "2.5", "--size", "200x100", "--material", "copper")
    snapshot(tmp_path, *args, name="a.png")  # a process, then this process: same bytes
    snapshot_in_process(tmp_path, *args, name="b.png")
    assert (tmp_path / "a.png").read_bytes() == (tmp_path / "b.png").read_bytes()


def test_frame_n_equals_time_n_over_60(device, tmp_path):
    by_frame = snapshot_in_process(tmp_path, "--frame", "90", "--size", "160x120", name="f.png")
    by_time = snapshot_in_process(tmp_path, "--time", "1.5", "--size", "160x120", name="t.png")
    np.testing.assert_array_equal(by_frame, by_time)
    assert not np.array_equal(by_time, snapshot_in_process(tmp_path, "--size", "160x120"))


def test_each_option_reaches_the_renderer(device, tmp_path):
    size = (120, 90)
    common = ("--size", "120x90", "--time", "4")
    cases = {
        "material": (("--material", "gold"), dict(material="gold")),
        "eye": (("--eye", "-3,1,2"), dict(camera=Camera(eye=(-3, 1, 2)))),
        "target": (
            ("--target", "0,2,0"),
            dict(camera=Camera.orbit(4.0, target=(0.0, 2.0, 0.0))),
        ),
        "fov": (("--fov", "40"), dict(camera=Camera.orbit(4.0, fov=40.0))),
        "near-far": (
            ("--near", "2", "--far", "9"),
            dict(camera=Camera.orbit(4.0, near=2.0, far=9.0)),
        ),
    }
    for name, (args, expected) in cases.items():
        image = snapshot_in_process(tmp_path, *common, *args, name=f"{name}.png")
        want = render(time=4.0, size=size, **expected)[..., :3]
        np.testing.assert_array_equal(image, want, err_msg=name)


def test_negative_values_work_in_both_spellings(device, tmp_path):
    spaced = snapshot(tmp_path, "--eye", "-3,1,-2", "--target", "-0.5,1,0", name="a.png")
    joined = snapshot_in_process(tmp_path, "--eye=-3,1,-2", "--target=-0.5,1,0", name="b.png")
    np.testing.assert_array_equal(spaced, joined)


# Float spellings Python's float() reads; the negative ones as a word of their own are
# what argparse alone takes for options ("--sun-elevation -5e-1": "expected one argument").
FLOAT_SPELLINGS = (
    "-5e-1", "-1.8e2", "-.5", "-1E3", "-5E+1", "-5.", "-0", "-0.0e0", "-1_0.2_5",
    "-\u0661\u0662", "+2e1", "3", ".5", "7e-3",
)  # fmt: skip


def _parsers_and_options(parser, path=()):
    """(command words, what it needs besides, option, its type) for every option of
    every command and bench's sub-commands, walked from the parser itself."""
    import argparse

    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield from _parsers_and_options(sub, (*path, name))
        elif action.option_strings and action.type is not None:
            needed = []  # the positionals, and the options a command requires (video's)
            for other in parser._actions:
                if not other.option_strings and not isinstance(other, argparse._SubParsersAction):
                    needed.append("out.png")
                elif other.required and other is not action:
                    needed += [other.option_strings[0], (other.choices or ["1"])[0]]
            yield path, needed, action.option_strings[0], action.type


def _recorded_main(monkeypatch, capsys):
    """``main`` whose commands record their parsed arguments instead of running."""
    from wgpu_skybox.cli import main
    from wgpu_skybox.commands import command_modules
    from wgpu_skybox.plan import memory

    seen = []
    for module in command_modules():
        monkeypatch.setattr(module, "run", seen.append)
    monkeypatch.setattr(memory, "set_budget", lambda megabytes: None)

    def run(*argv):
        seen.clear()
        try:
            status = main(list(argv))
        except SystemExit as exit:
            status = exit.code
        return status, (seen[0] if seen else None), capsys.readouterr().err

    return run


def test_every_float_option_of_every_command_reads_every_float_spelling(monkeypatch, capsys):
    from wgpu_skybox.cli import build_parser
    from wgpu_skybox.commands.options import finite, vector

    run = _recorded_main(monkeypatch, capsys)
    options = [o for o in _parsers_and_options(build_parser()) if o[3] in (finite, vector)]
    commands = {path[0] for path, *_ in options}
    assert commands == {
        "snapshot", "window", "video", "web", "serve", "export-sky", "batch", "plan", "bench"
    }  # fmt: skip
    assert len(options) >= 30, options
    for path, needed, option, kind in options:
        for spelling in FLOAT_SPELLINGS:
            word = f"{spelling},1,2" if kind is vector else spelling
            status, args, err = run(*path, *needed, option, word)
            case = f"{' '.join(path)} {option} {word}"
            assert status == 0 and args is not None, f"{case}: {err}"
            want = (float(spelling), 1.0, 2.0) if kind is vector else float(spelling)
            assert getattr(args, option[2:].replace("-", "_")) == want, case


def test_a_negative_word_reaches_the_options_own_check(monkeypatch, capsys):
    """Not "expected one argument": the value is read as the option's, and its own type
    says what is wrong with it (a count is whole, a float finite)."""
    from wgpu_skybox.cli import build_parser
    from wgpu_skybox.commands.options import finite

    run = _recorded_main(monkeypatch, capsys)
    cases = 0
    for path, needed, option, kind in _parsers_and_options(build_parser()):
        words = ("-inf", "-Infinity", "-nan") if kind is finite else ("-1E3", "-5e-1", "-.5")
        for word in words:
            status, _, err = run(*path, *needed, option, word)
            assert status == 2, f"{' '.join(path)} {option} {word}: {err}"
            (line,) = [line for line in err.splitlines() if "error:" in line]
            assert f"argument {option}" in line and repr(word) in line, line
            cases += 1
    assert cases >= 90
    # An option is still an option where a value was due.
    status, _, err = run("plan", "--sun-elevation", "--json")
    assert status == 2 and "argument --sun-elevation: expected one argument" in err


def test_the_issues_negative_exponents_reach_the_plan(capsys):
    from wgpu_skybox.cli import main

    for argv in (
        ["--sun-elevation", "-5e-1", "--sun-azimuth", "-1.8e2"],
        ["--sun-elevation=-5e-1", "--sun-azimuth=-1.8e2"],
    ):
        assert main(["plan", "--sky-model", "atmosphere", *argv]) == 0
        assert "(sun at -0.5 deg, azimuth -180;" in capsys.readouterr().out


def test_a_negative_exponent_eye_draws_the_frame_of_the_plain_one(device, tmp_path):
    spaced = snapshot_in_process(tmp_path, "--size", "64x48", "--eye", "-3e0,1,2", name="a.png")
    plain = snapshot_in_process(tmp_path, "--size", "64x48", "--eye=-3,1,2", name="b.png")
    np.testing.assert_array_equal(spaced, plain)


def test_the_console_script_is_the_same_program(device, tmp_path):
    script = shutil.which("wgpu-skybox", path=os.path.dirname(sys.executable))
    assert script, "the wgpu-skybox console script is not installed beside python"
    import subprocess

    out = tmp_path / "script.png"
    subprocess.run([script, "snapshot", out, "--size", "64x48"], check=True)
    np.testing.assert_array_equal(read_png(out), render(size=(64, 48))[..., :3])


BAD_INPUTS = {
    "missing OUT": [],
    "size zero": ["--size", "0x480"],
    "size one number": ["--size", "640"],
    "size negative": ["--size", "-5x3"],
    "size three numbers": ["--size", "640x480x2"],
    "size words": ["--size", "axb"],
    "size above the device limit": ["--size", "40000x10"],
    "time nan": ["--time", "nan"],
    "time inf": ["--time", "inf"],
    "time negative": ["--time", "-1"],
    "time absurd": ["--time", "1e300"],
    "time word": ["--time", "soon"],
    "frame negative": ["--frame", "-1"],
    "frame fraction": ["--frame", "1.5"],
    "frame too large": ["--frame", "2147483648"],
    "time and frame": ["--time", "1", "--frame", "2"],
    "unknown material": ["--material", "brass"],
    "eye two numbers": ["--eye", "1,2"],
    "eye nan": ["--eye", "1,2,nan"],
    "eye words": ["--eye", "a,b,c"],
    "eye absurd": ["--eye", "1e300,0,0"],
    "eye at the target": ["--eye", "0,0.9,0"],
    "eye at a given target": ["--eye", "1,2,3", "--target", "1,2,3"],
    "fov zero": ["--fov", "0"],
    "fov 180": ["--fov", "180"],
    "fov negative": ["--fov", "-10"],
    "near zero": ["--near", "0"],
    "near negative": ["--near", "-1"],
    "near equals far": ["--near", "5", "--far", "5"],
    "near beyond far": ["--near", "10", "--far", "1"],
    "far absurd": ["--far", "1e300"],
    "unknown option": ["--colour", "red"],
}


def main_in_process(capsys, *args):
    """(exit status, stdout, stderr) of ``wgpu-skybox ARGS`` run in this process."""
    from wgpu_skybox.cli import main

    try:
        status = main([str(a) for a in args])
    except SystemExit as exit:  # argparse's own errors exit through SystemExit
        status = exit.code
    out, err = capsys.readouterr()
    return status, out, err


@pytest.mark.parametrize("args", BAD_INPUTS.values(), ids=BAD_INPUTS.keys())
def test_bad_input_exits_2_with_an_error_line_and_writes_nothing(device, capsys, tmp_path, args):
    out = tmp_path / "out.png"
    status, stdout, stderr = main_in_process(capsys, "snapshot", *([out] if args else []), *args)
    assert status == 2, stderr
    assert "error:" in stderr and "Traceback" not in stderr
    assert stdout == ""
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("args", [[], ["--time", "nan"], ["--eye", "0,0.9,0"]])
def test_bad_input_in_a_real_process(tmp_path, args):
    out = tmp_path / "out.png"
    result = run_cli("snapshot", *([out] if args else []), *args)
    assert result.returncode == 2, result.stderr
    assert "error:" in result.stderr and "Traceback" not in result.stderr
    assert result.stdout == "" and list(tmp_path.iterdir()) == []


def test_bad_input_leaves_an_existing_file_untouched(tmp_path):
    out = tmp_path / "keep.png"
    out.write_bytes(b"precious")
    before = out.stat().st_mtime_ns
    result = run_cli("snapshot", out, "--fov", "0")
    assert result.returncode == 2
    assert out.read_bytes() == b"precious" and out.stat().st_mtime_ns == before
    assert list(tmp_path.iterdir()) == [out]


@pytest.mark.parametrize(
    "out,message",
    [
        ("missing-folder/out.png", "folder does not exist"),
        (".", "folder"),
        ("out.jpg", ".png"),
        # A trailing slash names a folder (pathlib would drop it and write out.png).
        ("out.png/", "ends in '/', a folder's"),
        ("a-file/out.png", "a-file' is a file, not a folder"),
    ],
)
def test_bad_output_paths(capsys, tmp_path, out, message):
    (tmp_path / "a-file").write_text("the user's")
    status, _, stderr = main_in_process(capsys, "snapshot", f"{tmp_path}/{out}")
    assert status == 2
    assert message in stderr and "Traceback" not in stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a-file"]


def test_an_unwritable_place_is_an_error_not_a_traceback(device):
    result = run_cli("snapshot", "/proc/wgpu-skybox-test.png", "--size", "8x8")
    assert result.returncode == 2, result.stderr
    assert "error:" in result.stderr and "Traceback" not in result.stderr
    assert not Path("/proc/wgpu-skybox-test.png").exists()


def test_no_gpu_adapter_is_a_clear_error(tmp_path):
    out = tmp_path / "out.png"
    result = run_cli("snapshot", out, env=NO_GPU)
    assert result.returncode == 2
    assert "error:" in result.stderr and "adapter" in result.stderr
    assert "mesa-vulkan-drivers" in result.stderr and "Traceback" not in result.stderr
    assert not out.exists()


def test_the_adapter_warning_is_silenced(tmp_path):
    env = {"XDG_RUNTIME_DIR": ""}
    result = run_cli("snapshot", tmp_path / "x.png", "--size", "8x8", env=env)
    assert result.returncode == 0 and result.stderr == ""


@pytest.mark.parametrize(
    "case", ["no home folder", "an empty HOME", "a relative cache folder", "a cache under a file"]
)
def test_the_drivers_shader_cache_warning_is_silenced_and_no_home_is_made(tmp_path, case):
    """Mesa prints 'Failed to create ... for shader cache' where its cache folder cannot be
    made (Debian's nobody has HOME=/nonexistent); it gets a private folder instead, and
    neither a home nor a cache folder is created where there was none."""
    (tmp_path / "a-file").write_text("the user's")
    env = {
        "no home folder": {"HOME": str(tmp_path / "nonexistent"), "XDG_CACHE_HOME": ""},
        "an empty HOME": {"HOME": "", "XDG_CACHE_HOME": ""},
        "a relative cache folder": {"XDG_CACHE_HOME": "relative/cache"},
        "a cache under a file": {"XDG_CACHE_HOME": str(tmp_path / "a-file" / "cache")},
    }[case]
    environment = {k: v for k, v in os.environ.items() if not k.startswith("MESA_SHADER_CACHE")}
    result = subprocess.run(
        [sys.executable, "-m", "wgpu_skybox", "snapshot", "x.png", "--size", "8x8"],
        capture_output=True,
        text=True,
        env={**environment, **env},
        cwd=tmp_path,
        timeout=120,
    )
    assert result.returncode == 0 and result.stderr == "", result.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a-file", "x.png"]


def test_help_lists_the_commands():
    result = run_cli("--help")
    assert result.returncode == 0
    for word in ("snapshot", "window", "bench"):
        assert word in result.stdout


def test_every_knob_is_an_option_and_a_scene_key(tmp_path):
    """A quality knob is declared once (settings.knob): the command line's option, its
    --help and the scene file's [settings] key all come from that declaration."""
    from wgpu_skybox.model.settings import quality_knobs

    knobs = quality_knobs()
    assert len(knobs) >= 12
    help_text = run_cli("snapshot", "--help").stdout
    for knob in knobs:
        if knob.metadata["only"] and "snapshot" not in knob.metadata["only"]:
            continue
        option = "--" + knob.name.replace("_", "-")
        assert option in help_text, option
    scene = tmp_path / "scene.toml"
    scene.write_text('[sky]\n[settings]\nquality = "fine"\nmsaa = 4\ncheckers = "x"\n')
    result = run_cli("plan", "--scene", scene)
    assert result.returncode == 2 and "unknown key 'checkers'" in result.stderr
    scene.write_text('[sky]\n[[sphere]]\n[floor]\n[settings]\nquality = "fine"\nmsaa = 4\n')
    from_file = json.loads(run_cli("plan", "--scene", scene, "--json").stdout)
    floor = next(p for p in from_file["passes"] if p["name"] == "floor")
    assert "checker-filtered" in floor["features"]  # the file's preset
    edges = [p["name"] for p in from_file["passes"] if "edges" in p["name"]]
    assert edges  # the fine preset's analytic edges
    overridden = json.loads(
        run_cli("plan", "--scene", scene, "--json", "--checker", "sharp").stdout
    )
    floor = next(p for p in overridden["passes"] if p["name"] == "floor")
    assert "checker" in floor["features"] and "checker-filtered" not in floor["features"]


def test_every_knob_has_a_group_and_study_values_its_own_check_takes():
    """A knob's metadata (settings.knob) names what it changes and what the studies
    sweep: a group of KNOB_GROUPS, and study values (a reference too) that RenderSettings
    takes, as each knob's own check refuses a value outside its range or choices."""
    from dataclasses import replace

    from wgpu_skybox.bench.accuracy import FRAME_GROUPS, GROUND_TRUTH, _settings_sweep
    from wgpu_skybox.model.settings import (
        KNOB_GROUPS,
        SEED_SETTINGS,
        knob,
        knobs,
        study_label,
        study_reference,
        study_row,
        study_values,
    )

    declared = knobs()
    assert len(declared) >= 17
    for group in KNOB_GROUPS:  # no group without a knob
        assert knobs(group), group
    for declared_knob in declared:
        name, meta = declared_knob.name, declared_knob.metadata
        assert meta["group"] in KNOB_GROUPS, name
        assert set(study_values(name, quick=True)) <= set(study_values(name)), name
        if meta["choices"]:
            assert set(study_values(name)) <= set(meta["choices"]), name
        values = list(study_values(name))
        if study_reference(name) is not None:
            values.append(study_reference(name))
        for value in values:
            assert getattr(replace(SEED_SETTINGS, **{name: value}), name) == value, name
        outside = 0 if declared_knob.type in (int, "int") else "no such value"
        with pytest.raises(ValueError, match=name):
            replace(SEED_SETTINGS, **{name: outside})
    with pytest.raises(ValueError, match="group must be one of"):
        knob(1, "a knob of no group", group="elsewhere")
    with pytest.raises(ValueError, match="name must be a quality knob"):
        study_values("prefilter")
    # The accuracy study: a row a study value of every knob of its groups, and a truth
    # of each one's reference.
    for quick in (True, False):
        rows = _settings_sweep(quick)
        for declared_knob in knobs(FRAME_GROUPS):
            name = declared_knob.name
            for value in study_values(name, quick):
                label = study_label(name, value)
                assert any(
                    r[0] == study_row(name) and label in r[1] and getattr(r[2], name) == value
                    for r in rows
                ), (name, value)
    for declared_knob in knobs(FRAME_GROUPS):
        reference = study_reference(declared_knob.name)
        expected = reference if reference is not None else declared_knob.default
        assert getattr(GROUND_TRUTH, declared_knob.name) == expected
    assert GROUND_TRUTH.supersample > 1 and study_values("supersample") == ()


def test_export_sky_offers_the_knobs_of_its_groups_and_no_other():
    """export-sky's knob options are those of its groups (export_sky.EXPORT_GROUPS), each
    in its section of --help: nothing about the frame."""
    from wgpu_skybox.cli import build_parser
    from wgpu_skybox.commands.export_sky import EXPORT_GROUPS
    from wgpu_skybox.model.settings import knobs

    parser = build_parser(["export-sky"])
    export = parser._subparsers._group_actions[0].choices["export-sky"]
    option = {"--" + k.name.replace("_", "-"): k for k in knobs()}
    offered = {o for action in export._actions for o in action.option_strings if o in option}
    groups = [g for section in EXPORT_GROUPS.values() for g in section]
    assert offered == {o for o, k in option.items() if k.metadata["group"] in groups}
    assert {"--texel-format", "--atmosphere-steps"} <= offered
    for section in export._action_groups:
        actions = section._group_actions
        knob_options = [o for a in actions for o in a.option_strings if o in option]
        if section.title in EXPORT_GROUPS:
            wanted = [k for g in EXPORT_GROUPS[section.title] for k in knobs(g)]
            assert knob_options == ["--" + k.name.replace("_", "-") for k in wanted]
        else:
            assert not knob_options, section.title


def test_without_an_adapter_named_the_primary_backends_are_asked_first(device):
    """A command that names no adapter asks Vulkan, Metal and D3D12 first; naming one
    that only the full listing has (OpenGL) still finds it."""
    env = {"WGPU_SKYBOX_ADAPTER": ""}
    first = run_cli("--version", env=env)
    assert first.returncode == 0 and "Vulkan" in first.stdout, first.stderr
    # Whether an OpenGL adapter exists is asked in a process like the command's: in this
    # one the answer can differ (a display another test started, adapters listed before).
    probe = subprocess.run(
        [
            sys.executable,
            "-c",
            "from wgpu_skybox.gpu.device import list_adapters; "
            "print(any(a.info.get('backend_type') == 'OpenGL' for a in list_adapters()))",
        ],
        capture_output=True,
        text=True,
        env={**os.environ, **env},
        timeout=120,
    )
    has_gl = probe.stdout.strip() == "True"
    gl = run_cli("--version", "--adapter", "opengl", env=env)
    if has_gl:
        assert gl.returncode == 0 and "OpenGL" in gl.stdout, gl.stderr
    else:  # no OpenGL driver on this machine: the error lists what there is
        assert gl.returncode == 2 and "the adapters here are" in gl.stderr
