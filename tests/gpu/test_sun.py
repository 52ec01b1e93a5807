"""The sun as a light of its own (shaders/sun.wgsl, docs/formulas.md section 14): its disc
drawn per pixel and its light on the metals, each held against an integral over the disc
computed here in numpy, independently of the shader's own quadrature."""

from __future__ import annotations

import numpy as np
import pytest

from wgpu_skybox.checks import sun_light

RADIUS = 0.004675  # the model's sun_angular_radius
SUN = np.array([0.3, 0.6, -0.74])
SUN = SUN / np.linalg.norm(SUN)
LIGHT = np.array([1.0, 0.8, 0.55])  # irradiance through the air, a channel each
# The limb law of the formulas: I(mu) / I(1) = mu^alpha, a channel each.
ALPHA = np.array([0.397, 0.503, 0.652])

pytestmark = pytest.mark.quick


def _basis(axis):
    helper = np.array([1.0, 0.0, 0.0]) if abs(axis[1]) > 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(axis, helper)
    u /= np.linalg.norm(u)
    return u, np.cross(axis, u)


def _disc_points(rings=300, turns=256):
    """Directions over the disc on a polar grid, their solid angles, and their limb
    radiance per unit centre radiance (mu^alpha, mu the cosine on the sun's surface)."""
    gamma_edges = np.linspace(0.0, RADIUS, rings + 1)
    gamma = 0.5 * (gamma_edges[1:] + gamma_edges[:-1])
    phi = (np.arange(turns) + 0.5) * 2 * np.pi / turns
    solid = (np.cos(gamma_edges[:-1]) - np.cos(gamma_edges[1:])) * 2 * np.pi / turns
    u, w = _basis(SUN)
    g, p = np.meshgrid(gamma, phi, indexing="ij")
    d = np.cos(g)[..., None] * SUN + np.sin(g)[..., None] * (
        np.cos(p)[..., None] * u + np.sin(p)[..., None] * w
    )
    x = np.sin(g) / np.sin(RADIUS)  # the projected radius on the sun's face
    mu = np.sqrt(np.clip(1.0 - x * x, 0.0, 1.0))
    limb = mu[..., None] ** ALPHA
    return d.reshape(-1, 3), np.repeat(solid, turns), limb.reshape(-1, 3)


def _centre_radiance():
    """The centre radiance that gives irradiance LIGHT over the disc (numerically)."""
    _, solid, limb = _disc_points()
    return LIGHT / (limb * solid[:, None]).sum(0)


def test_the_disc_at_its_centre_is_its_irradiance_over_its_limb_darkened_solid_angle(device):
    """At the centre, seen through a footprint far smaller than the disc, the radiance is
    the irradiance over the disc's solid angle weighted by the limb law, a channel each;
    halfway out (x = 0.5, so mu = 0.866) it is darker by mu^alpha, most in blue."""
    u, _ = _basis(SUN)
    halfway = np.cos(0.5 * RADIUS) * SUN + np.sin(0.5 * RADIUS) * u
    got = sun_light.disc_radiance(
        device, [SUN, halfway], [1e-3 * RADIUS] * 2, radius=RADIUS, sun=SUN, light=LIGHT
    )
    centre = _centre_radiance()
    np.testing.assert_allclose(got[0], centre, rtol=2e-3)
    x = np.sin(0.5 * RADIUS) / np.sin(RADIUS)
    np.testing.assert_allclose(got[1], centre * np.sqrt(1 - x * x) ** ALPHA, rtol=5e-3)
    assert got[1][2] / got[0][2] < got[1][0] / got[0][0]  # blue darkens most


@pytest.mark.parametrize("pixels_per_radius", [40.0, 4.0, 1.0, 0.3, 0.05])
def test_the_disc_keeps_its_energy_at_every_size_on_screen(device, pixels_per_radius):
    """Pixels of one angular size each show the disc's mean radiance over their footprint:
    their radiances times their solid angles add up to the sun's irradiance, whether the
    disc spans eighty pixels or a twentieth of one (a point sample would miss it or
    show it whole in one pixel). A grid of pixel centres offset from the sun's."""
    side = RADIUS / pixels_per_radius  # a pixel's angular side
    reach = int(np.ceil((RADIUS + 2 * side) / side)) + 1
    u, w = _basis(SUN)
    sums = []
    for offset in ((0.0, 0.0), (0.37, 0.81)):
        k = np.arange(-reach, reach + 1)
        a, b = np.meshgrid((k + offset[0]) * side, (k + offset[1]) * side, indexing="ij")
        d = SUN + a[..., None] * u + b[..., None] * w  # a tangent plane's pixels
        norm = np.linalg.norm(d, axis=-1, keepdims=True)
        d = d / norm
        solid = side * side / norm[..., 0] ** 3
        got = sun_light.disc_radiance(
            device,
            d.reshape(-1, 3),
            np.full(d.size // 3, side),
            radius=RADIUS,
            sun=SUN,
            light=LIGHT,
        )
        sums.append((got * solid.reshape(-1, 1)).sum(0))
    for total in sums:
        np.testing.assert_allclose(total, LIGHT, rtol=0.01)


def _ggx_times_cosine(n, v, light, f0, a):
    """GGX with Smith's height-correlated visibility and Schlick's Fresnel, times n.l."""
    nl = light @ n
    nv = max(n @ v, 1e-4)
    h = light + v
    h /= np.linalg.norm(h, axis=-1, keepdims=True)
    nh = np.clip(h @ n, 0.0, 1.0)
    a2 = a * a
    distribution = a2 / (np.pi * (nh * nh * (a2 - 1) + 1) ** 2)
    gv = nl * np.sqrt(nv * nv * (1 - a2) + a2)
    gl = nv * np.sqrt(nl * nl * (1 - a2) + a2)
    visibility = 0.5 / (gv + gl)
    vh = np.clip(h @ v, 0.0, 1.0)
    fresnel = f0 + (1 - f0) * (1 - vh[:, None]) ** 5
    value = fresnel * (distribution * visibility * nl)[:, None]
    return np.where((nl > 0)[:, None], value, 0.0)


@pytest.mark.parametrize("roughness", [0.1, 0.25, 0.6, 1.0])
def test_a_metal_reflects_the_disc_as_the_integral_of_ggx_over_it(device, roughness):
    """A rough metal's light from the sun is the integral over the disc of GGX times the
    cosine times the limb-darkened radiance: held within 1 % (of the highlight's peak)
    for normals at, near and far from the mirror direction."""
    view = np.array([0.1, 0.2, 0.97])
    view /= np.linalg.norm(view)
    f0 = np.array([1.0, 0.78, 0.34])  # gold
    half = SUN + view
    half /= np.linalg.norm(half)
    u, w = _basis(half)
    a = roughness * roughness
    normals = [half]
    for spread in (0.3, 1.0, 2.5):  # offsets of the normal in lobe widths
        for turn in (0.0, 2.1, 4.0):
            n = half + spread * a * (np.cos(turn) * u + np.sin(turn) * w)
            normals.append(n / np.linalg.norm(n))
    normals = np.array(normals)
    got = sun_light.specular(
        device, normals, roughness, radius=RADIUS, sun=SUN, light=LIGHT, view=view, f0=f0
    )
    d, solid, limb = _disc_points(rings=120, turns=96)
    radiance = _centre_radiance() * limb * solid[:, None]
    expected = np.array([(_ggx_times_cosine(n, view, d, f0, a) * radiance).sum(0) for n in normals])
    peak = expected.max(0)
    assert np.abs(got - expected).max() <= 0.01 * peak.max(), (got, expected)


def test_two_circles_share_the_area_a_grid_counts(device):
    """The lens two circles share, against a count on a fine grid: apart, touching,
    crossing, one inside the other."""
    cases = [(1.0, 0.5, 2.0), (1.0, 0.5, 1.4), (1.0, 0.5, 1.0), (1.0, 0.5, 0.3), (1.0, 1.0, 0.7)]
    cases += [(1.0, 3.0, 2.5), (0.2, 1.0, 1.1)]
    got = sun_light.circles_overlap(device, *np.array(cases).T)
    grid = np.linspace(-4.0, 4.0, 2401)
    x, y = np.meshgrid(grid, grid)
    cell = (grid[1] - grid[0]) ** 2
    for (a, b, c), area in zip(cases, got):
        counted = np.count_nonzero((x * x + y * y <= a * a) & ((x - c) ** 2 + y * y <= b * b))
        assert area == pytest.approx(counted * cell, rel=0.01, abs=0.01)


def _sun_in_view(elevation, size=(1280, 720), fov=5.0, **sky):
    """The physical sky alone, the camera aimed at the sun with a ``fov`` degree view,
    under the linear tone map and a sun of irradiance such that the disc's centre cannot
    pass 1: its pixels read back as linear light (G channel)."""
    from wgpu_skybox import CameraRig, Scene, Sky, render
    from wgpu_skybox.model.atmosphere import Atmosphere, sun_direction

    half = np.sin(0.5 * RADIUS)
    irradiance = 4 * np.pi * half * half / (1 + ALPHA.max() / 2)  # centre radiance 1
    model = Atmosphere(sun_elevation=elevation, sun_irradiance=irradiance)
    eye = np.array([0.0, 1.5, 0.0])
    target = eye + 100.0 * np.array(sun_direction(elevation, 0.0))
    scene = Scene(
        sky=Sky(atmosphere=model, tone_map="linear", exposure=1.0, **sky),
        camera=CameraRig(eye=tuple(eye), target=tuple(target), fov=fov),
        spheres=(),
        floor=None,
    )
    image = render(0.0, size, scene=scene)
    from helpers.colour_reference import srgb_decode

    return srgb_decode(image[..., 1] / 255.0)


def _disc_measures(green, fov, height):
    """The disc's equivalent diameter and circularity (its area over the ellipse inscribed
    in its bounding box: a disc 1.00, a square 1.27) from the pixels past a tenth of its
    peak, and its edge: the median over 64 radii of the distance from 90 % to 10 % of the
    value three pixels inside the nominal rim."""
    peak = green.max()
    mask = green > 0.1 * peak
    ys, xs = np.nonzero(mask)
    area = mask.sum()
    box = (ys.max() - ys.min() + 1) * (xs.max() - xs.min() + 1)
    circularity = area / (np.pi / 4 * box)
    weights = green * mask
    cy, cx = (weights * np.indices(green.shape)).reshape(2, -1).sum(1) / weights.sum()
    pixel = 2 * np.tan(np.radians(fov) / 2) / height  # at the view's centre
    rim = np.tan(RADIUS) / pixel
    steps = np.arange(rim - 6, rim + 4, 0.05)
    widths = []
    for turn in np.linspace(0, 2 * np.pi, 64, endpoint=False):
        y, x = cy + steps * np.sin(turn), cx + steps * np.cos(turn)
        y0, x0 = np.floor(y).astype(int), np.floor(x).astype(int)
        fy, fx = y - y0, x - x0
        g = green
        profile = (
            g[y0, x0] * (1 - fy) * (1 - fx)
            + g[y0, x0 + 1] * (1 - fy) * fx
            + g[y0 + 1, x0] * fy * (1 - fx)
            + g[y0 + 1, x0 + 1] * fy * fx
        )
        inside = np.interp(rim - 3, steps, profile)
        high = steps[profile >= 0.9 * inside].max()
        low = steps[profile <= 0.1 * inside].min()
        widths.append(low - high)
    return 2 * np.sqrt(area / np.pi), circularity, float(np.median(widths)), 2 * rim


@pytest.mark.parametrize("elevation", [2.0, 10.0, 60.0])
def test_the_sun_is_a_round_disc_of_its_true_size(elevation):
    """Aimed at with a 5 degree view at 1280x720, the sun is a disc of the model's angular
    size: its equivalent diameter within 5 % of 2 r (77 pixels), its circularity at most
    1.03, its edge (limb and pixel together) 1 to 3 pixels from 90 % to 10 %. The disc
    baked into the cube measured 3.2 times its size and 1.26 round at 10 degrees."""
    green = _sun_in_view(elevation)
    diameter, circularity, edge, expected = _disc_measures(green, 5.0, 720)
    assert diameter == pytest.approx(expected, rel=0.05), (diameter, expected)
    assert circularity <= 1.03, circularity
    assert 1.0 <= edge <= 3.0, edge


def _blobs(mask) -> int:
    """The 8-connected groups of True pixels in ``mask``."""
    seen = np.zeros_like(mask)
    count = 0
    for start in zip(*np.nonzero(mask)):
        if seen[start]:
            continue
        count += 1
        stack = [start]
        seen[start] = True
        while stack:
            y, x = stack.pop()
            for dy in (-1, 0, 1):
                for dx in (-1, 0, 1):
                    q = (y + dy, x + dx)
                    inside = 0 <= q[0] < mask.shape[0] and 0 <= q[1] < mask.shape[1]
                    if inside and mask[q] and not seen[q]:
                        seen[q] = True
                        stack.append(q)
    return count


@pytest.mark.parametrize("samples", [64, 1024])
def test_a_rough_metal_under_a_high_sun_shows_one_highlight(samples):
    """docs/scenes/sunrise.toml with the sun 60 degrees up, 1280x720: the rough gold
    sphere's saturated pixels form at most two blobs (the sun's light by GGX over its
    disc, the prefiltered mips holding the sky alone). With the disc baked into the cube
    it showed 36 blobs at 64 samples and 57 at 256."""
    from dataclasses import replace

    from wgpu_skybox import RenderSettings, render
    from wgpu_skybox.model.scene_file import load_scene

    from helpers.raytrace import camera_rays, hit_sphere

    scene = load_scene("docs/scenes/sunrise.toml")
    moved = replace(scene.sky.atmosphere, sun_elevation=60.0)
    scene = scene.with_sky(atmosphere=moved)
    width, height = 1280, 720
    image = render(
        0.0, (width, height), scene=scene, settings=RenderSettings(prefilter_samples=samples)
    )
    camera = scene.camera
    rays = camera_rays(camera.eye, camera.target, camera.fov, width, height)
    gold = next(s for s in scene.spheres if s.material == "gold")
    t, closest = hit_sphere(camera.eye, rays, np.array(gold.center), gold.radius)
    inside = np.isfinite(t) & (closest < 0.97 * gold.radius)  # off the rim
    saturated = inside & (image[..., :3].min(-1) >= 250)
    assert inside.sum() > 30_000  # the sphere is about 220 pixels across
    assert _blobs(saturated) <= 2, _blobs(saturated)


def _sphere_hits(points, rays, spheres):
    """True where the ray from each point along each direction meets a sphere."""
    hit = np.zeros(rays.shape[:-1], bool)
    for centre, radius in spheres:
        oc = points[:, None, :] - np.asarray(centre)
        b = np.einsum("prc,prc->pr", rays, oc)
        c = np.einsum("prc,prc->pr", oc, oc) - radius * radius
        disc = b * b - c
        hit |= (disc >= 0) & (-b - np.sqrt(np.maximum(disc, 0)) > 0)
    return hit


# A unit sphere resting on the floor, another smaller one beside it, the sun 30 degrees up
# ahead (towards -Z): their shadows fall towards +Z.
SHADOW_SPHERES = (((0.0, 1.0, 0.0), 1.0), ((2.5, 0.6, -0.5), 0.6))
SHADOW_SUN = np.array([0.0, np.sin(np.radians(30.0)), -np.cos(np.radians(30.0))])


def test_a_sphere_hides_the_share_of_the_sun_a_monte_carlo_count_finds(device):
    """Points of the floor across the shadows' umbrae, penumbrae and the light beyond: the
    share of the sun's disc no sphere hides (two circles' overlap on the sky) against rays
    to 20,000 points of the disc; at the shadow's edge the penumbra is the sun's size
    widened by the distance to the sphere. The sun's disc is 10 times its size here, so
    the penumbrae are wide enough to be sampled."""
    from wgpu_skybox.checks.shadows import shadow_shares

    radius = 10 * RADIUS
    z = np.linspace(0.5, 5.5, 41)
    points = np.concatenate(
        [np.stack([np.zeros_like(z), np.zeros_like(z), z], -1), [[2.5, 0.0, 0.6], [2.9, 0, 1]]]
    )
    got = shadow_shares(device, points, SHADOW_SPHERES, SHADOW_SUN, radius)[:, 0]
    rng = np.random.default_rng(3)
    u, w = _basis(SHADOW_SUN)
    rho = radius * np.sqrt(rng.random(20000))
    turn = rng.random(20000) * 2 * np.pi
    rays = SHADOW_SUN + np.tan(rho)[:, None] * (
        np.cos(turn)[:, None] * u + np.sin(turn)[:, None] * w
    )
    rays /= np.linalg.norm(rays, axis=1, keepdims=True)
    rays = np.broadcast_to(rays, (len(points), *rays.shape))
    counted = 1.0 - _sphere_hits(points, rays, SHADOW_SPHERES).mean(1)
    assert np.abs(got - counted).max() < 0.015, np.c_[got, counted]
    assert counted.min() == 0.0 and counted.max() == 1.0  # umbra and light both seen
    assert ((counted > 0.05) & (counted < 0.95)).sum() >= 3  # and penumbrae


def test_a_sphere_on_the_floor_takes_its_form_factor_of_the_sky(device):
    """The share of a uniform sky's irradiance on the floor that the spheres leave,
    against cosine-weighted rays over the hemisphere: a sphere resting on the floor takes
    cos(phi) (r / d)^2 of it, half the sky at its point of contact."""
    from wgpu_skybox.checks.shadows import shadow_shares

    x = np.array([0.02, 0.3, 0.7, 1.0, 1.5, 2.5, 4.0])
    points = np.stack([x, np.zeros_like(x), np.zeros_like(x) - 2.0 * (x > 3)], -1)
    got = shadow_shares(device, points, SHADOW_SPHERES[:1], SHADOW_SUN, RADIUS)[:, 1]
    rng = np.random.default_rng(5)
    a, b = rng.random(40000), rng.random(40000) * 2 * np.pi
    rays = np.stack([np.sqrt(a) * np.cos(b), np.sqrt(1 - a), np.sqrt(a) * np.sin(b)], -1)
    rays = np.broadcast_to(rays, (len(points), *rays.shape))
    counted = 1.0 - _sphere_hits(points, rays, SHADOW_SPHERES[:1]).mean(1)
    assert np.abs(got - counted).max() < 0.01, np.c_[got, counted]
    assert got[0] < 0.01


def test_a_sphere_s_shadow_on_the_floor_is_where_the_geometry_puts_it():
    """A unit sphere on a plain floor (reflection 0) under the sun 30 degrees up, seen from
    above at 1280x720: along the line through the shadow's middle, the floor's brightness
    over that of the lit floor is the share of the sun no sphere hides (plus the sky's
    light). Where it falls from 90 % to 10 % of the way, and so the penumbra's width, is
    held to rays from the floor to the sun's disc counted in numpy (within 20 %)."""
    from wgpu_skybox import CameraRig, Floor, Scene, Sky, Sphere, render
    from wgpu_skybox.model.atmosphere import Atmosphere

    from helpers.colour_reference import srgb_decode
    from helpers.raytrace import camera_rays

    sphere = Sphere(center=(0.0, 1.0, 0.0), radius=1.0, material="diffuse")
    model = Atmosphere(sun_elevation=30.0, sun_azimuth=180.0)  # towards +Z: shadow to -Z
    floor = Floor(lit="sky", light=0.6, dark=0.6, reflection=0.0)
    camera = CameraRig(eye=(0.0, 9.0, -2.6), target=(0.0, 0.0, -2.5), fov=60)
    scene = Scene(
        sky=Sky(atmosphere=model, face_size=64, exposure=1.0, tone_map="linear"),
        camera=camera,
        spheres=(sphere,),
        floor=floor,
    )
    width, height = 1280, 720
    image = srgb_decode(render(0.0, (width, height), scene=scene)[..., 1] / 255.0)
    rays = camera_rays(camera.eye, camera.target, camera.fov, width, height)
    t = -camera.eye[1] / rays[..., 1]
    hit = np.asarray(camera.eye) + t[..., None] * rays
    column = np.argmin(np.abs(hit[height // 2, :, 0]))  # the line x = 0
    z = hit[:, column, 2]
    profile = image[:, column]
    # The brightness falls off from the lit floor to the umbra's along z < -1.7.
    lit = np.median(profile[z < -5.2])
    dark = profile[(z > -3.0) & (z < -2.0)].min()
    share = (profile - dark) / (lit - dark)
    along = (z < -2.5) & (z > -5.0)
    order = np.argsort(z[along])
    zs, ss = z[along][order], share[along][order]
    measured = np.interp(0.1, ss[::-1], zs[::-1]) - np.interp(0.9, ss[::-1], zs[::-1])
    # The same from rays to the disc, in numpy.
    sun = np.array(model.sun)
    u, w = _basis(sun)
    rng = np.random.default_rng(11)
    rho = model.sun_angular_radius * np.sqrt(rng.random(4000))
    turn = rng.random(4000) * 2 * np.pi
    disc = sun + np.tan(rho)[:, None] * (np.cos(turn)[:, None] * u + np.sin(turn)[:, None] * w)
    disc /= np.linalg.norm(disc, axis=1, keepdims=True)
    line = np.linspace(-5.0, -2.5, 400)
    points = np.stack([np.zeros_like(line), np.zeros_like(line), line], -1)
    rays_to_sun = np.broadcast_to(disc, (len(points), *disc.shape))
    seen = 1.0 - _sphere_hits(points, rays_to_sun, ((sphere.center, 1.0),)).mean(1)
    expected = np.interp(0.1, seen[::-1], line[::-1]) - np.interp(0.9, seen[::-1], line[::-1])
    middle = np.interp(0.5, seen[::-1], line[::-1])
    assert abs(np.interp(0.5, ss[::-1], zs[::-1]) - middle) < 0.05  # where: within 5 cm
    assert measured == pytest.approx(expected, rel=0.2), (measured, expected)
