"""Reflections up close (docs/formulas.md, sections 11 and 17): the ray differentials
against finite differences between pixels, the radiance mip chain against its texels'
means, the split sum's DFG table against two quadratures in numpy, the filtered
importance sampling's convergence on a bright sun, and which scenes get them."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

import wgpu_skybox as ws
from wgpu_skybox.model.camera import Camera
from wgpu_skybox.model.scene import SEED_SCENE
from wgpu_skybox.plan.compute import DFG_TABLE, RADIANCE_MIPS

CAMERA = Camera(eye=(0.5, 1.5, 5.0), target=(0.0, 0.2, 0.0), fov=45)
SIZE = (640, 480)
ROUGH = replace(SEED_SCENE, spheres=(replace(SEED_SCENE.spheres[0], roughness=0.5),))


def _ray(camera, x: float, y: float) -> np.ndarray:
    """The unit ray through the point (x, y) of the frame (pixels, y down)."""
    width, height = SIZE
    right, up, back = camera.view()[:3, :3]
    tan = math.tan(math.radians(camera.fov) / 2.0)
    d = right * ((x / width) * 2 - 1) * tan * width / height + up * (1 - (y / height) * 2) * tan
    d = d - back
    return d / np.linalg.norm(d)


def _sphere_hit(d: np.ndarray) -> np.ndarray:
    """Where a ray from CAMERA's eye meets the unit sphere at the origin (its normal)."""
    eye = np.asarray(CAMERA.eye)
    b = d @ eye
    return eye + (-b - math.sqrt(b * b - (eye @ eye - 1.0))) * d


def _floor_hit(d: np.ndarray) -> np.ndarray:
    eye = np.asarray(CAMERA.eye)
    return eye + (-eye[1] / d[1]) * d


def _mirror(d: np.ndarray, n: np.ndarray) -> np.ndarray:
    return d - 2.0 * (d @ n) * n


def test_ray_differentials_match_finite_differences_between_pixels(device):
    """The mirror direction's change one pixel along x and y (and the normal's), on the
    unit sphere and on the floor, against central differences of the exact reflection
    between rays a hundredth of a pixel apart: the formula's own terms, not the pixels."""
    from wgpu_skybox.checks.footprint import footprints

    rng = np.random.default_rng(29)
    points, curvatures, expected = [], [], {"reflected x": [], "reflected y": [], "normal x": []}
    e = 0.01
    while len(points) < 60:
        x, y = rng.uniform(0, SIZE[0]), rng.uniform(0, SIZE[1])
        d = _ray(CAMERA, x, y)
        eye = np.asarray(CAMERA.eye)
        on_sphere = (d @ eye) ** 2 - (eye @ eye - 1.0) > 1e-3
        if not on_sphere and d[1] >= -1e-3:
            continue  # the sky: no surface
        hit = _sphere_hit if on_sphere else _floor_hit
        normal = (lambda p: p) if on_sphere else (lambda p: np.array([0.0, 1.0, 0.0]))

        def mirrored(x, y, hit=hit, normal=normal):
            ray = _ray(CAMERA, x, y)
            return _mirror(ray, normal(hit(ray)))

        points.append(hit(d))
        curvatures.append(1.0 if on_sphere else 0.0)
        expected["reflected x"].append((mirrored(x + e, y) - mirrored(x - e, y)) / (2 * e))
        # The shader's y is the screen's up: a row up is y - 1.
        expected["reflected y"].append((mirrored(x, y - e) - mirrored(x, y + e)) / (2 * e))
        nx = normal(hit(_ray(CAMERA, x + e, y))) - normal(hit(_ray(CAMERA, x - e, y)))
        expected["normal x"].append(nx / (2 * e))
    assert 0 < sum(curvatures) < len(points)  # both surfaces are in the sample
    for output, values in expected.items():
        got = footprints(device, CAMERA, SIZE, np.array(points), np.array(curvatures), output)
        want = np.array(values)
        scale = np.maximum(np.linalg.norm(want, axis=1), 1e-6)
        error = np.linalg.norm(got - want, axis=1) / scale
        moving = np.linalg.norm(want, axis=1) > 1e-6
        assert error[moving].max() < 1e-3, (output, error.max())
        if output == "normal x":  # a flat floor's normal does not turn
            flat = np.array(curvatures) == 0.0
            assert np.abs(got[flat]).max() == 0.0


def _read(device, texture, level: int, texel_bytes: int, dtype) -> np.ndarray:
    width = max(1, texture.size[0] >> level)
    height = max(1, texture.size[1] >> level)
    layers = texture.size[2]
    row = -(-width * texel_bytes // 256) * 256
    data = device.queue.read_texture(
        {"texture": texture, "origin": (0, 0, 0), "mip_level": level},
        {"offset": 0, "bytes_per_row": row, "rows_per_image": height},
        (width, height, layers),
    )
    raw = np.frombuffer(data, dtype).reshape(layers, height, row // np.dtype(dtype).itemsize)
    return raw[:, :, : width * 4].reshape(layers, height, width, 4).astype(np.float64)


def _build(device, scene, settings):
    from wgpu_skybox.gpu.sky_cube import SkyCube

    plan = ws.make_plan(scene, settings)
    return plan, SkyCube(device, plan.cubemap, use_cache=False)


def test_the_radiance_chain_is_the_mean_of_the_texels_before_it(device):
    """Level 0 holds the sky's texels as light (the 8-bit sRGB cube decoded), each level
    after it the mean of four texels of the one before, to half-float precision (level 0
    within 0.002: lavapipe's sRGB view decodes up to 0.0016 from the formula)."""
    from wgpu_skybox.skies.colour import srgb_to_linear

    scene = ROUGH.with_sky(face_size=32)
    plan, cube = _build(device, replace(scene, color="srgb"), "fine")
    assert plan.cubemap.radiance_levels == 6  # 32 down to 1
    chain = cube.builder.texture(RADIANCE_MIPS)
    sky = _read(device, cube.builder.texture("sky cube map"), 0, 4, np.uint8)
    level0 = _read(device, chain, 0, 8, np.float16)
    np.testing.assert_allclose(level0[..., :3], srgb_to_linear(sky[..., :3] / 255.0), atol=2e-3)
    previous = level0
    for level in range(1, plan.cubemap.radiance_levels):
        texels = _read(device, chain, level, 8, np.float16)
        n = texels.shape[1]
        means = previous.reshape(6, n, 2, n, 2, 4).mean(axis=(2, 4))
        np.testing.assert_allclose(texels[..., :3], means[..., :3], rtol=2e-3, atol=1e-4)
        previous = texels


def _dfg_half_vectors(c: float, rho: float, m: int = 300) -> np.ndarray:
    """(A, B) by the midpoint rule over GGX's two sampling variables (a change of
    variables of the integral, not its Monte Carlo estimate)."""
    a2 = (rho * rho) ** 2
    v = np.array([math.sqrt(1 - c * c), 0.0, c])
    x1, x2 = np.meshgrid((np.arange(m) + 0.5) / m, (np.arange(m) + 0.5) / m)
    phi = 2 * np.pi * x1
    cos_h = np.sqrt((1 - x2) / (1 + (a2 - 1) * x2))
    sin_h = np.sqrt(1 - cos_h**2)
    h = np.stack([sin_h * np.cos(phi), sin_h * np.sin(phi), cos_h], -1)
    vh = h @ v
    nl = (2 * vh[..., None] * h - v)[..., 2]
    ok = (nl > 0) & (vh > 0)
    gv = nl * np.sqrt(c * c * (1 - a2) + a2)
    gl = c * np.sqrt(nl * nl * (1 - a2) + a2)
    w = np.where(ok, 0.5 / (gv + gl) * 4 * vh * nl / cos_h, 0.0)
    fc = (1 - vh) ** 5
    return np.array([(w * (1 - fc)).mean(), (w * fc).mean()])


def _dfg_directions(c: float, rho: float, m: int = 1200) -> np.ndarray:
    """(A, B) by the midpoint rule over the light's directions: D Vis (n.l) dl."""
    a2 = (rho * rho) ** 2
    v = np.array([math.sqrt(1 - c * c), 0.0, c])
    theta, phi = np.meshgrid(
        (np.arange(m) + 0.5) / m * np.pi / 2, (np.arange(2 * m) + 0.5) / (2 * m) * 2 * np.pi
    )
    light = np.stack([np.sin(theta) * np.cos(phi), np.sin(theta) * np.sin(phi), np.cos(theta)], -1)
    h = light + v
    h /= np.linalg.norm(h, axis=-1, keepdims=True)
    nh, nl, vh = h[..., 2], light[..., 2], h @ v
    q = nh * nh * (a2 - 1) + 1
    vis = 0.5 / (nl * np.sqrt(c * c * (1 - a2) + a2) + c * np.sqrt(nl * nl * (1 - a2) + a2))
    f = a2 / (np.pi * q * q) * vis * nl * np.sin(theta) * (np.pi / 2 / m) * (np.pi / m)
    fc = (1 - vh) ** 5
    return np.array([(f * (1 - fc)).sum(), (f * fc).sum()])


def test_the_dfg_table_matches_two_quadratures(device):
    """The table's (A, B) against the integral by two midpoint rules (over the half
    vector's sampling variables, and, where the lobe is wide enough, over the light's
    directions); 1024 Hammersley samples and half floats: within 0.01 (0.015 at
    grazing views, n.v < 0.05, where the lobe's samples leave the hemisphere)."""
    plan, cube = _build(device, ROUGH.with_sky(face_size=16), "fine")
    n = plan.cubemap.dfg_size
    table = _read(device, cube.builder.texture(DFG_TABLE), 0, 8, np.float16)[0]
    assert table.shape == (n, n, 4)
    for i in range(0, n, 5):
        for j in range(0, n, 5):
            c, rho = max(i / (n - 1), 1e-3), j / (n - 1)
            bound = 0.015 if c < 0.05 else 0.01
            error = np.abs(table[j, i, :2] - _dfg_half_vectors(c, rho)).max()
            assert error <= bound, (c, rho, table[j, i, :2])
    for i, j in ((32, 32), (57, 44), (13, 63), (44, 22)):
        c, rho = i / (n - 1), j / (n - 1)
        np.testing.assert_allclose(_dfg_directions(c, rho), _dfg_half_vectors(c, rho), atol=1e-3)
        np.testing.assert_allclose(table[j, i, :2], _dfg_directions(c, rho), atol=0.01)
    # At roughness 0 the split sum is Schlick's: A = 1 - (1 - c)^5, B = (1 - c)^5.
    c = np.maximum(np.arange(n) / (n - 1), 1e-3)
    np.testing.assert_allclose(table[0, :, 0], 1 - (1 - c) ** 5, atol=2e-3)
    np.testing.assert_allclose(table[0, :, 1], (1 - c) ** 5, atol=2e-3)


def _mips(device, scene, samples: int) -> list:
    """Levels 0 to 3 of the sky's cube, prefiltered with ``samples``."""
    settings = replace(ws.QUALITY_PRESETS["fine"], prefilter_samples=samples)
    if scene.sky.layout == "atmosphere":
        settings = replace(settings, sun_disc="baked")
    plan, cube = _build(device, scene, settings)
    texture = cube.builder.texture("sky cube map")
    return [_read(device, texture, k, 8, np.float16)[..., :3] for k in range(4)]


@pytest.mark.slow  # two 16,384-sample prefilters
@pytest.mark.parametrize("sky", ["sunset panorama", "physical sky, disc baked"])
def test_the_prefilter_converges_on_a_bright_sun(device, sky):
    """Filtered importance sampling on a sun of 10^4 and more in the cube (the sunset
    panorama's disc is 40,000; the physical sky's at 8 degrees, a disc smaller than a
    texel): the mean error of the first three mips against 16,384 samples falls at every
    step from 16 samples to 1024, to half or less, and at 1024 is within 10 % of the mean
    light (measured: at most 8.2 %, and 0.33 of 16's; with n fixed samples of level 0, more
    samples did not converge: each that hit the sun carried all of it). Monte Carlo alone
    would fall to 1/8 over the 64 times the samples; the rest is the levels' blur, which
    falls by one level each four times the samples (docs/formulas.md, section 11)."""
    from wgpu_skybox.model.atmosphere import Atmosphere

    if sky == "sunset panorama":
        scene = replace(ROUGH, sky=ws.load_scene("docs/scenes/sunset.toml").sky)
    else:
        atmosphere = Atmosphere(sun_elevation=8.0, sun_azimuth=0.0)
        scene = replace(ROUGH, sky=ws.Sky(atmosphere=atmosphere), color="srgb")
    # Faces of 128: the panorama's disc (0.53 degrees) spans a texel of 0.7 degrees.
    scene = scene.with_sky(face_size=128)
    sky_texels, *reference = _mips(device, scene, 16384)
    assert sky_texels.max() > 1e4 * np.median(sky_texels)  # the sun stands out
    errors = []
    for samples in (16, 64, 256, 1024):
        got = _mips(device, scene, samples)[1:]
        errors.append([np.abs(g - r).mean() / r.mean() for g, r in zip(got, reference)])
    errors = np.array(errors)
    assert np.all(np.diff(errors, axis=0) < 0), errors  # every mip, every step
    assert np.all(errors[-1] <= errors[0] / 2), errors
    assert np.all(errors[-1] < 0.10), errors


def test_the_seed_scene_keeps_the_seed_preset_and_every_other_takes_fine():
    """The seed's own scene is planned with the seed's settings (its bytes); a scene of
    any other kind (a rough metal, a scene file's) with "fine": footprint reflections,
    the split sum (specular antialiasing stays off: docs/accuracy.md)."""
    assert ws.make_plan().cubemap.footprint is False
    assert ws.make_plan().cubemap.radiance_levels == 0
    rough = ws.make_plan(ROUGH)
    assert rough.cubemap.footprint and rough.cubemap.dfg_size == 64
    sphere = rough.pass_named("sphere").state
    assert sphere.constant("reflection_footprint") and not sphere.constant("specular_aa")
    assert "dfg" in rough.pass_named("sphere").shader
    seed = ws.make_plan(ROUGH, "seed")
    assert not seed.cubemap.footprint and seed.cubemap.dfg_size == 0
    assert "reflections_sharp" in seed.pass_named("sphere").shader
    assert seed.environment_beside == ()
    assert [b[1] for b in rough.environment_beside] == [RADIANCE_MIPS, DFG_TABLE]
