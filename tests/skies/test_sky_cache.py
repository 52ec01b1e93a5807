"""The baked-sky cache under damage: any unreadable entry is a miss, rebaked and replaced."""

import os
import time
import zipfile

import numpy as np
import pytest

from wgpu_skybox import OffscreenRenderer, bake_faces
from wgpu_skybox.model.scene import SEED_SCENE
from wgpu_skybox.plan.make import make_plan
from wgpu_skybox.skies.cache import (
    HEADER_BYTES,
    cache_folder,
    cache_path,
    is_cached,
    load_faces,
    store_faces,
)

SCENE = SEED_SCENE.with_sky(face_size=16, sun=(0.3, 0.8, 0.1))
CUBE = make_plan(SCENE).cubemap
# The bake the plan asks for (the default quality rounds and covers the sun's edge).
TRUE_FACES = bake_faces(16, CUBE.sun, CUBE.quantize, CUBE.format, CUBE.sun_edge)


def _npz(path):
    np.savez(path.with_suffix(""), faces=TRUE_FACES)
    return path.with_suffix(".npz").read_bytes()


def _zip_header(path):
    with zipfile.ZipFile(path, "w") as archive:
        archive.writestr("x", "y")
    return path.read_bytes()


def _huge_shape_header(path):
    good = path.read_bytes()
    # A header that claims far more texels than the file holds (once: np.load
    # tried to allocate them).
    return good[:HEADER_BYTES] + b"\xff" * 64


def _one_texel_changed(path):
    data = bytearray(path.read_bytes())
    data[HEADER_BYTES + 1000] ^= 0x01
    return bytes(data)


def _wrong_version(path):
    data = bytearray(path.read_bytes())
    data[8] ^= 0xFF
    return bytes(data)


DAMAGE = {
    "empty": lambda path: b"",
    "a zip header": _zip_header,
    "a real .npz": _npz,
    "a header claiming a huge shape": _huge_shape_header,
    "one texel changed": _one_texel_changed,
    "a wrong version": _wrong_version,
    "truncated": lambda path: path.read_bytes()[:-1],
    "one byte too many": lambda path: path.read_bytes() + b"\0",
}


@pytest.mark.parametrize("damage", DAMAGE.values(), ids=DAMAGE.keys())
def test_a_damaged_entry_is_a_miss_then_rebaked_and_replaced(device, damage):
    path = cache_path(CUBE)
    store_faces(CUBE, TRUE_FACES)
    assert is_cached(CUBE)
    path.write_bytes(damage(path))
    assert load_faces(CUBE) is None and not is_cached(CUBE)
    renderer = OffscreenRenderer(device, scene=SCENE)
    assert renderer.stats.cube_source == "cpu"  # rebaked, not trusted
    np.testing.assert_array_equal(load_faces(CUBE), TRUE_FACES)  # and replaced
    assert OffscreenRenderer(device, scene=SCENE).stats.cube_source == "cache"


def test_a_folder_or_fifo_in_place_of_an_entry_is_a_miss():
    path = cache_path(CUBE)
    path.unlink(missing_ok=True)
    os.mkfifo(path)
    try:
        assert load_faces(CUBE) is None  # and does not hang on the FIFO
    finally:
        path.unlink()
    path.mkdir()
    try:
        assert load_faces(CUBE) is None
        store_faces(CUBE, TRUE_FACES)  # cannot replace a folder: silently no cache
    finally:
        path.rmdir()


def test_the_plan_says_cached_only_for_a_valid_entry(device):
    from helpers.processes import run_cli

    scene_file = cache_path(CUBE).parent / "plan-scene.toml"
    scene_file.write_text("[sky]\nface_size = 16\nsun = [0.3, 0.8, 0.1]\n")
    store_faces(CUBE, TRUE_FACES)
    assert "cached" in run_cli("plan", "--scene", scene_file).stdout
    cache_path(CUBE).write_bytes(b"")
    result = run_cli("plan", "--scene", scene_file, "--json")
    assert result.returncode == 0 and '"cached": false' in result.stdout


def test_the_cache_is_written_with_fsync_before_the_rename(monkeypatch):
    order = []
    real_fsync, real_replace = os.fsync, os.replace
    monkeypatch.setattr(os, "fsync", lambda fd: (order.append("fsync"), real_fsync(fd))[1])
    monkeypatch.setattr(
        os, "replace", lambda a, b: (order.append("replace"), real_replace(a, b))[1]
    )
    store_faces(CUBE, TRUE_FACES)
    assert order == ["fsync", "replace"]


def test_the_cache_keeps_its_size_limit_evicting_the_oldest(monkeypatch, tmp_path):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    entry = HEADER_BYTES + 6 * 16 * 16 * 4
    monkeypatch.setenv("WGPU_SKYBOX_CACHE_MAX_MB", str(2.5 * entry / 2**20))
    cubes = [
        make_plan(SEED_SCENE.with_sky(face_size=16, sun=(0.1, 1, i))).cubemap for i in range(4)
    ]
    for age, cube in enumerate(cubes):
        store_faces(cube, bake_faces(16, cube.sun))
        os.utime(cache_path(cube), (time.time() - 100 + age, time.time() - 100 + age))
    kept = [is_cached(cube) for cube in cubes]
    assert kept == [False, False, True, True]
    files = list((tmp_path / "wgpu-skybox").glob("sky-*"))
    assert sum(f.stat().st_size for f in files) <= 2.5 * entry


def test_an_entry_larger_than_the_limit_is_not_stored(monkeypatch, tmp_path):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    monkeypatch.setenv("WGPU_SKYBOX_CACHE_MAX_MB", "0")
    store_faces(CUBE, TRUE_FACES)
    assert not is_cached(CUBE)


def test_stale_temporary_files_are_removed_and_fresh_ones_kept(monkeypatch, tmp_path):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    folder = tmp_path / "wgpu-skybox"
    folder.mkdir()
    stale, fresh = folder / ".sky-16-x.sky.0000dead.tmp", folder / ".sky-16-y.sky.0000beef.tmp"
    stale.write_bytes(b"left by a killed run")
    fresh.write_bytes(b"another run is writing this now")
    os.utime(stale, (time.time() - 7200, time.time() - 7200))
    store_faces(CUBE, TRUE_FACES)
    assert not stale.exists() and fresh.exists()


@pytest.mark.parametrize("value", ["0", "false", "NO", " Off ", "FALSE\n"])
def test_the_documented_values_turn_the_cache_off(monkeypatch, value):
    monkeypatch.setenv("WGPU_SKYBOX_CACHE", value)
    assert cache_folder() is None


@pytest.mark.parametrize("value", ["1", "yes", "", "disabled", "zero"])
def test_other_values_leave_the_cache_on(monkeypatch, value):
    monkeypatch.setenv("WGPU_SKYBOX_CACHE", value)
    assert cache_folder() is not None


def test_a_relative_xdg_cache_home_is_ignored(monkeypatch, tmp_path):
    monkeypatch.setenv("XDG_CACHE_HOME", "relative/cache")
    monkeypatch.setenv("HOME", str(tmp_path))
    assert cache_folder() == tmp_path / ".cache" / "wgpu-skybox"


def test_a_missing_home_is_never_created(device, monkeypatch, tmp_path):
    home = tmp_path / "no-such-home"
    monkeypatch.delenv("XDG_CACHE_HOME")
    monkeypatch.setenv("HOME", str(home))
    assert cache_folder() is None
    OffscreenRenderer(device, scene=SCENE)
    assert not home.exists()
    # An absolute XDG_CACHE_HOME under a missing home: no folder is made either.
    monkeypatch.setenv("XDG_CACHE_HOME", str(home / ".cache"))
    store_faces(CUBE, TRUE_FACES)
    assert not home.exists()
