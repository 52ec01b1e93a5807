"""Rough metals: a GGX-prefiltered mip chain of the sky, built only when a material is
rough, checked against an independent Monte Carlo integral (docs/formulas.md, 11)."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from wgpu_skybox import RenderSettings, Scene, Sky, Sphere, make_plan, render
from wgpu_skybox.model.scene import SEED_SCENE
from wgpu_skybox.model.settings import SEED_SETTINGS
from wgpu_skybox.skies.cube_faces import FACE_MATRICES, texel_coordinates
from wgpu_skybox.skies.procedural import sky

ROUGH = replace(SEED_SCENE, spheres=(replace(SEED_SCENE.spheres[0], roughness=0.5),))


def read_level(device, texture, level: int) -> np.ndarray:
    n = max(1, texture.size[0] >> level)
    data = device.queue.read_texture(
        {"texture": texture, "origin": (0, 0, 0), "mip_level": level},
        {"offset": 0, "bytes_per_row": n * 4, "rows_per_image": n},
        (n, n, 6),
    )
    return np.frombuffer(data, np.uint8).reshape(6, n, n, 4)


def sky_texture(device, scene, settings=SEED_SETTINGS):
    from wgpu_skybox.gpu.sky_cube import create_sky_cube

    plan = make_plan(scene, settings)
    texture, _, _, _ = create_sky_cube(device, plan.cubemap, use_cache=False)
    return plan, texture


def test_only_a_rough_material_builds_mips(tmp_path, cli):
    mirror, rough = make_plan(SEED_SCENE), make_plan(ROUGH)
    assert mirror.cubemap.mip_levels == 1 and mirror.cubemap.prefilter_samples == 0
    assert "rough" not in mirror.pass_named("sphere").features
    assert rough.cubemap.mip_levels == 6  # 256, 128, ..., 8
    assert "rough" in rough.pass_named("sphere").features
    assert rough.cubemap.memory_bytes > mirror.cubemap.memory_bytes * 4 / 3 * 0.99
    assert "5 GGX-prefiltered mips (64 samples, filtered importance sampling)" in rough.describe()
    with pytest.raises(ValueError, match="leave out --sky analytic"):
        make_plan(ROUGH, RenderSettings(sky="analytic"))
    with pytest.raises(ValueError, match="roughness"):
        Sphere(roughness=1.5)
    scene = tmp_path / "rough.toml"
    scene.write_text("[sky]\n[[sphere]]\nroughness = 0.3\n")
    result = cli("plan", "--scene", scene, "--prefilter-samples", 256)
    assert result.returncode == 0 and "GGX-prefiltered mips (256 samples," in result.stdout
    assert cli("plan", "--prefilter-samples", 0).returncode == 2
    scene.write_text("[sky]\n[[sphere]]\nroughness = -1\n")
    bad = cli("plan", "--scene", scene)
    assert bad.returncode == 2 and "roughness" in bad.stderr


def test_a_mirror_draws_as_before(device):
    # Roughness 0 everywhere: no mips, and the frame is the seed's, byte for byte.
    scene = replace(SEED_SCENE, spheres=(replace(SEED_SCENE.spheres[0], roughness=0.0),))
    assert np.array_equal(
        render(time=1.0, size=(96, 72), scene=scene), render(time=1.0, size=(96, 72))
    )


def test_a_uniform_sky_stays_uniform_at_every_level(device, tmp_path):
    from PIL import Image

    folder = tmp_path / "grey"
    folder.mkdir()
    for name in ("px", "nx", "py", "ny", "pz", "nz"):
        Image.new("RGB", (64, 64), (90, 150, 210)).save(folder / f"{name}.png")
    scene = Scene(sky=Sky(faces=folder), spheres=(Sphere(roughness=1.0),), floor=None)
    plan, texture = sky_texture(device, scene)
    assert plan.cubemap.mip_levels == 4  # 64, 32, 16, 8
    for level in range(plan.cubemap.mip_levels):
        texels = read_level(device, texture, level)[..., :3].astype(int)
        assert np.abs(texels - [90, 150, 210]).max() <= 1, level  # the lobe keeps energy


def _ggx_reference(n, roughness, samples=400_000, seed=1):
    """E[sky(L) (N.L)] / E[N.L] over GGX half vectors (N = V), by plain Monte Carlo with
    random numbers, on the sky formula itself."""
    rng = np.random.default_rng(seed)
    a = roughness * roughness
    u1, u2 = rng.random(samples), rng.random(samples)
    cos_t = np.sqrt((1 - u2) / (1 + (a * a - 1) * u2))
    sin_t = np.sqrt(1 - cos_t**2)
    phi = 2 * math.pi * u1
    helper = np.array([0.0, 0.0, 1.0]) if abs(n[2]) < 0.999 else np.array([1.0, 0.0, 0.0])
    t = np.cross(helper, n)
    t /= np.linalg.norm(t)
    b = np.cross(n, t)
    h = (sin_t * np.cos(phi))[:, None] * t + (sin_t * np.sin(phi))[:, None] * b
    h += cos_t[:, None] * n
    l_dirs = 2 * (h @ n)[:, None] * h - n
    n_dot_l = l_dirs @ n
    keep = n_dot_l > 0
    colours = sky(l_dirs[keep] / np.linalg.norm(l_dirs[keep], axis=1, keepdims=True))
    w = n_dot_l[keep][:, None]
    return (colours * w).sum(0) / w.sum()


@pytest.mark.parametrize("level", [2, 4])
def test_prefiltered_texels_match_a_monte_carlo_integral(device, level):
    settings = RenderSettings(prefilter_samples=1024, quantize="round")
    plan, texture = sky_texture(device, ROUGH, settings)
    levels = plan.cubemap.mip_levels
    roughness = level / (levels - 1)
    texels = read_level(device, texture, level)
    n = texels.shape[1]
    c = texel_coordinates(n)
    # Texels near the sun, where the lobe's width shows, and a few elsewhere.
    for face, x, y in ((4, n // 2, n // 3), (0, n // 4, n // 2), (2, n // 2, n // 2)):
        d = FACE_MATRICES[face] @ (1.0, c[x], c[y])
        d /= np.linalg.norm(d)
        expected = 255 * _ggx_reference(d, roughness)
        got = texels[face, y, x, :3].astype(float)
        # 8-bit level 0, 1024 Hammersley points, and the reference's own noise.
        assert np.abs(got - expected).max() <= 3.0, (face, x, y, got, expected)


def test_the_most_samples_are_taken_on_every_face(device):
    """lavapipe ends an invocation's loops after 65,535 iterations in all: with six faces
    an invocation, 16,384 samples stopped short on the second face, and the faces after
    the first read only a wedge of their Hammersley points. One face an invocation: every
    face's texels match the Monte Carlo integral as at 1024 samples."""
    settings = RenderSettings(prefilter_samples=16384, quantize="round")
    plan, texture = sky_texture(device, ROUGH, settings)
    level = 2
    roughness = level / (plan.cubemap.mip_levels - 1)
    texels = read_level(device, texture, level)
    n = texels.shape[1]
    c = texel_coordinates(n)
    for face in range(6):
        d = FACE_MATRICES[face] @ (1.0, c[n // 3], c[n // 2])
        d /= np.linalg.norm(d)
        expected = 255 * _ggx_reference(d, roughness)
        got = texels[face, n // 2, n // 3, :3].astype(float)
        assert np.abs(got - expected).max() <= 3.0, (face, got, expected)


def test_more_samples_converge_to_the_reference(device):
    reference = render(
        time=1.0, size=(160, 120), scene=ROUGH, settings=RenderSettings(prefilter_samples=4096)
    ).astype(int)
    errors = []
    for samples in (4, 16, 64, 256):
        image = render(
            time=1.0,
            size=(160, 120),
            scene=ROUGH,
            settings=RenderSettings(prefilter_samples=samples),
        )
        errors.append(np.abs(image.astype(int) - reference).mean())
    assert errors == sorted(errors, reverse=True) and errors[-1] < 0.05, errors
