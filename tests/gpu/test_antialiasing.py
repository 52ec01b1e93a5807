"""Antialiasing by analysis (docs/formulas.md, section 9): each part against its exact
form, and the "fine" preset against the 8x8-supersampled analytic truth."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from wgpu_skybox import QUALITY_PRESETS, Camera, RenderSettings, make_plan, render
from wgpu_skybox.bench.accuracy import GROUND_TRUTH, image_error
from wgpu_skybox.checks.checker_filter import light_shares
from wgpu_skybox.skies.bake import bake_faces, sun_coverage
from wgpu_skybox.skies.cube_faces import FACE_MATRICES, texel_coordinates
from wgpu_skybox.skies.procedural import SUN_DIRECTION, SUN_DISC_COLOUR, SUN_DISC_COS, sky_from

# -- the filtered checker ------------------------------------------------------------------


def exact_square_wave_mean(a: float, b: float) -> float:
    """The mean over [a, b] of +1 on even cells [2k, 2k + 1) and -1 on odd ones, summed
    cell by cell (independent of the shader's triangle-wave form)."""
    total, x = 0.0, a
    while x < b:
        cell = math.floor(x)
        end = min(b, cell + 1.0)
        total += (end - x) * (1.0 if cell % 2 == 0 else -1.0)
        x = end
    return total / (b - a)


def exact_light_share(u, w) -> float:
    """The light cells' share of the box [u - w/2, u + w/2] (both axes)."""
    mx = exact_square_wave_mean(u[0] - w[0] / 2, u[0] + w[0] / 2)
    my = exact_square_wave_mean(u[1] - w[1] / 2, u[1] + w[1] / 2)
    return 0.5 + 0.5 * mx * my


def test_the_filtered_checker_is_the_exact_box_integral(device):
    rng = np.random.default_rng(7)
    points = [(100.5, 100.5), (101.5, 100.5), (100.0, 100.5), (100.999, 101.001)]
    widths = [(0.1, 0.1), (0.1, 0.1), (1.0, 0.1), (0.01, 0.01)]
    # Random points with footprints from a thousandth of a cell to 50 cells, each
    # axis its own width (the footprint is elongated at grazing angles).
    points += [tuple(p) for p in rng.uniform(80.0, 120.0, (400, 2))]
    widths += [tuple(w) for w in 10.0 ** rng.uniform(-3, math.log10(50), (400, 2))]
    got = light_shares(device, points, widths)
    expected = np.array([exact_light_share(u, w) for u, w in zip(points, widths)])
    assert np.abs(got - expected).max() <= 2e-3  # a twentieth of a level of the shade


@pytest.mark.parametrize("cells", [7.0, 19.0, 41.0])
def test_a_footprint_of_many_cells_gives_the_mean(device, cells):
    rng = np.random.default_rng(int(cells))
    points = rng.uniform(90.0, 110.0, (200, 2))
    got = light_shares(device, points, np.full((200, 2), cells))
    # An odd number of whole cells leaves one cell's worth: |mean| <= 1 / cells per axis.
    assert np.abs(got - 0.5).max() <= 0.5 / cells**2 + 1e-4


# -- the sun's baked coverage ------------------------------------------------------------


def exact_texel_share(face, s, t, size, sun, points=400) -> float:
    """The disc's share of a texel's square in face coordinates, on a fine grid."""
    k = ((np.arange(points) + 0.5) / points - 0.5) * (2.0 / size)
    ss, tt = np.meshgrid(s + k, t + k, indexing="ij")
    d = np.einsum("ij,...j->...i", FACE_MATRICES[face], np.stack([np.ones_like(ss), ss, tt], -1))
    cos = d @ sun / np.linalg.norm(d, axis=-1)
    return float((cos > SUN_DISC_COS).mean())


def _edge_texels(size, sun):
    """(face, x, y) of texels the disc's edge crosses (some, not all, of their area)."""
    c = texel_coordinates(size)
    found = []
    for face in range(6):
        s, t = np.meshgrid(c, c, indexing="xy")  # [y, x]
        d = np.einsum("ij,...j->...i", FACE_MATRICES[face], np.stack([np.ones_like(s), s, t], -1))
        cos = d @ sun / np.linalg.norm(d, axis=-1)
        near = np.abs(np.arccos(np.clip(cos, -1, 1)) - math.acos(SUN_DISC_COS)) < 1.0 / size
        found += [(face, x, y) for y, x in zip(*np.nonzero(near))]
    return found


@pytest.mark.parametrize("size", [16, 64, 256])
def test_the_baked_coverage_is_the_discs_share_of_each_texel(size):
    sun = np.asarray(SUN_DIRECTION)
    c = texel_coordinates(size)
    edge = _edge_texels(size, sun)
    assert edge, "the disc's edge crosses some texel"
    worst = 0.0
    for face, x, y in edge[:: max(1, len(edge) // 60)]:
        baked = float(sun_coverage(FACE_MATRICES[face], sun, c[x], c[y], size))
        worst = max(worst, abs(baked - exact_texel_share(face, c[x], c[y], size, sun)))
    # 16 x 16 counting points: within a 16th of the texel, wherever the edge runs.
    assert worst <= 1 / 16


def test_the_covered_bake_mixes_the_disc_by_its_share():
    size, sun = 64, np.asarray(SUN_DIRECTION)
    c = texel_coordinates(size)
    covered = bake_faces(size, sun, "round", "rgba32float", sun_edge="coverage")
    stepped = bake_faces(size, sun, "round", "rgba32float")
    changed = 0
    for face, x, y in _edge_texels(size, sun):
        share = exact_texel_share(face, c[x], c[y], size, sun, points=200)
        d = FACE_MATRICES[face] @ (1.0, c[x], c[y])
        d /= np.linalg.norm(d)
        no_disc = sky_from(np.float64(d[1]), np.float64(min(d @ sun, SUN_DISC_COS)))
        expected = no_disc + (SUN_DISC_COLOUR - no_disc) * share
        assert np.abs(covered[face, y, x, :3] - expected).max() <= 1 / 16 + 1e-5
        changed += not np.array_equal(covered[face, y, x], stepped[face, y, x])
    assert changed > 0
    # Away from the edge nothing changes.
    far = np.ones((6, size, size), bool)
    for face, x, y in _edge_texels(size, sun):
        far[face, max(0, y - 1) : y + 2, max(0, x - 1) : x + 2] = False
    assert np.array_equal(covered[far], stepped[far])


def test_the_gpu_bake_covers_the_edge_as_numpy_does(device):
    from wgpu_skybox.gpu.cube_texture import read_cube
    from wgpu_skybox.gpu.sky_cube import baked_on_gpu

    for size in (16, 256):
        texture = baked_on_gpu(device, size, SUN_DIRECTION, "rgba8unorm", "round", "coverage")
        gpu = read_cube(device, texture).astype(int)
        cpu = bake_faces(size, SUN_DIRECTION, "round", sun_edge="coverage").astype(int)
        assert np.abs(gpu - cpu).max() <= 1


# -- the preset -----------------------------------------------------------------------------

GOAL_MEAN, GOAL_P99, GOAL_MAX = 0.35, 3.0, 24.0


def _goal(error):
    return error["mean"] <= GOAL_MEAN and error["p99"] <= GOAL_P99 and error["max"] <= GOAL_MAX


@pytest.mark.parametrize("size", [(320, 240), (640, 480)])
def test_the_fine_preset_reaches_the_goal_on_the_seed(device, size):
    truth = render(time=1.0, size=size, settings=GROUND_TRUTH)
    fine = render(time=1.0, size=size, settings="fine")
    seed = render(time=1.0, size=size)
    error, before = image_error(fine, truth), image_error(seed, truth)
    assert _goal(error), error
    assert error["mean"] < before["mean"] / 4 and error["max"] < before["max"] / 3, before


def test_the_fine_preset_on_a_grazing_view_of_the_floor(device):
    from wgpu_skybox.gpu.offscreen import downsample

    camera = Camera(eye=(0.5, 0.35, 8.5), target=(0.0, 0.0, -9.0), fov=60)
    # Seen from just above the floor a pixel near the horizon spans cells in depth:
    # 8x8 samples are not enough for a truth there (they differ from 16x16 by a p99
    # of 4 levels), so the truth is 16x16: 8x8 at twice the size, averaged down.
    truth = downsample(render(camera=camera, size=(640, 480), settings=GROUND_TRUTH), 2)
    fine = render(camera=camera, size=(320, 240), settings="fine")
    seed = render(camera=camera, size=(320, 240))
    error, before = image_error(fine, truth), image_error(seed, truth)
    assert _goal(error), error
    assert error["mean"] < before["mean"] / 4 and error["p99"] < before["p99"] / 5, before


def test_analytic_edges_change_only_the_pixels_an_edge_crosses(device):
    # With and without edge coverage, pixels away from every silhouette are the same.
    base = RenderSettings(sphere="analytic", checker="filtered")
    edged = replace(base, edges="analytic")
    a = render(time=1.0, size=(320, 240), settings=base).astype(int)
    b = render(time=1.0, size=(320, 240), settings=edged).astype(int)
    changed = np.abs(a - b).max(axis=-1) > 0
    assert 0 < changed.mean() < 0.03, changed.mean()
    plan = make_plan(settings=edged)
    names = [p.name for p in plan.passes]
    assert names[-2:] == ["floor edges", "sphere edges"] and names.index("skybox") < len(names) - 2
    # A mesh sphere's silhouette is a polygon: only the floor's border is covered.
    mesh = make_plan(settings=replace(edged, sphere="mesh"))
    assert [p.name for p in mesh.passes][-1] == "floor edges"


def test_the_eye_just_outside_the_sphere_still_draws_the_silhouette(device):
    # Just outside the sphere: the proxy spans the whole view, the edge pass draws once.
    from wgpu_skybox.model.scene import SEED_SCENE

    sphere = SEED_SCENE.spheres[0]
    eye = (sphere.center[0], sphere.center[1], sphere.center[2] + sphere.radius * 1.005)
    camera = Camera(eye=eye, target=(3.0, 1.05, 3.0), fov=120)
    fine = render(camera=camera, size=(64, 48), settings="fine")
    plain = render(
        camera=camera, size=(64, 48), settings=replace(QUALITY_PRESETS["fine"], edges="aliased")
    )
    assert np.abs(fine.astype(int) - plain.astype(int)).mean() < 2.0


def test_presets_by_name_in_the_library_and_on_the_command_line(tmp_path, cli):
    assert QUALITY_PRESETS["seed"] == RenderSettings()
    fine = QUALITY_PRESETS["fine"]
    plan = make_plan(settings="fine")
    floor = plan.pass_named("floor")
    assert floor.features[0] == "checker-filtered"
    assert plan.cubemap.sun_edge == "coverage" and plan.cubemap.quantize == "round"
    assert plan.pass_named("sphere edges") is not None and plan.msaa == 1
    assert make_plan(settings="seed").pass_named("floor").features[0] == "checker"
    with pytest.raises(ValueError, match="settings must be one of seed, fine"):
        make_plan(settings="finest")
    with pytest.raises(TypeError, match="RenderSettings or a preset name"):
        make_plan(settings=4)
    out = tmp_path / "fine.png"
    result = cli("snapshot", out, "--quality", "fine", "--size", "64x48", "--msaa", "1")
    assert result.returncode == 0, result.stderr
    shown = cli("plan", "--quality", "fine", "--msaa", "1", "--json")
    floor = next(
        p for p in __import__("json").loads(shown.stdout)["passes"] if p["name"] == "floor"
    )
    assert "checker-filtered" in floor["features"] and "pixel-shaded" not in floor["features"]
    assert replace(fine, msaa=1).checker == "filtered"
