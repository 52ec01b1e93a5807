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
