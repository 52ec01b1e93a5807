"""Issue 29's targets, measured on real 640x480 renders against each scene's 4x self.

Each scene is rendered with the library's default settings (``render(scene=...)``, no
settings given) and at 4 times its width and height, box-downsampled (helpers/close_up):
what differs is aliasing and noise, not a difference of models. The bounds are the
issue's: the compass chrome's mean at most 2 and p99 at most 20 levels; silhouette
sparkles at most 1.5 times the 4x self's count on every sphere; the rough gold at 64
prefilter samples within 1 level mean of a 16,384-sample reference; no band of a
smooth glow longer than 8 pixels; the seed's frame byte for byte.
"""

import hashlib

import pytest

import wgpu_skybox as ws

from helpers import close_up as cu

SEED_FRAME_MD5 = "8d11331849b24717f98d48173f30031b"  # render(time=1.0), the seed's bytes
SPHERES = [
    (name, index)
    for name, count in (("compass", 2), ("sunrise", 2), ("sunset", 3))
    for index in range(count)
]


@pytest.fixture(scope="module")
def pairs(device):
    """Each scene of the study with its frame and its 4x self, rendered once."""
    found = {}
    for name in cu.SPHERE_SCENES:
        scene = cu.load(name)
        found[name] = (scene, *cu.against_own_4x(scene, size=cu.SIZE))
    return found


def test_the_scenes_have_the_spheres_the_study_names():
    counts = {name: len(cu.load(name).spheres) for name in cu.SPHERE_SCENES}
    assert counts == {"compass": 2, "sunrise": 2, "sunset": 3}


def test_the_compass_chrome_is_within_2_levels_mean_and_20_p99_of_its_4x_self(pairs):
    scene, frame, converged = pairs["compass"]
    mask = cu.sphere_mask(scene, cu.SIZE, 0)
    errors = cu.region_errors(frame, converged, mask)
    assert errors["mean"] <= 2.0 and errors["p99"] <= 20.0, errors


@pytest.mark.parametrize("name, index", SPHERES, ids=[f"{n}-{i}" for n, i in SPHERES])
def test_a_silhouette_sparkles_at_most_one_and_a_half_times_its_4x_self(pairs, name, index):
    scene, frame, converged = pairs[name]
    ring = cu.silhouette_pixels(cu.sphere_mask(scene, cu.SIZE, index))
    here, there = cu.sparkles(frame, ring).sum(), cu.sparkles(converged, ring).sum()
    assert here <= 1.5 * there, f"{here} sparkles against {there} of the 4x self"


# Not met on the sunset panorama: its 40,000 sun in one texel leaves 64 samples of
# filtered importance sampling 3.0 levels mean from 16,384 (p99 37, at the rim), the
# coarser levels' blur; what would meet it is the sun taken out of the image as a light
# (docs/accuracy.md, "Clean up close"). strict: the day it passes, this mark goes.
NOT_MET = pytest.mark.xfail(strict=True, reason="64 samples: 3.0 levels mean on the sunset")


@pytest.mark.slow  # a 16,384-sample Monte Carlo reference: 30 s of lavapipe on one core
@pytest.mark.parametrize("sky", ["sun 60", pytest.param("sunset", marks=NOT_MET)])
def test_the_rough_gold_at_64_samples_is_within_1_level_of_16384(device, sky):
    scene = cu.sun_at_60() if sky == "sun 60" else cu.load("sunset")
    mask = cu.sphere_mask(scene, cu.SIZE, cu.GOLD[sky])
    assert scene.spheres[cu.GOLD[sky]].material == "gold"
    few, reference = (ws.render(scene=scene, settings=cu.prefilter(scene, n)) for n in (64, 16384))
    errors = cu.region_errors(few, reference, mask)
    assert errors["mean"] <= 1.0, errors


def test_the_sun_glow_at_5_degrees_has_no_band_longer_than_8_pixels(device):
    scene, camera = cu.load(cu.GLOW_SCENE), cu.glow_camera()
    assert (cu.first_hits(scene, cu.SIZE, camera)[0] == -1).all()  # the sky alone
    frame = ws.render(scene=scene, camera=camera)
    run = cu.longest_equal_run(frame, columns=cu.GLOW_COLUMNS)
    assert run <= 8, f"a run of {run} identical pixels down a column of the glow"


def test_the_seed_frame_keeps_its_bytes(device):
    assert hashlib.md5(ws.render(time=1.0).tobytes()).hexdigest() == SEED_FRAME_MD5
