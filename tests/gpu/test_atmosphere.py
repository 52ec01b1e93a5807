"""The atmosphere: its WGSL functions held to closed forms, its sky to an independent float64
integral (wgpu_skybox/checks/atmosphere_reference.py), its hard cases, and what it builds.

The formulas are in docs/formulas.md, section 13.
"""

from __future__ import annotations

import math
from dataclasses import fields, replace

import numpy as np
import pytest

from wgpu_skybox.checks.atmosphere_functions import atmosphere_function, atmosphere_view
from wgpu_skybox.checks.atmosphere_reference import AtmosphereReference
from wgpu_skybox.gpu.compute import SkyBuilder
from wgpu_skybox.model.atmosphere import EFFECTS, Atmosphere, sun_direction
from wgpu_skybox.model.scene import Floor, Scene, Sky
from wgpu_skybox.model.settings import RenderSettings
from wgpu_skybox.outputs.sky_export import sky_layers
from wgpu_skybox.plan.make import make_plan
from wgpu_skybox.skies.cube_faces import cube_directions

EARTH = Atmosphere()
R, H = EARTH.planet_radius, EARTH.atmosphere_height
FACE = 64
FLOAT_CUBE = RenderSettings(texel_format="rgba32float")
# The disc baked into the cube's texels (by default the scene's passes draw it per pixel
# and the cube holds the sky alone): the bake's disc is held to its energy here.
BAKED_DISC = RenderSettings(texel_format="rgba32float", sun_disc="baked")


def sky_scene(**keys) -> Scene:
    return Scene(sky=Sky(atmosphere=Atmosphere(**keys), face_size=FACE), spheres=(), floor=None)


def baked(device, settings=FLOAT_CUBE, **keys) -> np.ndarray:
    """The GPU's cube (6, FACE, FACE, 3) of the atmosphere with ``keys``."""
    return sky_layers(sky_scene(**keys), settings, device)


def float64_distance_to_top(h, mu):
    r, top = R + h, R + H
    return -r * mu + np.sqrt(r * r * (mu * mu - 1) + top * top)


def float64_distance_to_ground(h, mu):
    r = R + h
    return -r * mu - np.sqrt(r * r * (mu * mu - 1) + R * R)


# -- 1. the functions against closed forms, within 1e-3 ---------------------------------------


@pytest.mark.quick
def test_the_distances_to_the_top_and_the_ground_are_the_closed_forms(device):
    h = np.array([0.0, 1.0, 10.0, 200.0, 1e3, 1e4, 5e4, 99e3])
    mu = np.linspace(-1, 1, 41)
    hh, mm = np.meshgrid(h, mu, indexing="ij")
    out = atmosphere_function(device, EARTH, "distances", np.stack([hh, mm, hh * 0], -1))
    top = float64_distance_to_top(hh, mm)
    assert np.allclose(out[..., 0], top, rtol=1e-3, atol=1e-3 * (H - hh))
    horizon = -np.sqrt(hh * (2 * R + hh)) / (R + hh)
    assert np.allclose(out[..., 3], horizon, atol=1e-6)
    ground = mm < horizon
    assert np.array_equal(out[..., 2] == 1.0, ground)
    expected = float64_distance_to_ground(hh[ground], mm[ground])
    assert np.allclose(out[..., 1][ground], expected, rtol=1e-3)


def test_a_metre_above_the_ground_the_horizon_falls_where_float64_puts_it(device):
    """The naive float32 test r^2 (mu^2 - 1) + R^2 >= 0 carries 2.4e6 m^2 of rounding in
    r^2, a fifth of 2Rh at h = 1 m: rays 1e-5 from the horizon go the wrong way."""
    for h in (0.5, 1.0, 10.0):
        horizon = -math.sqrt(h * (2 * R + h)) / (R + h)
        mu = horizon + np.array([-3e-5, -1e-5, 1e-5, 3e-5])
        out = atmosphere_function(
            device, EARTH, "distances", np.stack([mu * 0 + h, mu, mu * 0], -1)
        )
        assert list(out[:, 2]) == [1.0, 1.0, 0.0, 0.0], h
        # The ground's distance there: about sqrt(2 R h), to the float64 value within 1e-3.
        expected = float64_distance_to_ground(h, mu[:2])
        assert np.allclose(out[:2, 1], expected, rtol=1e-3), (h, out[:2, 1], expected)


@pytest.mark.quick
def test_the_altitude_along_a_ray_keeps_metres_near_the_ground(device):
    h = np.array([0.0, 1.0, 10.0, 1e3])
    for mu in (0.0, 1e-4, -1e-4, 0.5):
        t = np.array([1.0, 10.0, 1e3, 1e4])
        hh, tt = np.meshgrid(h, t, indexing="ij")
        out = atmosphere_function(device, EARTH, "altitude", np.stack([hh, hh * 0 + mu, tt], -1))
        r = R + hh
        # float64 here (float32's r(t) - R would be off by up to 0.5 m); a point below
        # the ground is taken at it.
        exact = np.maximum(np.sqrt(r * r + tt * tt + 2 * r * mu * tt) - R, 0.0)
        assert np.allclose(out[..., 0], exact, rtol=1e-4, atol=1e-3), (mu, out[..., 0], exact)


@pytest.mark.quick
def test_the_optical_depth_of_an_exponential_and_of_the_tent_are_their_integrals(device):
    vertical = np.array([[0.0, 1.0, 400.0], [1e3, 1.0, 400.0], [2e4, 1.0, 400.0]])
    rayleigh = Atmosphere(effects=["rayleigh"])
    out = atmosphere_function(device, rayleigh, "optical depth", vertical)[:, :3]
    hs = rayleigh.rayleigh_scale_height
    h = vertical[:, :1]
    exact = np.array(rayleigh.rayleigh_scattering) * hs * (np.exp(-h / hs) - np.exp(-H / hs))
    assert np.allclose(out, exact, rtol=1e-3), (out, exact)
    mie = Atmosphere(effects=["mie"])
    out = atmosphere_function(device, mie, "optical depth", vertical)[:, 0]
    hs = mie.mie_scale_height
    exact = mie.mie_extinction * hs * (np.exp(-h[:, 0] / hs) - np.exp(-H / hs))
    assert np.allclose(out, exact, rtol=1e-3), (out, exact)
    # The ozone tent, 1 at 25 km and 0 at 10 and 40 km: its area is 15 km.
    ozone = Atmosphere(effects=["ozone"])
    out = atmosphere_function(device, ozone, "optical depth", vertical[:1])[0, :3]
    assert np.allclose(out, np.array(ozone.ozone_absorption) * 15e3, rtol=1e-3), out
    # Only the effects asked for are in it: the ozone-free depth of a Rayleigh sky.
    assert atmosphere_function(device, rayleigh, "optical depth", vertical)[0, 3] == 0.0


@pytest.mark.quick
def test_the_phase_functions_integrate_to_one_over_the_sphere(device):
    nu = np.linspace(-1.0, 1.0, 200_001)
    for g in (0.0, 0.5, 0.8, 0.95):
        model = Atmosphere(mie_g=g)
        out = atmosphere_function(device, model, "phases", np.stack([nu, nu * 0, nu * 0], -1))
        for k in (0, 1):
            total = 2 * np.pi * np.trapezoid(out[:, k].astype(np.float64), nu)
            assert abs(total - 1.0) < 1e-3, (g, k, total)


@pytest.mark.quick
def test_the_transmittance_lut_parametrisation_round_trips(device):
    h = np.array([0.0, 1.0, 10.0, 200.0, 1e3, 1e4, 5e4, 99e3, 1e5])
    mu = np.linspace(-1, 1, 81)
    hh, mm = np.meshgrid(h, mu, indexing="ij")
    keep = ~(mm < -np.sqrt(hh * (2 * R + hh)) / (R + hh))  # the LUT holds rays to the top
    # At the top itself a ray going up has no length: every mu >= 0 is x_mu = 0 there.
    keep &= ~((hh == H) & (mm >= 0.0))
    out = atmosphere_function(device, EARTH, "lut", np.stack([hh, mm, hh * 0], -1))
    uv, back = out[..., :2][keep], out[..., 2:][keep]
    assert (uv >= -1e-6).all() and (uv <= 1 + 1e-6).all()
    assert np.allclose(back[:, 0], hh[keep], atol=1.0, rtol=1e-3), "altitude"
    assert np.allclose(back[:, 1], mm[keep], atol=1e-3), "cosine"


# -- 2. the sky against the float64 integral ---------------------------------------------------

ELEVATIONS = (60.0, 10.0, 2.0, 0.0, -2.0, -6.0)
SUBSETS = (("rayleigh",), ("rayleigh", "mie"), ("rayleigh", "mie", "ozone", "sun_disc"))
SAMPLES = 1000


def _samples(layers, sun, eye_altitude=EARTH.altitude):
    """SAMPLES texels above the horizon (and more than 2 degrees from the sun, whose disc
    is checked by its energy): (directions, GPU radiance)."""
    directions = cube_directions(FACE).reshape(-1, 3)
    horizon = -math.sqrt(eye_altitude * (2 * R + eye_altitude)) / (R + eye_altitude)
    away = directions @ np.asarray(sun) < math.cos(math.radians(2.0))
    index = np.flatnonzero((directions[:, 1] > horizon) & away)
    index = index[np.random.default_rng(7).choice(len(index), SAMPLES, replace=False)]
    return directions[index], layers.reshape(-1, 3)[index].astype(np.float64)


def relative_rms(gpu, reference) -> float:
    return float(np.sqrt(((gpu - reference) ** 2).sum() / (reference**2).sum()))


@pytest.mark.slow
def test_single_scattering_matches_the_brute_force_integral_within_one_percent(device):
    """500 steps along each view ray, 200 towards the sun at each: relative RMS over the
    sphere above the horizon, at six sun elevations and three effect subsets."""
    errors = {}
    for elevation in ELEVATIONS:
        for effects in SUBSETS:
            model = Atmosphere(sun_elevation=elevation, effects=effects)
            layers = baked(device, sun_elevation=elevation, effects=effects)
            directions, gpu = _samples(layers, model.sun)
            reference, _ = AtmosphereReference(model).sky(directions, model.sun)
            errors[elevation, effects] = relative_rms(gpu, reference)
    worst = max(errors.values())
    assert worst <= 0.01, {k: round(v, 4) for k, v in errors.items()}


# Hillaire's multiple-scattering LUT assumes the light of the second and higher orders
# arrives at a point alike from every direction. Against the reference's orders 2-5 it is
# 1.3 % low with the sun at 60 degrees and 4-5 % low from 10 degrees down (its LUT's size
# and steps do not change that: docs/accuracy.md); the 2 % holds at 60 only.
MULTIPLE_BOUNDS = {60.0: 0.02, 10.0: 0.05, 2.0: 0.05}


@pytest.mark.slow
def test_multiple_scattering_is_held_to_the_orders_of_the_reference(device):
    """The GPU's sky with every effect against the float64 single scattering plus the
    reference's orders 2-5 (on the grid the CI can afford: finer ones change these
    elevations' figures by under 0.4 %, docs/accuracy.md)."""
    effects = ("rayleigh", "mie", "ozone", "multiple", "sun_disc")
    # The air's orders alone, as docs/accuracy.md measures them: a black ground.
    solved = AtmosphereReference(Atmosphere(effects=effects, ground_albedo=0.0))
    solved.solve_multiple(orders=4, grid=(12, 24, 24, 12))
    errors = {}
    for elevation in MULTIPLE_BOUNDS:
        model = Atmosphere(sun_elevation=elevation, effects=effects, ground_albedo=0.0)
        layers = baked(device, sun_elevation=elevation, ground_albedo=0.0)
        directions, gpu = _samples(layers, model.sun)
        reference = AtmosphereReference(model)
        reference.adopt_multiple(solved)
        single, _ = reference.sky(directions, model.sun, with_multiple=False)
        full, _ = reference.sky(directions, model.sun)
        errors[elevation] = relative_rms(gpu, full)
        # Multiple scattering is a fifth to a third of this sky: leaving it out is far off.
        assert relative_rms(single, full) > 0.15, elevation
    assert all(errors[e] <= bound for e, bound in MULTIPLE_BOUNDS.items()), errors


# -- the ground, lit by the sun and the sky ---------------------------------------------------


def _ground_lut(device, model) -> tuple:
    """The GPU's ground irradiance LUT for ``model``: (its texels' sun cosines, the
    irradiance per unit sun irradiance (N, 3))."""
    cube = make_plan(sky_scene(**_keys(model)), FLOAT_CUBE).cubemap
    builder = SkyBuilder(device, cube.build)
    builder.run(tuple(p.name for p in cube.atmosphere.luts))
    texture = builder.texture("ground irradiance LUT")
    width = texture.size[0]
    data = device.queue.read_texture(
        {"texture": texture, "origin": (0, 0, 0), "mip_level": 0},
        {"offset": 0, "bytes_per_row": width * 8, "rows_per_image": 1},
        (width, 1, 1),
    )
    texels = np.frombuffer(data, np.float16).reshape(width, 4)[:, :3].astype(np.float64)
    return np.linspace(-1.0, 1.0, width), texels  # the first and last texels at -1, 1


def _keys(model) -> dict:
    return {f.name: getattr(model, f.name) for f in fields(model)}


def test_the_ground_irradiance_lut_is_the_hemisphere_integral(device):
    """Each texel of the LUT (its midpoints in mu^2 by azimuths, the bake's march)
    against the reference's own float64 integral of its radiance seen from the ground
    (Gauss-Legendre in mu, brute-force marches), the sun from 6 degrees below the
    horizon to the zenith: within 1.5 % (measured at most 1.2 %)."""
    model = Atmosphere(effects=AIR)
    mu_s, lut = _ground_lut(device, model)
    pick = np.flatnonzero(mu_s > -0.1)[::4]
    reference = AtmosphereReference(model).ground_integral(mu_s[pick], with_multiple=False)
    allowed = 0.015 * reference + 1e-3 * reference.max()
    assert (np.abs(lut[pick] - reference) <= allowed).all(), np.abs(lut[pick] / reference - 1).max()
    # It is the sky's light: several per cent of the sun's at the zenith, none at night.
    assert 0.02 < reference[-1, 2] < 0.2 and (lut[mu_s < -0.5] < 1e-4).all()


@pytest.mark.slow
def test_the_reference_s_ground_irradiance_has_converged():
    """Twice its nodes, azimuths and steps change the reference's hemisphere integral by
    less than 1e-3 (measured 2e-4)."""
    model = Atmosphere(effects=AIR)
    mu_s = np.array([-0.05, 0.01, 0.17, 1.0])
    coarse = AtmosphereReference(model).ground_integral(mu_s)
    fine = AtmosphereReference(model, ground_quadrature=(32, 64, 160, 100)).ground_integral(mu_s)
    assert np.abs(coarse / fine - 1).max() < 1e-3


# Measured with the orders of the reference (the ground reflecting each into the next):
# at most 3.6 % (60), 8.3 % (10) and 20 % (2) off, the GPU's multiple scattering low near
# the horizon as above it. The issue asks for 25 % at 10 degrees.
GROUND_BOUNDS = {60.0: 0.05, 10.0: 0.10, 2.0: 0.25}


@pytest.mark.slow
def test_the_ground_below_the_horizon_is_held_to_the_reference(device):
    """The planet's ground at the default albedo 0.3, lit by the sun and the sky and seen
    through the air, just below the horizon and down to 37 degrees below it, towards the
    sun, across and away from it: each ray within GROUND_BOUNDS of the float64 reference
    (its own ground term and orders), and lit: brighter than at albedo 0."""
    effects = ("rayleigh", "mie", "ozone", "multiple", "sun_disc")
    solved = AtmosphereReference(Atmosphere(effects=effects))
    solved.solve_multiple(orders=4, grid=(12, 24, 24, 12))
    horizon = -math.sqrt(EARTH.altitude * (2 * R + EARTH.altitude)) / (R + EARTH.altitude)
    directions = _around(horizon - np.array([0.002, 0.01, 0.05, 0.2, 0.6]))
    errors = {}
    for elevation in GROUND_BOUNDS:
        model = Atmosphere(sun_elevation=elevation, effects=effects)
        scene = Scene(sky=Sky(atmosphere=model, face_size=8), spheres=(), floor=None)
        gpu = atmosphere_view(device, scene, FLOAT_CUBE, directions)
        assert gpu[:, 3].all()  # every one ends on the ground
        reference = AtmosphereReference(model)
        reference.adopt_multiple(solved)
        full, _ = reference.sky(directions, model.sun)
        errors[elevation] = float(np.abs(gpu[:, :3] / full - 1).max())
        black = replace(model, ground_albedo=0.0)
        dark = atmosphere_view(device, scene.with_sky(atmosphere=black), FLOAT_CUBE, directions)
        assert (gpu[:, :3] > dark[:, :3]).all(), elevation
    assert all(errors[e] <= bound for e, bound in GROUND_BOUNDS.items()), errors


@pytest.mark.slow
def test_the_reference_itself_has_converged():
    """Twice its steps change the float64 reference by far less than the tolerance."""
    model = Atmosphere(sun_elevation=2.0, effects=("rayleigh", "mie", "ozone"))
    directions = cube_directions(16).reshape(-1, 3)
    directions = directions[directions[:, 1] > 0.0]
    coarse, _ = AtmosphereReference(model).sky(directions, model.sun)
    fine, _ = AtmosphereReference(model, view_steps=1000, sun_steps=400).sky(directions, model.sun)
    assert relative_rms(coarse, fine) < 1e-3


def test_the_sun_disc_carries_the_sun_s_irradiance_through_the_air(device):
    """Summed over the texels it covers (radiance x solid angle), the disc gives back the
    sun's irradiance times the transmittance towards it."""
    elevation = 30.0
    air = ["rayleigh", "mie", "ozone"]
    # Nothing else: no air, a black ground.
    alone = dict(effects=["sun_disc"], ground_albedo=0.0)
    disc = baked(device, BAKED_DISC, sun_elevation=elevation, **alone)
    sky_only = baked(device, BAKED_DISC, sun_elevation=elevation, effects=air)
    with_disc = baked(device, BAKED_DISC, sun_elevation=elevation, effects=[*air, "sun_disc"])
    # Drawn per pixel (the default), the disc is not in the cube: the sky's alone.
    drawn = baked(device, sun_elevation=elevation, effects=[*air, "sun_disc"])
    assert np.array_equal(drawn, sky_only)
    solid = _texel_solid_angles(FACE)
    assert abs((disc[..., 0] * solid).sum() - 1.0) < 0.01  # no air: all of it
    # And a ground of albedo 0.3 under it, lit by the sun alone: its radiance 0.3 / pi
    # sin(e) over the lower hemisphere's 2 pi adds 2 x 0.3 sin(e).
    lit = baked(
        device, BAKED_DISC, sun_elevation=elevation, effects=["sun_disc"], ground_albedo=0.3
    )
    ground = 2 * 0.3 * math.sin(math.radians(elevation))
    assert abs((lit[..., 0] * solid).sum() - (1.0 + ground)) < 0.01
    model = Atmosphere(sun_elevation=elevation, effects=air)
    mu_s = math.sin(math.radians(elevation))
    through = AtmosphereReference(model).sun_transmittance(model.altitude, mu_s)
    energy = ((with_disc - sky_only) * solid[..., None]).sum(axis=(0, 1, 2))
    assert np.allclose(energy, through, rtol=0.01), (energy, through)


# The model's whole range of sun radii, from a thousandth of a texel at face 1024 to
# twice a face-16 texel; and a sun on a cube corner, where its points fall on three faces.
DISC_RADII = (1e-5, 3e-5, 1e-4, 3e-4, 1e-3, 0.004675, 0.02, 0.2)
CORNER = (math.degrees(math.asin(1 / math.sqrt(3))), 45.0)  # elevation, azimuth of (1,1,1)


@pytest.mark.parametrize("face", [16, 64, 256, 1024])
@pytest.mark.parametrize("radius", DISC_RADII)
def test_the_sun_disc_keeps_its_energy_at_every_radius_and_face_size(device, radius, face):
    """With no air the disc's radiance x solid angle, summed over the cube, is the sun's
    irradiance (1) within 1 %, however small the disc against a texel, in a face's middle
    and on a cube corner; in half floats too wherever the plan says its energy is kept
    (it says it may be clipped only in half floats, for a disc far smaller than a texel)."""
    solid = _texel_solid_angles(face)
    for elevation, azimuth in ((30.0, 10.0), CORNER):
        keys = dict(
            sun_elevation=elevation,
            sun_azimuth=azimuth,
            sun_angular_radius=radius,
            effects=["sun_disc"],
            ground_albedo=0.0,  # the disc's energy alone
        )
        scene = Scene(
            sky=Sky(atmosphere=Atmosphere(**keys), face_size=face), spheres=(), floor=None
        )
        for settings in (BAKED_DISC, RenderSettings(sun_disc="baked")):
            layers = sky_layers(scene, settings, device)
            energy = float((layers[..., 0] * solid).sum())
            plan = make_plan(scene, settings)
            said = plan.describe()
            kept = "its energy kept" in said
            assert kept or "past rgba16float's 65504: its energy may be clipped" in said, said
            if kept:
                assert abs(energy - 1.0) < 0.01, (radius, face, elevation, energy)
            else:
                assert plan.cubemap.format == "rgba16float", said


def test_the_disc_at_the_most_steps_stays_in_lavapipe_s_loop_budget(device):
    """lavapipe ends an invocation's loops silently after 65,535 iterations in all: a disc
    counted on 256 x 256 subsamples of a texel is 65,536 alone, beside six faces' marches
    of up to 4096 steps, and a quarter of the disc was lost. Under the cap (64 a side,
    smaller discs on their own 1024 points) all of it is there."""
    solid = _texel_solid_angles(16)
    for radius in (0.0078125, 0.015625, 0.03125):  # 256, 128 and 64 subsamples at face 16
        model = Atmosphere(
            sun_angular_radius=radius, sun_elevation=30.0, effects=["sun_disc"], ground_albedo=0.0
        )
        scene = Scene(sky=Sky(atmosphere=model, face_size=16), spheres=(), floor=None)
        settings = replace(BAKED_DISC, atmosphere_steps=4096)
        energy = float((sky_layers(scene, settings, device)[..., 0] * solid).sum())
        assert abs(energy - 1.0) < 0.01, (radius, energy)


def _texel_solid_angles(size: int) -> np.ndarray:
    """Each texel's solid angle (6, N, N): the closed form of a face rectangle's."""
    c = np.linspace(-1, 1, size + 1)

    def corner(x, y):
        return np.arctan2(x * y, np.sqrt(x * x + y * y + 1))

    x0, x1 = c[None, :-1], c[None, 1:]
    y0, y1 = c[:-1, None], c[1:, None]
    face = corner(x1, y1) - corner(x0, y1) - corner(x1, y0) + corner(x0, y0)
    return np.broadcast_to(face, (6, size, size))


# -- 3. hard cases -----------------------------------------------------------------------------

ALTITUDES = (0.0, 1.0, 10.0, 1e3, 1e5, 4e5, 2e6)  # 1e5: the top itself; 2e6: beyond


@pytest.mark.slow
def test_every_texel_is_finite_and_non_negative_from_the_ground_to_beyond_the_top(device):
    for altitude in ALTITUDES:
        for elevation in (60.0, 0.0, -6.0, -18.0):
            layers = baked(device, altitude=altitude, sun_elevation=elevation)
            assert np.isfinite(layers).all() and (layers >= 0).all(), (altitude, elevation)


AIR = ("rayleigh", "mie", "ozone")


def _around(mu, azimuths=(0.0, 90.0, 180.0)) -> np.ndarray:
    """Unit directions of cosine ``mu`` (an array) at each azimuth from the sun's."""
    mu = np.asarray(mu, float)[:, None]
    a = np.radians(np.asarray(azimuths))[None, :]
    side = np.sqrt(1 - mu * mu)
    d = np.stack(np.broadcast_arrays(np.sin(a) * side, mu, -np.cos(a) * side), -1)
    return d.reshape(-1, 3)


def _held_to_the_reference(device, model, directions, where, either_side=None):
    """The GPU's view rays against the reference's; ``either_side``: a mask of rays that
    graze the ground exactly, which may go either way (float32 rounds their cosine), held
    to the reference ray 1e-7 below or above."""
    scene = Scene(sky=Sky(atmosphere=model, face_size=8), spheres=(), floor=None)
    gpu = atmosphere_view(device, scene, FLOAT_CUBE, directions)
    reference, _ = AtmosphereReference(model).sky(directions, model.sun)
    assert np.isfinite(gpu).all() and (gpu[:, :3] >= 0).all(), where
    if either_side is not None:
        for shift in (-1e-7, 1e-7):
            moved = directions[either_side].copy()
            moved[:, 1] += shift
            moved /= np.linalg.norm(moved, axis=1, keepdims=True)
            side, _ = AtmosphereReference(model).sky(moved, model.sun)
            closer = np.abs(gpu[either_side, :3] - side) < np.abs(
                gpu[either_side, :3] - reference[either_side]
            )
            reference[either_side] = np.where(closer, side, reference[either_side])
    # Within 2 % of each direction's own value, or 1e-3 of the brightest beside it (a ray
    # that ends on the ground at once carries almost nothing).
    allowed = 0.02 * reference + 1e-3 * reference.max()
    worst = np.abs(gpu[:, :3] - reference) - allowed
    assert (worst <= 0).all(), (where, directions[worst.max(1).argmax()], worst.max())
    return gpu


@pytest.mark.parametrize("altitude", [0.0, 1.0, 10.0, 1e3, 1e5])
def test_rays_beside_the_horizon_match_the_float64_integral(device, altitude):
    """Rays at the horizon and 1e-5 and 1e-3 either side of its cosine: each matches the
    float64 reference, so the only step between the rows is the physical one (the ground
    ends the ray). The naive float32 ground test, r^2 (mu^2 - 1) + R^2 >= 0, carries 2.4e6
    m^2 of rounding against 2Rh = 1.3e7 m^2 at 1 m and sends these rays the wrong way."""
    horizon = -math.sqrt(altitude * (2 * R + altitude)) / (R + altitude)
    mu = horizon + np.array([-1e-3, -1e-5, 0.0, 1e-5, 1e-3])
    for elevation in (10.0, 0.0, -6.0, -18.0):
        model = Atmosphere(sun_elevation=elevation, altitude=altitude, effects=AIR)
        directions = _around(mu)
        tangent = np.repeat(mu == horizon, len(directions) // len(mu))
        gpu = _held_to_the_reference(device, model, directions, (altitude, elevation), tangent)
        ground = gpu[:, 3].reshape(len(mu), -1)
        assert ground[:2].all() and not ground[3:].any(), (altitude, elevation)


@pytest.mark.parametrize("altitude", [4e5, 2e6])
def test_from_space_the_limb_is_there_between_every_texel(device, altitude):
    """Seen from 400 km and 2000 km the atmosphere is a thin ring between the cosines of
    the ground's and the top's tangents: every direction across it, 400 of them, matches
    the reference, and each one inside carries light."""
    r = R + altitude
    ground_tangent = -math.sqrt(altitude * (2 * R + altitude)) / r
    top_tangent = -math.sqrt((altitude - H) * (2 * R + H + altitude)) / r
    mu = np.linspace(ground_tangent - 0.01, top_tangent + 0.01, 400)
    model = Atmosphere(sun_elevation=60.0, altitude=altitude, effects=AIR)
    directions = _around(mu, (0.0,))
    gpu = _held_to_the_reference(device, model, directions, altitude)
    inside = (mu > ground_tangent) & (mu < top_tangent)
    assert inside.sum() > 50 and (gpu[inside, 2] > 0).all()
    assert (gpu[mu > top_tangent, :3] == 0).all()  # above the top: nothing in the way


def test_the_sky_darkens_steadily_as_the_sun_sets_below_six_degrees(device):
    totals = []
    for elevation in (-6.0, -8.0, -10.0, -12.0, -14.0, -16.0, -18.0):
        layers = baked(device, sun_elevation=elevation)
        totals.append(float(layers[..., 1].mean()))
    assert all(a > b for a, b in zip(totals, totals[1:])), totals
    assert totals[-1] < 1e-3 * totals[0]


def test_plans_build_only_the_effects_asked_for():
    def plan(effects):
        scene = Scene(sky=Sky(atmosphere=Atmosphere(effects=effects)), spheres=(), floor=None)
        return make_plan(scene).cubemap.atmosphere

    everything = plan(EFFECTS)
    targets = ["transmittance", "multiscatter", "ground", "cube"]
    assert [p.target for p in everything.passes] == targets
    assert everything.passes[2].reads == (
        "atmosphere parameters",
        "transmittance LUT",
        "LUT sampler",
        "multiple-scattering LUT",
    )
    assert "ground irradiance LUT" in everything.passes[-1].reads
    single = plan(["rayleigh", "mie"])
    assert [p.target for p in single.passes] == ["transmittance", "ground", "cube"]
    sky = single.passes[-1]
    assert "atmosphere_single" in sky.shader and "atmosphere_multiple" not in sky.shader
    constants = dict(sky.constants)
    assert constants["use_ozone"] == 0 and constants["sun_disc"] == 0
    assert constants["use_rayleigh"] == 1 and constants["use_mie"] == 1
    assert [p.sun for p in everything.passes] == [False, False, False, True]
    # A black ground reflects nothing: no ground LUT, nothing of it bound or joined.
    scene = Scene(sky=Sky(atmosphere=Atmosphere(ground_albedo=0.0)), spheres=(), floor=None)
    black = make_plan(scene).cubemap.atmosphere
    assert [p.target for p in black.passes] == ["transmittance", "multiscatter", "cube"]
    assert "atmosphere_ground_black" in black.passes[-1].shader
    assert "ground irradiance LUT" not in black.passes[-1].reads
    assert "atmosphere_ground_lit" in everything.passes[-1].shader


@pytest.mark.parametrize(
    "keys, named",
    [
        ({"sun_elevation": 90.5}, "sun_elevation"),
        ({"sun_elevation": float("nan")}, "sun_elevation"),
        ({"altitude": -1.0}, "altitude"),
        ({"altitude": float("inf")}, "altitude"),
        ({"rayleigh_scattering": (1e-6, -1e-6, 0.0)}, "rayleigh_scattering"),
        ({"mie_scattering": -1e-6}, "mie_scattering"),
        ({"ozone_absorption": (0.0, 0.0, -1.0)}, "ozone_absorption"),
        ({"mie_extinction": 1e-6}, "mie_extinction"),
        ({"effects": []}, "effects"),
        ({"effects": ["fog"]}, "effects"),
        ({"effects": ["mie", "mie"]}, "effects"),
        ({"mie_g": 1.0}, "mie_g"),
    ],
)
def test_bad_values_name_their_key(keys, named):
    with pytest.raises(ValueError, match=named):
        Atmosphere(**keys)


def test_the_sun_direction_follows_its_angles():
    assert np.allclose(sun_direction(0, 0), (0, 0, -1))
    assert np.allclose(sun_direction(0, 90), (1, 0, 0))
    assert np.allclose(sun_direction(90, 0), (0, 1, 0), atol=1e-12)
    e = math.radians(30)
    assert np.allclose(Atmosphere().sun, (0, math.sin(e), -math.cos(e)))


def test_any_valid_atmosphere_bakes_finite_non_negative_texels(device):
    """Forty atmospheres drawn across every key's range (tiny planets, thick air, a sun
    brighter than half floats hold, the eye far out in space): never a NaN, an
    infinity or a negative texel, in half and in full floats."""
    rng = np.random.default_rng(2026)
    for case in range(40):
        radius = float(10 ** rng.uniform(3, 9))
        height = float(10 ** rng.uniform(0, 8))
        keys = {
            "sun_elevation": float(rng.uniform(-90, 90)),
            "sun_azimuth": float(rng.uniform(-360, 360)),
            "planet_radius": radius,
            "atmosphere_height": height,
            "altitude": float(rng.choice([0.0, 1.0, height, 10 ** rng.uniform(0, 2) * radius])),
            "rayleigh_scattering": tuple(10 ** rng.uniform(-9, -2, 3)),
            "rayleigh_scale_height": float(10 ** rng.uniform(0, 7)),
            "mie_scattering": float(10 ** rng.uniform(-9, -3)),
            "mie_g": float(rng.uniform(-0.999, 0.999)),
            "ozone_absorption": tuple(10 ** rng.uniform(-9, -3, 3)),
            "ground_albedo": float(rng.uniform(0, 1)),
            "sun_irradiance": float(10 ** rng.uniform(-9, 9)),
            "sun_angular_radius": float(10 ** rng.uniform(-5, math.log10(0.2))),
            "effects": tuple(e for e in EFFECTS if rng.uniform() < 0.7) or ("rayleigh",),
        }
        keys["mie_extinction"] = keys["mie_scattering"] * float(rng.uniform(1, 3))
        keys["altitude"] = min(keys["altitude"], 100 * radius)
        settings = FLOAT_CUBE if case % 2 else RenderSettings(texel_format="rgba16float")
        scene = Scene(sky=Sky(atmosphere=Atmosphere(**keys), face_size=16), spheres=(), floor=None)
        layers = sky_layers(scene, settings, device)
        assert np.isfinite(layers).all() and (layers >= 0).all(), keys


# -- 4. the command line -----------------------------------------------------------------------


@pytest.mark.parametrize(
    "args, named",
    [
        (["--sun-elevation", "5"], "--sun-elevation moves the atmosphere's sun"),
        (["--sky-model", "atmosphere", "--sun-elevation", "95"], "sun_elevation"),
        (["--sky-model", "atmosphere", "--sun-azimuth", "1e9"], "sun_azimuth"),
        (["--sky-model", "atmosphere", "--sky", "analytic"], "the atmosphere is baked"),
        (["--sky-model", "nebula"], "--sky-model"),
    ],
)
def test_bad_sun_options_are_exit_2_naming_them(tmp_path, args, named, cli):

    out = tmp_path / "out.png"
    result = cli("snapshot", out, "--size", "32x24", *args)
    assert result.returncode == 2 and named in result.stderr, result.stderr
    assert "Traceback" not in result.stderr and not out.exists()


@pytest.mark.parametrize(
    "line, named",
    [
        ("altitude = -5.0", "altitude"),
        ("rayleigh_scattering = [1e-6, -1e-6, 0]", "rayleigh_scattering"),
        ('effects = ["rayleigh", "smog"]', "smog"),
        ("effects = []", "effects"),
        ("mie_g = 1.5", "mie_g"),
        ('effects = "rayleigh"', "effects"),
    ],
)
def test_bad_atmosphere_keys_in_a_scene_are_exit_2_naming_them(tmp_path, line, named, cli):

    scene = tmp_path / "bad.toml"
    scene.write_text(f'[sky]\nmodel = "atmosphere"\n{line}\n')
    result = cli("plan", "--scene", scene)
    assert result.returncode == 2 and named in result.stderr, result.stderr
    assert result.stderr.count("\n") == 1 and "error:" in result.stderr


def test_the_plan_lists_each_pass_and_leaves_out_what_is_not_asked(cli):

    everything = cli("plan", "--sky-model", "atmosphere").stdout
    assert "atmosphere pass transmittance LUT: 256x64, 40 steps a texel" in everything
    assert "atmosphere pass multiple-scattering LUT: 32x32, 64 directions x 20 steps" in everything
    ground = "atmosphere pass ground irradiance LUT: 128x1, 1024 directions x 32 steps"
    assert f"{ground}, 0.00 MiB, once" in everything
    assert (
        "sky bake: 6 x 256x256, 48 steps a texel, 3.00 MiB, re-run when the sun moves" in everything
    )


def test_export_sky_writes_the_radiance_itself(device, tmp_path, cli):
    """The panorama of the atmosphere, as OpenEXR: its top row is the zenith's radiance,
    which the float64 integral gives within 1 %."""
    from wgpu_skybox.skies.images import read_image

    out = tmp_path / "sky.exr"
    args = ("--sky-model", "atmosphere", "--sun-elevation", "20")
    result = cli("export-sky", out, "--layout", "equirect", "--size", "64", *args)
    assert result.returncode == 0, result.stderr
    panorama = read_image(str(out))
    model = Atmosphere(sun_elevation=20.0, effects=AIR)
    zenith_row = np.pi * (0.5 / panorama.shape[0])  # the top row's centre, from the zenith
    direction = np.array([[0.0, math.cos(zenith_row), math.sin(zenith_row)]])
    reference, _ = AtmosphereReference(model).sky(direction, model.sun, with_multiple=False)
    single = cli(
        "export-sky",
        tmp_path / "single.exr",
        "--layout",
        "equirect",
        "--size",
        "64",
        *args,
        "--scene",
        _scene_file(tmp_path, AIR),
    )
    assert single.returncode == 0, single.stderr
    top = read_image(str(tmp_path / "single.exr"))[0].mean(axis=0)
    assert np.allclose(top, reference[0], rtol=0.01), (top, reference[0])
    assert (panorama[0].mean(axis=0) > top).all()  # multiple scattering adds to it


def _scene_file(folder, effects):
    path = folder / "effects.toml"
    names = ", ".join(f'"{e}"' for e in effects)
    path.write_text(f'[sky]\nmodel = "atmosphere"\nsun_elevation = 20.0\neffects = [{names}]\n')
    return path


def test_a_still_sun_costs_nothing_a_frame_and_a_moved_one_only_its_bake(device):
    """A fixed camera and metal: nothing is written a frame. Moving the sun re-runs the
    bake into the same textures (no new pipeline, the LUTs untouched) and gives exactly
    the frame a renderer made for that sun draws."""
    from dataclasses import replace

    from wgpu_skybox import CameraRig, Floor, OffscreenRenderer, Sphere

    sky = Sky(atmosphere=Atmosphere(sun_elevation=5.0), face_size=64)
    scene = Scene(
        sky=sky,
        camera=CameraRig(eye=(0, 1.5, 5), target=(0, 1.2, 0)),
        spheres=(Sphere(material="gold", roughness=0.3),),
        floor=Floor(lit="sky"),
    )
    assert make_plan(scene).per_frame == () and make_plan(scene).static
    renderer = OffscreenRenderer(device, scene)
    before = renderer.render(0.0, (160, 120))
    pipelines = renderer.stats.pipelines_created
    resources = renderer.scene_renderer.sky_cube.builder.resources
    names = ("transmittance LUT", "multiple-scattering LUT", "ground irradiance LUT")
    luts = {name: resources[name] for name in names}
    renderer.scene_renderer.move_sun(9.0, 0.0)
    after = renderer.render(0.0, (160, 120))
    assert renderer.stats.pipelines_created == pipelines
    assert all(resources[name] is lut for name, lut in luts.items())  # kept, not remade
    assert renderer.scene_renderer.sky_cube.builder.resources is resources
    moved = scene.with_sky(atmosphere=replace(sky.atmosphere, sun_elevation=9.0))
    assert np.array_equal(after, OffscreenRenderer(device, moved).render(0.0, (160, 120)))
    assert not np.array_equal(before, after)
    # The move made a new plan from the moved model: one sun, and the plan says it.
    moved_plan = renderer.scene_renderer.plan
    assert moved_plan == make_plan(moved)
    assert "sun at 9 deg" in moved_plan.describe()
    assert renderer.scene_renderer.scene == moved
    with pytest.raises(ValueError, match="sun_elevation"):
        renderer.scene_renderer.move_sun(91.0, 0.0)
    assert renderer.scene_renderer.plan == moved_plan  # a refused move changes nothing


def test_a_change_of_state_runs_again_only_the_passes_whose_input_changed():
    from wgpu_skybox.plan.changes import passes_to_run_again

    # A fixed exposure and an unlit floor: no irradiance is built, which a moved sun
    # would run again too.
    sky = Sky(atmosphere=Atmosphere(sun_elevation=5.0), face_size=32, exposure=10)
    scene = Scene(sky=sky, floor=Floor(lit="none"))
    plan = make_plan(scene)
    assert passes_to_run_again(plan, make_plan(scene)) == ()
    moved = make_plan(scene.with_sky(atmosphere=replace(sky.atmosphere, sun_azimuth=30.0)))
    again = passes_to_run_again(plan, moved)
    # The cube's bake reads the sun, and the mirrors' radiance chain (the default
    # quality's) and the sky's light (the drawn sun's and the irradiance) read the cube;
    # the LUTs do not (they hold every sun angle).
    baked = tuple(p.name for p in plan.cubemap.atmosphere.passes if p.sun)
    chain = tuple(f"radiance mip {k}" for k in range(plan.cubemap.radiance_levels))
    assert len(chain) == 6  # faces of 32 down to 1
    assert again == (*baked, *chain, "irradiance partial sums", "irradiance total")
    assert again and "transmittance LUT" not in again
    for other in (
        scene.with_sky(face_size=64),
        scene.with_sky(atmosphere=replace(sky.atmosphere, altitude=2.0)),
        replace(scene, floor=None),
    ):
        with pytest.raises(ValueError, match="make a new renderer"):
            passes_to_run_again(plan, make_plan(other))
