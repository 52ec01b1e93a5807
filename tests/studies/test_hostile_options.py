"""Round 4 of hostile input, the options: a knob that does not apply to the sky at hand,
exposure at every extreme and in every output, and outputs that cannot be written,
each refused before any work with one ``error:`` line (or a ValueError / TypeError
naming the argument in the library)."""

from __future__ import annotations

import pytest

from wgpu_skybox.model.settings import knob_names

from helpers.processes import assert_clear_error, run_main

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
    from wgpu_skybox.runtime.atomic_file import check_output_path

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
    from wgpu_skybox.model.scene import SEED_SCENE
    from wgpu_skybox.outputs.sky_export import export_sky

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


@pytest.mark.parametrize("value", ["garbage", "AUTO", "auto10", ""])
@pytest.mark.parametrize("command", ["export-sky", "snapshot", "plan"])
def test_an_exposure_neither_auto_nor_a_number_is_one_error_line(capsys, tmp_path, command, value):
    """--exposure takes "auto" or a number: any other word is exit 2, one line naming
    both, nothing written."""
    out = [tmp_path / "out.png"]
    where = ["--layout", "cross", "--size", "4", "--tone-map", "aces"]
    if command != "export-sky":
        where = ["--size", "8x6"] if command == "snapshot" else []
        out = out if command == "snapshot" else []
    status, _, err = run_main(
        capsys, command, *out, *where, "--sky-model", "atmosphere", f"--exposure={value}"
    )
    assert_clear_error(status, err, "argument --exposure", 'expected "auto" or a finite number')
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("command", ["snapshot", "plan"])
def test_exposure_auto_on_an_8_bit_sky_is_one_error_line(capsys, tmp_path, command):
    """The seed's sky is not tone mapped: auto is refused there as a number is."""
    out = [tmp_path / "out.png"] if command == "snapshot" else []
    status, _, err = run_main(capsys, command, *out, "--exposure", "auto")
    assert_clear_error(status, err, "--tone-map and --exposure apply to HDR skies")
    assert list(tmp_path.iterdir()) == []


def test_an_exported_png_under_auto_is_exposed_by_the_frame_s_rule(device, tmp_path):
    """The physical sky's default "auto" in an 8-bit export: the rule of skies/exposure.py
    applied to the harmonics the GPU computed for this sky, as the frame applies it."""
    from dataclasses import replace

    import numpy as np

    from wgpu_skybox import Sky
    from wgpu_skybox.model.atmosphere import Atmosphere
    from wgpu_skybox.model.scene import SEED_SCENE
    from wgpu_skybox.outputs.sky_export import export_sky, sky_layers_and_light
    from wgpu_skybox.plan.make import make_plan
    from wgpu_skybox.skies.exposure import auto_exposure

    from helpers.colour_reference import srgb_encode, tone_map
    from helpers.images import read_png

    sky = Sky(atmosphere=Atmosphere(sun_elevation=-6.0), face_size=16)
    scene = replace(SEED_SCENE, sky=sky)
    assert scene.sky.exposure == "auto"
    export_sky(tmp_path / "sky.png", "cross", scene, "seed", device, tone_map="aces")
    layers, light = sky_layers_and_light(scene, "seed", device)
    exposure = auto_exposure(light)
    assert 1e3 < exposure < 1e5  # dusk: thousands of times noon's 2
    image = read_png(tmp_path / "sky.png")[..., :3].astype(np.float64)
    n = 16
    front = image[n : 2 * n, n : 2 * n]
    mapped = tone_map("aces", layers[4, :, ::-1].astype(np.float64), exposure)  # +Z, mirrored
    if make_plan(scene).color == "srgb":
        mapped = srgb_encode(mapped)
    assert np.abs(front - 255 * mapped).max() <= 1.0
    export_sky(
        tmp_path / "given.png", "cross", scene, "seed", device, tone_map="aces", exposure="auto"
    )
    assert (tmp_path / "given.png").read_bytes() == (tmp_path / "sky.png").read_bytes()
    assert front.mean() > 20  # not the black dusk a fixed 10 gives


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
    scene's exposure (here a fixed 10; "auto" has its own test), through ACES and the
    scene's encoding."""
    from dataclasses import replace

    import numpy as np

    from wgpu_skybox import Sky
    from wgpu_skybox.model.scene import SEED_SCENE
    from wgpu_skybox.outputs.sky_export import export_sky, sky_layers
    from wgpu_skybox.plan.make import make_plan

    from helpers.colour_reference import srgb_encode, tone_map
    from helpers.images import read_png

    scene = replace(SEED_SCENE, sky=Sky(model="atmosphere", face_size=16, exposure=10))
    assert scene.sky.exposure == 10.0
    export_sky(tmp_path / "sky.png", "cross", scene, "seed", device, tone_map="aces")
    image = read_png(tmp_path / "sky.png")[..., :3].astype(np.float64)
    layers = sky_layers(scene, "seed", device).astype(np.float64)
    mapped = tone_map("aces", layers[4, :, ::-1], 10.0)  # +Z, mirrored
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


# -- 1. a knob that does not apply to the sky at hand ---------------------------------------

_ATMOSPHERE = ["--sky-model", "atmosphere"]
_NOT_FOR_THE_SKY = {
    # The atmosphere: baked on the GPU into float texels, its own sun disc.
    "--bake cpu, atmosphere": (
        [*_ATMOSPHERE, "--bake", "cpu"],
        "--bake cpu applies to the procedural sky; the atmosphere is baked on the GPU",
    ),
    "--quantize truncate, atmosphere": (
        [*_ATMOSPHERE, "--quantize", "truncate"],
        "--quantize truncate applies to the procedural sky; the atmosphere's float texels",
    ),
    "--quantize round, atmosphere": ([*_ATMOSPHERE, "--quantize", "round"], "--quantize round"),
    "--texel-format rgba8unorm, atmosphere": (
        [*_ATMOSPHERE, "--texel-format", "rgba8unorm"],
        "give --texel-format rgba16float or rgba32float",
    ),
    "--sun-edge coverage, atmosphere": (
        [*_ATMOSPHERE, "--sun-edge", "coverage"],
        "the atmosphere draws its own sun disc",
    ),
    "--sky analytic, atmosphere": (
        [*_ATMOSPHERE, "--sky", "analytic"],
        "the atmosphere is baked into a cube: leave out --sky",
    ),
    # The procedural sky: none of the atmosphere's integration applies, even at a default.
    "--atmosphere-steps 8, procedural": (
        ["--atmosphere-steps", "8"],
        "--atmosphere-steps 8 applies to the atmosphere; this is the procedural sky",
    ),
    "--multiscatter-size 4, procedural": (
        ["--multiscatter-size", "4"],
        "leave out --multiscatter-size, or add --sky-model atmosphere",
    ),
    "--transmittance-steps 3, procedural": (["--transmittance-steps", "3"], "the atmosphere"),
    "--transmittance-size 256 (its default), procedural": (
        ["--transmittance-size", "256"],
        "--transmittance-size 256 applies to the atmosphere",
    ),
    "--multiscatter-steps 20 (its default), no sky": (
        ["--scene", "docs/scenes/night.toml", "--multiscatter-steps", "20"],
        "this scene has no sky",
    ),
    "--bake gpu, no sky": (["--scene", "docs/scenes/night.toml", "--bake", "gpu"], "no sky"),
}


# export-sky has no --sky (it writes the cube): its cases are the others.
_CASES = [
    (command, case)
    for command in ("snapshot", "plan", "export-sky")
    for case in _NOT_FOR_THE_SKY
    if not (command == "export-sky" and "--sky" in _NOT_FOR_THE_SKY[case][0])
]


@pytest.mark.parametrize("command, case", _CASES)
def test_a_knob_given_for_another_sky_is_an_error(capsys, tmp_path, monkeypatch, command, case):
    """`snapshot --sky-model atmosphere --bake cpu` (or --quantize truncate, --texel-format
    rgba8unorm) and `--atmosphere-steps 8` on the procedural sky exited 0 without a word.
    Given, a knob that does not apply is an error naming both, even at its default."""
    from helpers import REPO

    monkeypatch.chdir(REPO)
    options, words = _NOT_FOR_THE_SKY[case]
    out = {"snapshot": [tmp_path / "o.png", "--size", "8x6"], "plan": []}.get(
        command, [tmp_path / "o.exr", "--layout", "cross", "--size", "4"]
    )
    status, stdout, err = run_main(capsys, command, *out, *options)
    if command == "export-sky" and "night.toml" in options:  # refused first for its sky
        assert_clear_error(status, err)
        return
    assert_clear_error(status, err, words)
    assert stdout == "" and list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    "key, value, words",
    [
        ("bake", '"cpu"', '[settings] bake = "cpu" applies to the procedural sky; the atmosphere'),
        ("quantize", '"truncate"', "leave it out of [settings]"),
        ("texel_format", '"rgba8unorm"', 'give "rgba16float" or "rgba32float"'),
    ],
)
def test_a_scene_file_knob_for_another_sky_is_an_error(capsys, tmp_path, key, value, words):
    scene = tmp_path / "physical.toml"
    scene.write_text(f'[sky]\nmodel = "atmosphere"\n\n[settings]\n{key} = {value}\n')
    status, _, err = run_main(capsys, "snapshot", tmp_path / "o.png", "--scene", scene)
    assert_clear_error(status, err, f"{scene}: ", words)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["physical.toml"]
    # An option given after the file's knob is the one that counts, as everywhere.
    if key == "bake":
        args = ["plan", "--scene", scene, "--bake", "gpu"]
        status, out, err = run_main(capsys, *args)
        assert status == 0, err


@pytest.mark.parametrize(
    "options",
    [
        [*_ATMOSPHERE, "--bake", "gpu"],  # what the atmosphere does anyway: says so
        [*_ATMOSPHERE, "--texel-format", "rgba32float"],  # full floats: it applies
        [*_ATMOSPHERE, "--atmosphere-steps", "8"],
        [*_ATMOSPHERE, "--quality", "fine"],  # a preset is not a knob given one by one
        ["--quality", "fine", "--scene", "docs/scenes/night.toml"],
        ["--bake", "gpu", "--quantize", "round", "--sun-edge", "coverage", "--sky", "analytic"],
    ],
)
def test_a_knob_that_applies_or_a_preset_is_taken(capsys, monkeypatch, options):
    from helpers import REPO

    monkeypatch.chdir(REPO)
    status, out, err = run_main(capsys, "plan", *options)
    assert status == 0, err
    assert "knobs for" in out


def test_the_library_refuses_a_knob_for_another_sky_naming_both():
    """The library cannot tell a default given from one not given: it refuses a value no
    preset has (the command line refuses what was given at all)."""
    from dataclasses import replace

    from wgpu_skybox import SEED_SCENE, RenderSettings, Sky, make_plan, render

    atmosphere = replace(SEED_SCENE, sky=Sky(model="atmosphere", face_size=8))
    night = replace(SEED_SCENE, sky=None)
    cases = [
        (SEED_SCENE, RenderSettings(atmosphere_steps=8), "atmosphere_steps=8 applies to the atmosphere; this is the procedural sky"),  # noqa: E501
        (SEED_SCENE, RenderSettings(multiscatter_size=4), "multiscatter_size=4"),
        (SEED_SCENE, RenderSettings(transmittance_steps=3), "transmittance_steps=3"),
        (atmosphere, RenderSettings(sky="analytic"), "sky='analytic' applies to the procedural sky; the atmosphere is baked into a cube"),  # noqa: E501
        (night, RenderSettings(bake="gpu"), "bake='gpu' applies to the procedural sky; this scene has no sky"),  # noqa: E501
        (night, RenderSettings(sky="analytic"), "this scene has no sky"),
    ]  # fmt: skip
    for scene, settings, words in cases:
        with pytest.raises(ValueError, match=words.replace("(", r"\(")):
            make_plan(scene, settings)
        with pytest.raises(ValueError, match=words.split(" applies")[0]):
            render(scene=scene, settings=settings, size=(4, 3))
    # Defaults and presets are taken: they cannot be told from what was not given.
    for settings in (RenderSettings(), "fine", RenderSettings(texel_format="rgba32float")):
        make_plan(atmosphere, settings)
    assert make_plan(atmosphere, "fine").cubemap.sun_edge == "step"


_INTEGRATION = set(knob_names(("atmosphere", "multiple scattering")))  # the atmosphere's


@pytest.mark.parametrize(
    "scene, applies, not_applying",
    [
        # The sun's disc drawn per pixel or baked: the atmosphere's choice alone.
        (
            None,
            {*knob_names(("cube", "sun"))} - {"sun_disc"} | {"sky"},
            {*_INTEGRATION, "sun_disc"},
        ),
        (
            "atmosphere",
            {"texel_format", "sun_disc", *_INTEGRATION},
            {"bake", "quantize", "sun_edge", "sky"},
        ),
        ("night", set(), {"bake", "sky", *_INTEGRATION}),
    ],
)
def test_the_plan_says_which_knobs_apply(capsys, monkeypatch, scene, applies, not_applying):
    """Said from the one table the refusals come from (settings.SKY_KNOBS)."""
    import json

    from wgpu_skybox.model.settings import SKY_KNOBS

    from helpers import REPO

    monkeypatch.chdir(REPO)
    options = {None: [], "atmosphere": _ATMOSPHERE, "night": ["--scene", "docs/scenes/night.toml"]}
    status, out, _ = run_main(capsys, "plan", "--json", *options[scene])
    knobs = json.loads(out)["sky_knobs"]
    assert applies <= set(knobs["applies"]) and not_applying <= set(knobs["does_not_apply"])
    every = set(knobs["applies"]) | set(knobs["does_not_apply"]) | set(knobs["changes_nothing"])
    assert every == set(SKY_KNOBS)
    assert not set(knobs["applies"]) & set(knobs["does_not_apply"])
    if scene == "atmosphere":
        assert knobs["applies"]["texel_format"] == ["rgba16float", "rgba32float"]
        assert knobs["does_not_apply"]["bake"] == ["gpu"]
    status, out, _ = run_main(capsys, "plan", *options[scene])
    (line,) = [line for line in out.splitlines() if line.startswith("knobs for ")]
    for name in applies:
        assert name in line.split("; do not apply")[0]
    for name in not_applying:
        assert name in line.split("do not apply (an error if given): ")[1]


@pytest.mark.parametrize(
    "args",
    [
        ["export-sky", "/proc/faces", "--layout", "faces", "--size", "4"],
        ["export-sky", "/sys/faces", "--layout", "faces", "--size", "4"],
        ["web", "/proc/site"],
        ["web", "/sys/site"],
        ["snapshot", "/sys/f_%04d.png", "--frames", "0:2", "--size", "8x6"],
        ["video", "/proc/v.mp4", "--seconds", "1"],
    ],
)
def test_every_output_that_takes_no_file_is_refused_before_the_work(capsys, args):
    """A face set and a site are staged beside their folder: that folder is tried too,
    not found out by the rename after the bake ("No such file or directory:
    /proc/.faces.3a7207c9.tmp")."""
    import os

    status, stdout, err = run_main(capsys, *args)
    words = ("takes no new file",) if os.geteuid() == 0 else ()
    assert_clear_error(status, err, *words)
    assert ".tmp" not in err and stdout == ""


@pytest.mark.parametrize(
    "args, words",
    [
        (["snapshot", "OUT.png", "--msaa", "-4"], "expected one of 1, 4, got '-4'"),
        (
            ["export-sky", "FACES", "--layout", "faces", "--size", "8", "--sky-model", "atmosphere",
             "--tone-map", "agx"],
            "add --image-format png",
        ),
        (
            ["export-sky", "OUT.png", "--layout", "cross", "--size", "8", "--tone-map", "aces"],
            "this sky is 8-bit",
        ),
    ],
)  # fmt: skip
def test_the_error_says_the_rule_and_the_way_out(capsys, tmp_path, args, words):
    """--msaa -4 said "a number >= 0" (0 is refused too); a tone map on a faces export
    said "this export needs none" where --image-format png was the way; an 8-bit sky was
    called an HDR one."""
    names = {"OUT.png": str(tmp_path / "o.png"), "FACES": str(tmp_path / "faces")}
    status, _, err = run_main(capsys, *[names.get(a, a) for a in args])
    assert_clear_error(status, err, words)
    assert list(tmp_path.iterdir()) == []


@pytest.fixture
def mount_point(tmp_path):
    """An empty tmpfs mounted on a folder of tmp_path, unmounted after the test."""
    import subprocess

    folder = tmp_path / "mounted"
    folder.mkdir()
    made = subprocess.run(
        ["mount", "-t", "tmpfs", "-o", "size=1m", "tmpfs", str(folder)], capture_output=True
    )
    if made.returncode != 0:
        from helpers import IN_CI

        # Outside CI a user without root may run the suite: told, not failed. CI runs as
        # root on a machine that mounts (make test), so there it must check.
        reason = f"mounting a tmpfs needs root and CAP_SYS_ADMIN: {made.stderr!r}"
        if IN_CI:
            pytest.fail(f"CI=true and {reason}")
        pytest.skip(reason)
    yield folder
    subprocess.run(["umount", str(folder)], check=True)


@pytest.mark.parametrize(
    "args",
    [
        ["web", "MOUNT", "--face-size", "8"],
        ["export-sky", "MOUNT", "--layout", "faces", "--size", "8"],
    ],
    ids=["web", "export-sky faces"],
)
def test_a_mount_point_as_the_output_folder_is_refused_before_the_work(capsys, mount_point, args):
    """A folder output is built beside its folder and moved into place, which a mount point
    refuses: the rename said "Device or resource busy" after the work. Now refused first,
    saying to name a folder inside it."""
    status, _, err = run_main(capsys, *[str(mount_point) if a == "MOUNT" else a for a in args])
    assert_clear_error(status, err, "is a mount point", "name a new folder inside it")
    assert list(mount_point.iterdir()) == [] and list(mount_point.parent.iterdir()) == [mount_point]
