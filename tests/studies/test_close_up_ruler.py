"""helpers/close_up, the ruler of issue 29, on small arrays whose counts are known."""

import math

import numpy as np
import pytest

import wgpu_skybox as ws
from wgpu_skybox.model.scene import Scene, Sphere

from helpers import close_up as cu


def grey(values) -> np.ndarray:
    """An HxWx4 uint8 frame with R = G = B = ``values``."""
    values = np.asarray(values, np.uint8)
    return np.stack([values, values, values, np.full_like(values, 255)], axis=-1)


def test_box_downsample_averages_blocks_rounding_half_up():
    image = np.zeros((4, 4, 4), np.uint8)
    image[:2, :2] = (1, 2, 3, 255)
    image[0, 0] = (2, 2, 3, 255)  # block sum 5 of 4 samples: 1.25 rounds to 1
    image[:2, 2:] = (0, 0, 0, 255)
    image[0, 2] = (2, 0, 0, 255)  # 0.5 rounds up to 1, as the renderer's downsample
    out = cu.box_downsample(image, 2)
    assert out.shape == (2, 2, 4)
    assert out[0, 0].tolist() == [1, 2, 3, 255] and out[0, 1, 0] == 1


def test_box_downsample_of_srgb_frames_averages_their_light():
    # One white sample of four: a quarter of white's light, 0.25, encodes to
    # 1.055 * 0.25^(1/2.4) - 0.055 = 0.5371, code 137 (not 64, the encoded values' mean).
    image = grey(np.array([[255, 0], [0, 0]]))
    assert cu.box_downsample(image, 2, linear=True)[0, 0].tolist() == [137, 137, 137, 255]
    assert cu.box_downsample(image, 2)[0, 0, 0] == 64


def test_the_4x_self_is_the_renderers_own_supersampled_frame(device):
    from dataclasses import replace

    # Undithered: a dithered 4x frame averaged is not the average dithered once.
    scene = replace(cu.load("compass"), dither=False)
    frame, converged = cu.against_own_4x(scene, ws.SEED_SETTINGS, (64, 48))
    assert np.array_equal(frame, ws.render(scene=scene, size=(64, 48), settings=ws.SEED_SETTINGS))
    supersampled = ws.render(
        scene=scene, size=(64, 48), settings=replace(ws.SEED_SETTINGS, supersample=4)
    )
    assert np.array_equal(converged, supersampled)


def test_region_errors_count_every_channel_of_the_masked_pixels_only():
    a = grey(np.zeros((10, 10)))
    b = a.copy()
    b[0, :, 0] = 100  # one channel off by 100 on the first row
    b[5:, :, :3] = 255  # far off, outside the mask
    mask = np.zeros((10, 10), bool)
    mask[:5] = True
    errors = cu.region_errors(a, b, mask)
    assert errors["pixels"] == 50
    assert errors["mean"] == pytest.approx(10 * 100 / 150)
    assert errors["max"] == 100.0
    assert errors["p99"] == pytest.approx(np.percentile([100] * 10 + [0] * 140, 99))
    with pytest.raises(ValueError, match="no pixel"):
        cu.region_errors(a, b, np.zeros((10, 10), bool))


def test_a_sphere_straight_ahead_covers_the_disc_of_its_angular_radius():
    # A sphere of radius R at distance d subtends asin(R / d): its silhouette is a
    # circle of f tan(asin(R / d)) half-heights, f = 1 / tan(fov / 2).
    d, radius, fov, size = 6.0, 1.0, 60.0, (320, 240)
    scene = Scene(
        spheres=(Sphere(center=(0.0, 1.0, 0.0), radius=radius, material="chrome"),),
        camera=ws.CameraRig(eye=(0.0, 1.0, d), target=(0.0, 1.0, 0.0), fov=fov),
        floor=None,
    )
    mask = cu.sphere_mask(scene, size, 0)
    pixels = math.tan(math.asin(radius / d)) / math.tan(math.radians(fov / 2)) * 120
    assert mask.sum() == pytest.approx(math.pi * pixels**2, rel=0.02)
    ys, xs = np.nonzero(mask)
    assert xs.mean() == pytest.approx(159.5, abs=0.01) and ys.mean() == pytest.approx(
        119.5, abs=0.01
    )
    with pytest.raises(ValueError, match="index"):
        cu.sphere_mask(scene, size, 1)


def test_a_nearer_sphere_hides_the_one_behind_it():
    rig = ws.CameraRig(eye=(0.0, 1.0, 6.0), target=(0.0, 1.0, 0.0), fov=60.0)
    behind = Sphere(center=(0.0, 1.0, 0.0), radius=1.0, material="chrome")
    front = Sphere(center=(0.0, 1.0, 3.0), radius=0.2, material="gold")
    alone = cu.sphere_mask(Scene(spheres=(behind,), camera=rig, floor=None), (160, 120))
    both = Scene(spheres=(behind, front), camera=rig, floor=None)
    hidden = cu.sphere_mask(both, (160, 120), 1)
    assert hidden.sum() > 0
    assert np.array_equal(cu.sphere_mask(both, (160, 120), 0), alone & ~hidden)


def test_the_sphere_mask_is_where_a_render_shows_the_sphere(device):
    # The seed's sky with and without its mirror sphere (no floor to reflect it): the
    # pixels that change are the mask's, up to the pixels along its silhouette.
    from dataclasses import replace

    scene = replace(ws.SEED_SCENE, floor=None, camera=ws.CameraRig(eye=(4.0, 2.0, 3.0)))
    changed = np.any(
        ws.render(scene=scene, size=(160, 120))[..., :3]
        != ws.render(scene=replace(scene, spheres=()), size=(160, 120))[..., :3],
        axis=-1,
    )
    mask = cu.sphere_mask(scene, (160, 120), 0)
    ring = cu.silhouette_pixels(mask, 1)
    outside = ~mask & ~cu.silhouette_pixels(~mask, 1)
    assert not changed[outside].any()
    assert changed[mask & ~ring].mean() > 0.99


def test_the_silhouette_is_a_ring_inside_the_mask_of_the_width_asked():
    mask = np.zeros((20, 20), bool)
    mask[5:15, 5:15] = True  # a 10 x 10 square
    one, two = cu.silhouette_pixels(mask, 1), cu.silhouette_pixels(mask, 2)
    assert one.sum() == 36 and two.sum() == 36 + 28
    assert not (two & ~mask).any() and (one <= two).all()
    sky = np.zeros((20, 20), bool)
    sky[:5] = True  # only the top edge borders the sky
    top = cu.silhouette_pixels(mask, 1, against=sky)
    assert np.array_equal(np.nonzero(top)[0], np.full(10, 5))


def test_a_sparkle_is_brighter_than_both_neighbours_by_more_than_the_threshold():
    frame = grey(np.full((9, 9), 100))
    frame[2, 2, :3] = 165  # 65 over its neighbours: a sparkle
    frame[6, 6, :3] = 164  # 64 over: not more than the threshold
    ring = np.ones((9, 9), bool)
    assert np.argwhere(cu.sparkles(frame, ring)).tolist() == [[2, 2]]
    ring[2, 2] = False
    assert cu.sparkles(frame, ring).sum() == 0  # only the ring's pixels count


def test_a_sparkle_along_one_axis_counts_and_a_bright_slope_does_not():
    frame = grey(np.full((9, 9), 50))
    frame[4, :, :3] = 200  # a thin bright line along x: brighter than both along y
    ramp = grey(np.tile(np.arange(9) * 70, (9, 1)).clip(0, 255))  # rising along x
    ring = np.ones((9, 9), bool)
    assert cu.sparkles(frame, ring)[4].all() and cu.sparkles(frame, ring).sum() == 9
    assert cu.sparkles(ramp, ring).sum() == 0


def test_brightness_is_luma_so_a_blue_step_is_dim():
    frame = grey(np.zeros((5, 5)))
    frame[2, 2, 2] = 255  # pure blue: luma 18 levels
    frame[2, 3, 1] = 255  # pure green: luma 182 levels
    ring = np.ones((5, 5), bool)
    assert cu.luma(frame)[2, 2] == pytest.approx(0.0722 * 255)
    assert np.argwhere(cu.sparkles(frame, ring)).tolist() == [[2, 3]]


def test_isolated_bright_needs_all_eight_neighbours_darker():
    frame = grey(np.full((12, 12), 20))
    frame[3, 3, :3] = 200  # alone: isolated
    frame[8, 8, :3] = 200
    frame[9, 9, :3] = 200  # a diagonal pair: each has a bright neighbour
    mask = np.ones((12, 12), bool)
    assert np.argwhere(cu.isolated_bright(frame, mask)).tolist() == [[3, 3]]
    mask[3, 3] = False
    assert cu.isolated_bright(frame, mask).sum() == 0
    # Brighter along x and y but not along a diagonal: a sparkle, not isolated.
    frame[3, 3, :3] = 20
    frame[6, 2, :3] = 200
    frame[7, 3, :3] = 200
    assert cu.isolated_bright(frame, mask).sum() == 0
    assert cu.sparkles(frame, mask)[6, 2]


def test_the_longest_run_is_of_pixels_equal_in_all_three_channels():
    frame = grey(np.tile(np.arange(20)[:, None] // 5, (1, 4)))  # runs of 5 rows
    assert cu.longest_equal_run(frame) == 5
    frame[3:13, 1, :3] = 7  # a run of 10 rows
    assert cu.longest_equal_run(frame) == 10
    assert cu.longest_equal_run(frame, columns=[0, 2]) == 5
    frame[8, 1, 2] = 8  # blue alone steps: the run breaks
    assert cu.longest_equal_run(frame, columns=[1]) == 5
    assert cu.longest_equal_run(frame, columns=[1], rows=slice(0, 3)) == 3
    with pytest.raises(ValueError, match="no pixel"):
        cu.longest_equal_run(frame, columns=[])


def test_a_dithered_ramp_has_short_runs_where_a_quantised_one_bands():
    # R, G and B rise by 10, 7 and 4 levels over 480 rows: rounded, they band in runs
    # of 48 rows; a white triangular dither of one level either way, each channel its
    # own, leaves runs of 7 to 11 down 40 columns (over seeds: the longest of ~19,000).
    rows = np.linspace(0.0, 1.0, 480)[:, None, None]
    ramp = np.array([40, 60, 80]) + rows * np.array([10, 7, 4]) * np.ones((1, 40, 3))
    rng = np.random.default_rng(0)
    noise = rng.random(ramp.shape) - rng.random(ramp.shape)
    alpha = np.full((480, 40, 1), 255)
    banded = np.concatenate([np.round(ramp), alpha], axis=-1).astype(np.uint8)
    dithered = np.concatenate([np.round(ramp + noise), alpha], axis=-1).astype(np.uint8)
    assert cu.longest_equal_run(banded) == 48
    assert cu.longest_equal_run(dithered) <= 12
