"""scene.with_(): keys changed by the scene file's own names, checked as the file checks
them (model/scene_keys.py); render()'s shortcuts for the keys changed most."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

import wgpu_skybox as ws
from wgpu_skybox.model.scene_file import SceneFileError, parse_scene
from wgpu_skybox.model.scene_keys import SHORTCUTS, key_names

from helpers import REPO

SUNRISE = ws.load_scene(REPO / "docs" / "scenes" / "sunrise.toml")
COMPASS = ws.load_scene(REPO / "docs" / "scenes" / "compass.toml")

# key -> (a value, the TOML line that sets it, in its table): with_ and the file agree.
AS_THE_FILE_SAYS = {
    "camera.fov": (50.0, "[camera]\nfov = 50.0"),
    "camera.eye": ((1.0, 2.0, 3.0), "[camera]\neye = [1.0, 2.0, 3.0]"),
    "floor.reflection": (0.5, "[floor]\nreflection = 0.5"),
    "sky.face_size": (64, "[sky]\nface_size = 64"),
    "sky.sun": (np.array([0.0, 1.0, 0.0]), "[sky]\nsun = [0.0, 1.0, 0.0]"),
    "output.color": ("srgb", '[output]\ncolor = "srgb"'),
    "background": ([0.1, 0.2, 0.3], "background = [0.1, 0.2, 0.3]"),
}


@pytest.mark.parametrize("key", AS_THE_FILE_SAYS)
def test_a_key_set_in_code_is_the_key_set_in_the_file(key):
    value, line = AS_THE_FILE_SAYS[key]
    top = line.startswith("background")
    text = f"{line}\n[sky]\n[floor]\n" if top else f"{line}\n"
    if not top and not line.startswith("[sky]"):
        text += "[sky]\n"
    if not top and not line.startswith("[floor]"):
        text += "[floor]\n"
    base = parse_scene("[sky]\n[floor]\n")
    assert base.with_({key: value}) == parse_scene(text)


def test_the_atmosphere_s_keys_and_a_sphere_s_by_its_number():
    moved = SUNRISE.with_({"sky.sun_elevation": 10, "sky.mie_g": 0.7})
    model = replace(SUNRISE.sky.atmosphere, sun_elevation=10.0, mie_g=0.7)
    assert moved == SUNRISE.with_sky(atmosphere=model)
    assert SUNRISE.with_(sky__sun_elevation=10, sky__mie_g=0.7) == moved
    assert len(COMPASS.spheres) > 1
    rough = COMPASS.with_({"sphere.2.roughness": 0.3})
    assert rough.spheres[1].roughness == 0.3
    assert rough.spheres[0] == COMPASS.spheres[0] and rough.spheres[2:] == COMPASS.spheres[2:]


CHECKED = {
    # key, value, what the error says (the file's own words where the file has them)
    "a word for a number": ("camera.fov", "wide", "camera.fov: expected a number, got 'wide'"),
    "two numbers for three": ("camera.eye", (1, 2), "expected a list of 3 finite numbers"),
    "a tone map not known": ("sky.tone_map", "filmic", '"aces" or "reinhard"'),
    "out of the dataclass's range": ("sky.mie_g", 1.5, "sky.mie_g:"),
    "sphere 0 (they count from 1)": ("sphere.0.roughness", 0.1, "the spheres are 1 to"),
    "a sphere not there": ("sphere.99.roughness", 0.1, "no sphere '99'"),
    "an unknown key": ("sky.brightness", 2, "unknown key 'sky.brightness'; expected one of"),
    "an unknown table": ("lights.sun", 2, "unknown key 'lights.sun'"),
}


@pytest.mark.parametrize("key, value, words", CHECKED.values(), ids=CHECKED.keys())
def test_a_bad_key_or_value_is_refused_naming_it(key, value, words):
    with pytest.raises(ValueError) as raised:
        COMPASS.with_({key: value}) if key.startswith("sphere") else SUNRISE.with_({key: value})
    assert words in str(raised.value), str(raised.value)


def test_the_file_and_the_code_say_the_same_of_a_bad_value():
    with pytest.raises(SceneFileError) as in_file:
        parse_scene('[camera]\nfov = "wide"')
    with pytest.raises(ValueError) as in_code:
        ws.SEED_SCENE.with_({"camera.fov": "wide"})
    said = str(in_code.value).removeprefix("camera.fov: ")
    assert str(in_file.value).endswith(said)


def test_an_atmosphere_key_on_another_sky_and_a_key_of_nothing():
    with pytest.raises(ValueError, match='a key of model = "atmosphere"'):
        ws.SEED_SCENE.with_({"sky.sun_elevation": 10})
    with pytest.raises(ValueError, match="no sky"):
        ws.Scene(sky=None).with_({"sky.exposure": 2.0})
    with pytest.raises(TypeError):
        ws.SEED_SCENE.with_(["camera.fov", 50])
    with pytest.raises(TypeError):
        ws.SEED_SCENE.with_({1: 50})


def test_every_key_listed_is_one_the_scene_takes():
    names = key_names()
    assert "sky.sun_elevation" in names and "sphere.N.roughness" in names
    for name in SHORTCUTS.values():
        assert name in names


def test_render_s_shortcuts_are_the_keys_they_name(device):
    """render(scene=sunrise, sun_elevation=10) is the frame of the scene with that key
    set; a keyword it does not take is a TypeError naming the shortcuts."""
    shortcut = np.asarray(ws.render(scene=SUNRISE, sun_elevation=10, fov=60, size=(64, 48)))
    keyed = SUNRISE.with_({"sky.sun_elevation": 10, "camera.fov": 60})
    np.testing.assert_array_equal(shortcut, np.asarray(ws.render(scene=keyed, size=(64, 48))))
    with pytest.raises(TypeError, match="sun_elevation, sun_azimuth"):
        ws.render(scene=SUNRISE, sun_height=10)
