"""Round 4 of hostile input, the options: a knob that does not apply to the sky at hand,
exposure at every extreme and in every output, and outputs that cannot be written,
each refused before any work with one ``error:`` line (or a ValueError / TypeError
naming the argument in the library)."""

from __future__ import annotations

import pytest

from wgpu_skybox.cli import main


def run_main(capsys, *args):
    """(exit status, stdout, stderr) of the command line run in this process."""
    try:
        status = main([str(a) for a in args])
    except SystemExit as exit:  # argparse's own errors
        status = exit.code
    out, err = capsys.readouterr()
    return status, out, err


def assert_clear_error(status, err, *words):
    assert status == 2, err
    assert "Traceback" not in err
    lines = [line for line in err.splitlines() if "error:" in line]
    assert len(lines) == 1, err
    for word in words:
        assert word in lines[0], lines[0]


# -- 7. bench outputs are checked before the study ------------------------------------------

_BENCHES = {
    "speed": "wgpu_skybox.bench.speed.run_speed_bench",
    "scenes": "wgpu_skybox.bench.scenes.run_scene_bench",
    "accuracy": "wgpu_skybox.bench.accuracy.run_accuracy_bench",
    "atmosphere": "wgpu_skybox.bench.atmosphere_study.run_atmosphere_bench",
}


def _no_study(*args, **kwargs):
    raise AssertionError("the study ran before its outputs were checked")


@pytest.mark.parametrize(
    "which, option, out, words",
    [
        ("atmosphere", "--json", "/proc/j.json", ("takes no new file", "'/proc'")),
        ("atmosphere", "--plot", "/sys/p.png", ("takes no new file", "'/sys'")),
        ("accuracy", "--plot", "/sys/p.png", ("takes no new file", "'/sys'")),
        ("accuracy", "--json", "/proc/j.json", ("takes no new file", "'/proc'")),
        ("speed", "--json", "/proc/j.json", ("takes no new file", "'/proc'")),
        ("scenes", "--json", "/sys/j.json", ("takes no new file", "'/sys'")),
    ],
)
def test_bench_outputs_that_take_no_file_are_refused_before_the_study(
    capsys, monkeypatch, which, option, out, words
):
    """As root, /proc and /sys pass every permission check (os.access) yet take no new
    file: the 72-78 s atmosphere study ran, then failed to write. The folder is now tried
    for a file first; the study itself is replaced so that it cannot run here."""
    import importlib
    import os

    for path in _BENCHES.values():
        module, name = path.rsplit(".", 1)
        monkeypatch.setattr(importlib.import_module(module), name, _no_study)
    status, stdout, err = run_main(capsys, "bench", which, option, out)
    if os.geteuid() != 0:  # another user is refused by the permission bits already
        words = ("not writable",)
    assert_clear_error(status, err, *words)
    assert stdout == ""  # nothing of a study was printed: no row, no progress


def test_the_folder_probe_leaves_nothing_behind(tmp_path):
    from wgpu_skybox.atomic_file import check_output_path

    (tmp_path / "kept.png").write_bytes(b"the user's")
    assert check_output_path(tmp_path / "new.png") == tmp_path / "new.png"
    assert check_output_path(tmp_path / "kept.png") == tmp_path / "kept.png"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["kept.png"]
    assert (tmp_path / "kept.png").read_bytes() == b"the user's"


# -- 4. one rule for exposure: the frame's, the export's ------------------------------------

_BAD_EXPOSURES = {
    "zero": (0.0, ValueError, r"lie in 1e-06\.\.1e\+06"),
    "negative": (-1.0, ValueError, r"lie in 1e-06\.\.1e\+06"),
    "past the bound": (1e300, ValueError, r"lie in 1e-06\.\.1e\+06"),
    "NaN": (float("nan"), ValueError, "finite"),
    "infinite": (float("inf"), ValueError, "finite"),
    "a string": ("2", TypeError, "a number"),
    "a bool": (True, TypeError, "a number"),
}


@pytest.mark.parametrize("case", list(_BAD_EXPOSURES))
def test_a_bad_exposure_is_refused_by_the_sky_and_by_the_export(tmp_path, case):
    """The library's export took NaN and -1.0 and wrote, and "2" raised numpy's
    UFuncTypeError: exposure enters a sky (frame, window, page) and an export by the same
    check, which names it, before any work."""
    from dataclasses import replace

    from wgpu_skybox import Sky
    from wgpu_skybox.scene import SEED_SCENE
    from wgpu_skybox.sky_export import export_sky

    value, kind, words = _BAD_EXPOSURES[case]
    with pytest.raises(kind, match=rf"exposure must .*{words}"):
        Sky(model="atmosphere", exposure=value)
    scene = replace(SEED_SCENE, sky=Sky(model="atmosphere", face_size=4))
    with pytest.raises(kind, match=rf"exposure must .*{words}"):
        export_sky(tmp_path / "out.png", "cross", scene, "seed", tone_map="aces", exposure=value)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("value", ["0", "-1", "1e300", "1e7", "1e-7"])
@pytest.mark.parametrize("command", ["export-sky", "snapshot"])
def test_a_bad_exposure_on_the_command_line_is_one_error_line(capsys, tmp_path, command, value):
    """--exposure 1e300 wrote a PNG with six lines of numpy warnings, 0 and -1 a PNG."""
    out = tmp_path / "out.png"
    where = ["--layout", "cross", "--size", "4", "--tone-map", "aces"]
    if command == "snapshot":
        where = ["--size", "8x6"]
    status, _, err = run_main(
        capsys, command, out, *where, "--sky-model", "atmosphere", f"--exposure={value}"
    )
    assert_clear_error(status, err, "exposure must lie in 1e-06..1e+06")
    assert "Warning" not in err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    "out, extra, words",
    [
        ("sky.exr", ["--sky-model", "atmosphere"], "an .exr file keeps the sky's linear"),
        ("sky.hdr", ["--sky-model", "atmosphere"], "an .hdr file keeps the sky's linear"),
        ("sky.exr", ["--texel-format", "rgba16float"], "an .exr file keeps"),
        ("sky.png", [], "an 8-bit sky is written as it is"),
    ],
)
def test_an_exposure_that_would_change_nothing_is_an_error(capsys, tmp_path, out, extra, words):
    """--exposure 5 on an .exr export was dropped without a word: a float file holds the
    sky's radiance as it is, and an 8-bit sky is not tone mapped."""
    args = ["export-sky", tmp_path / out, "--layout", "cross", "--size", "4", *extra]
    status, _, err = run_main(capsys, *args, "--exposure", "5")
    assert_clear_error(status, err, "--exposure applies to an 8-bit PNG of an HDR sky", words)
    assert list(tmp_path.iterdir()) == []


def test_an_exported_png_of_the_physical_sky_is_exposed_as_the_frame_is(device, tmp_path):
    """Its --help says "default: the scene's", yet the PNG used exposure 1: a mean of 6
    levels where the frame's sky is 34. Each texel is now the float cube's, at the
    scene's exposure (10 for the atmosphere), through ACES and the scene's encoding."""
    from dataclasses import replace

    import numpy as np
    from colour_reference import srgb_encode, tone_map
    from conftest import read_png

    from wgpu_skybox import Sky
    from wgpu_skybox.plan import make_plan
    from wgpu_skybox.scene import ATMOSPHERE_EXPOSURE, SEED_SCENE
    from wgpu_skybox.sky_export import export_sky, sky_layers

    scene = replace(SEED_SCENE, sky=Sky(model="atmosphere", face_size=16))
    assert scene.sky.exposure == ATMOSPHERE_EXPOSURE == 10.0
    export_sky(tmp_path / "sky.png", "cross", scene, "seed", device, tone_map="aces")
    image = read_png(tmp_path / "sky.png")[..., :3].astype(np.float64)
    layers = sky_layers(scene, "seed", device).astype(np.float64)
    mapped = tone_map("aces", layers[4, :, ::-1], ATMOSPHERE_EXPOSURE)  # +Z, mirrored
    if make_plan(scene).color == "srgb":
        mapped = srgb_encode(mapped)
    n = 16
    front = image[n : 2 * n, n : 2 * n]
    assert np.abs(front - 255 * mapped).max() <= 1.0
    # The same as an explicit --exposure 10, and not what exposure 1 gives.
    export_sky(tmp_path / "ten.png", "cross", scene, "seed", device, tone_map="aces", exposure=10)
    assert (tmp_path / "ten.png").read_bytes() == (tmp_path / "sky.png").read_bytes()
    export_sky(tmp_path / "one.png", "cross", scene, "seed", device, tone_map="aces", exposure=1)
    dim = read_png(tmp_path / "one.png")[..., :3].astype(np.float64)[n : 2 * n, n : 2 * n]
    assert front.mean() > dim.mean() + 10
