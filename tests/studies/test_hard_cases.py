"""Hard cases stay numerically stable: every legal input gives a correct, finite image.

Each test compares against values computed from docs/formulas.md (tests/helpers/reference.py,
tests/helpers/raytrace.py), not only that a run finished.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from wgpu_skybox import Camera, OffscreenRenderer, bake_faces, look_at, render
from wgpu_skybox.checks.cube_lookup import sample_cube
from wgpu_skybox.gpu.cube_texture import upload_cube
from wgpu_skybox.model.camera import orbit_eye
from wgpu_skybox.model.materials import cycle_material
from wgpu_skybox.model.settings import QUALITY_PRESETS, RenderSettings
from wgpu_skybox.model.timeline import FrameClock
from wgpu_skybox.skies.cube_faces import cube_directions
from wgpu_skybox.skies.procedural import SUN_DISC_COS, normalize_sun, sky

from helpers import raytrace as rt
from helpers import reference as ref
from helpers.images import assert_levels, away_from_edges, levels

SEED_MATERIAL = "chrome"


def has_clear_pixels(image):
    return bool(np.any(np.all(image[..., :3] == 0, axis=-1)))


def direction(elevation_deg, azimuth_deg):
    e, a = math.radians(elevation_deg), math.radians(azimuth_deg)
    return np.array([math.cos(e) * math.cos(a), math.sin(e), math.cos(e) * math.sin(a)])


# 1. Looking straight down and straight up -----------------------------------------


@pytest.mark.parametrize("sign", [1.0, -1.0])
@pytest.mark.parametrize("offset_deg", [0.0, 1e-9, 1e-6, 0.01])
def test_look_at_stays_orthonormal_at_the_poles(sign, offset_deg):
    for azimuth in range(0, 360, 45):
        f = direction(sign * (90.0 - offset_deg), azimuth)
        view = look_at((0.0, 0.0, 0.0), f)
        assert np.all(np.isfinite(view))
        np.testing.assert_allclose(view[:3, :3] @ view[:3, :3].T, np.eye(3), atol=1e-9)
        np.testing.assert_allclose(-view[2, :3], f, atol=1e-9)


def roll_step_degrees(a: Camera, b: Camera) -> float:
    """Angle between the right vectors of two frames."""
    ra, rb = a.view()[0, :3], b.view()[0, :3]
    return math.degrees(math.acos(np.clip(ra @ rb, -1.0, 1.0)))


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_a_camera_moving_through_the_pole_never_flips(sign):
    # Tilt through the zenith (or the nadir) in steps of 0.01 degrees.
    target = np.array([0.0, 1.0, 0.0])
    camera = Camera(eye=tuple(target - direction(sign * 89.9, 30.0)), target=tuple(target))
    worst = 0.0
    for step in range(1, 2001):
        elevation = sign * (89.9 + 0.01 * step)  # past 90: over the pole
        f = direction(elevation, 30.0)
        moved = camera.moved_to(tuple(target - f))
        assert np.all(np.isfinite(moved.view()))
        worst = max(worst, roll_step_degrees(camera, moved))
        camera = moved
    # A fixed world up would turn the image by 180 degrees at the pole.
    assert worst < 0.02


def test_a_fixed_up_does_flip_which_is_why_cameras_carry_theirs():
    f1, f2 = direction(-89.995, 30.0), direction(-89.995, 210.0)  # 0.01 deg apart
    r1, r2 = look_at((0, 0, 0), f1)[0, :3], look_at((0, 0, 0), f2)[0, :3]
    assert r1 @ r2 < -0.99  # the naive look-at flips; Camera.moved_to avoids it


def test_straight_up_and_down_render_the_sky_and_floor_exactly(offscreen):
    size = (33, 33)
    up = offscreen.render(0.0, size, Camera(eye=(5.0, 1.0, 5.0), target=(5.0, 9.0, 5.0)))
    centre_up = up[16, 16]
    assert levels(centre_up, ref.sky((0.0, 1.0, 0.0))).max() <= 2
    down = offscreen.render(0.0, size, Camera(eye=(5.0, 1.0, 5.0), target=(5.0, -9.0, 5.0)))
    # Head-on the floor reflects nothing: w = 0.4 (1 - 1)^4 = 0, so it is the checker.
    expected = ref.floor_colour((5.0, 0.0, 5.0), (0.0, 1.0, 0.0), (0.0, 0.0, 0.0))
    assert levels(down[16, 16], expected).max() <= 1
    assert not has_clear_pixels(up) and not has_clear_pixels(down)


# 2. Eye at the target ------------------------------------------------------------


def test_eye_at_the_target_is_a_value_error_and_a_cli_error(tmp_path, cli):
    with pytest.raises(ValueError, match="different points"):
        Camera(eye=(1.0, 2.0, 3.0), target=(1.0, 2.0, 3.0))
    with pytest.raises(ValueError):
        look_at((1, 2, 3), (1, 2, 3))
    result = cli("snapshot", tmp_path / "x.png", "--eye", "1,2,3", "--target", "1,2,3")
    assert result.returncode == 2 and "error:" in result.stderr
    assert not (tmp_path / "x.png").exists()


# 3. Inside the sphere, on its surface, below the floor -----------------------------


def compare_with_tracer(offscreen, camera, size, material):
    """(image, the traced colours, the traced kind of surface) of one view."""
    image = offscreen.render(0.0, size, camera, material)
    expected, kind = rt.trace(camera.eye, camera.target, camera.fov, *size, ref.MATERIALS[material])
    return image, expected, kind


def test_eye_inside_the_sphere_sees_its_inside_as_a_full_mirror(offscreen):
    # From inside, dot(n, v) < 0 is clamped to 0, so F = 1: the pure environment.
    camera = Camera(eye=(0.2, 1.1, 0.1), target=(1.0, 1.3, 0.5))
    size = (80, 60)
    image, expected, kind = compare_with_tracer(offscreen, camera, size, "gold")
    assert np.all(kind == rt.SPHERE)
    assert not has_clear_pixels(image)
    # The mesh is inscribed in the sphere: reflections differ a little near facets.
    labels = rt.seed_labels(camera.eye, camera.target, camera.fov, *size)
    assert_levels(image, expected, away_from_edges(labels), name="inside-the-sphere")


def test_eye_on_the_sphere_surface_stays_finite_and_mostly_exact(offscreen):
    point = np.array([0.0, 1.05, 0.0]) + np.array([1.0, 0.0, 0.0])
    camera = Camera(eye=tuple(point), target=(3.0, 1.0, 2.0))
    image = offscreen.render(0.0, (80, 60), camera, "steel")
    assert not has_clear_pixels(image)
    expected, kind = rt.trace(camera.eye, camera.target, 70.0, 80, 60, ref.MATERIALS["steel"])
    # Rays leaving the surface outwards see the scene as from just outside.
    rays = rt.camera_rays(camera.eye, camera.target, 70.0, 80, 60)
    labels = rt.seed_labels(camera.eye, camera.target, camera.fov, 80, 60)
    outward = (rays @ np.array([1.0, 0.0, 0.0]) > 0.2) & away_from_edges(labels)
    assert_levels(image, expected, outward, name="on-the-surface")


def test_eye_below_the_floor_looking_up(offscreen):
    camera = Camera(eye=(3.0, -2.0, 3.0), target=(1.0, 1.0, 0.0))
    size = (96, 72)
    image, expected, kind = compare_with_tracer(offscreen, camera, size, "copper")
    assert (kind == rt.FLOOR).mean() > 0.3
    assert not has_clear_pixels(image)
    floor = (kind == rt.FLOOR) & away_from_edges(
        rt.seed_labels(camera.eye, camera.target, camera.fov, *size)
    )
    # From below: dot(n, v) < 0 clamps to 0, so the reflection weight is 0.4.
    assert_levels(image, expected, floor, name="below-the-floor")


# The ray-cast sphere's proxy: a polygon facing the eye around the silhouette, and
# one across the whole view once the eye is within 1.25 grown radii of the centre
# (shaders/sphere_raycast.wgsl). Either must let every ray that meets the sphere in.
# At 160x120 and 70 degrees a pixel is 0.0117 at unit distance, so the switch lies
# near 1.25 (1.01 + 2 x 0.0117 d), d = 1.31.


def test_the_proxy_polygon_surrounds_the_circle_the_shader_widens_it_for():
    # The mesh's corners lie on the unit circle; the shader pushes them out by
    # 1 / cos(pi / sides) so that the polygon's edges, not only its corners, clear it.
    import re

    from wgpu_skybox.gpu.wgsl import shader_folder
    from wgpu_skybox.model.geometry import SILHOUETTE_SIDES, silhouette_polygon

    source = (shader_folder() / "sphere_raycast.wgsl").read_text()
    widen = float(re.search(r"const SILHOUETTE_WIDEN: f32 = ([0-9.]+);", source)[1])
    assert widen == pytest.approx(1.0 / math.cos(math.pi / SILHOUETTE_SIDES), rel=1e-12)
    corners, indices = silhouette_polygon()
    assert len(corners) == SILHOUETTE_SIDES and len(indices) == 3 * (SILHOUETTE_SIDES - 2)
    np.testing.assert_allclose(np.hypot(corners[:, 0], corners[:, 1]), 1.0, atol=1e-7)
    # The edges' midpoints, widened, lie on or beyond the circle.
    middles = widen * (corners + np.roll(corners, -1, axis=0)) / 2.0
    assert np.hypot(middles[:, 0], middles[:, 1]).min() >= 1.0 - 1e-6


@pytest.mark.parametrize(
    "distance,near,far",
    [(d, 0.1, 50.0) for d in (60.0, 6.0, 1.6, 1.33, 1.30, 1.1, 1.011, 0.6)]
    # The view-wide polygon with tiny near planes (its rays must keep their precision),
    # and with a far plane nearer than ten radii (it stands halfway there instead).
    + [(0.6, 1e-5, 50.0), (1.1, 1e-5, 50.0), (0.6, 1e-6, 5.0), (0.6, 0.3, 5.0)],
)
def test_the_ray_cast_proxy_lets_every_ray_that_meets_the_sphere_in(device, distance, near, far):
    camera_axis = np.array([0.62, 0.35, 0.70]) / np.linalg.norm([0.62, 0.35, 0.70])
    centre = np.array(rt.CENTER)
    eye = centre + distance * camera_axis
    # Looking a little past the centre, so the sphere is off the view's axis.
    target = centre - camera_axis + np.array([0.3, 0.1, 0.0])
    camera = Camera(eye=tuple(eye), target=tuple(target), near=near, far=far)
    size = (160, 120)
    # fine's edges, but the mirror read along its ray at the pixel's centre, as the ray
    # tracer does (the footprint's box filter is held to the 4x self in
    # test_clean_up_close.py).
    fine = replace(QUALITY_PRESETS["fine"], reflections="sharp")
    for quality in (RenderSettings(sphere="analytic"), fine):
        image = OffscreenRenderer(device, settings=quality).render(0.0, size, camera, "gold")
        # Not clipped by the near plane: the ray cast draws hits nearer than it too.
        expected, kind = rt.trace(eye, target, camera.fov, *size, ref.MATERIALS["gold"])
        labels = rt.seed_labels(eye, target, camera.fov, *size)
        sphere = (kind == rt.SPHERE) & away_from_edges(labels)
        if distance < 30:
            assert sphere.sum() > 50
        if sphere.any():  # a hole in the proxy would show the floor or the sky here
            assert_levels(image, expected, sphere, name=f"proxy-{distance:g}-{near:g}-{far:g}")
        assert not has_clear_pixels(image)


# 4. Grazing angles -----------------------------------------------------------------


def test_sphere_silhouette_ring_is_finite_and_close_to_the_environment(offscreen):
    camera = Camera(eye=(0.0, 1.05, 6.0), target=(0.0, 1.05, 0.0))
    size = (201, 201)
    image = offscreen.render(0.0, size, camera, "gold")
    rays = rt.camera_rays(camera.eye, camera.target, camera.fov, *size)
    t, closest = rt.hit_sphere(camera.eye, rays)
    ring = (closest > 0.95) & (closest < 0.995)  # inside the inscribed mesh
    assert ring.sum() > 50
    expected, _ = rt.shade(camera.eye, rays, ref.MATERIALS["gold"])
    levels(image, expected)[ring]
    # No ring pixel may fall below the darkest value the formulas allow: the ground's
    # blue 0.05 times the smallest f0 channel (gold's 0.34 * 0.95). A NaN from pow()
    # of a negative base would write 0 here.
    darkest = math.floor(255 * 0.05 * 0.34 * 0.95)
    assert image[ring][..., :3].min() >= darkest - 1
    # The inscribed mesh against the true sphere, at the silhouette's edge: 4 levels.
    assert_levels(image, expected, ring, p99=4.0, most=4.0, name="silhouette-ring")


def test_sphere_head_on_centre_is_exact_at_many_distances(offscreen):
    for distance in (1.2, 2.0, 5.0, 20.0, 45.0):
        camera = Camera(eye=(0.0, 1.05, 1.0 + distance), target=(0.0, 1.05, 0.0))
        image = offscreen.render(0.0, (31, 31), camera, "copper")
        expected = ref.sphere_colour(
            (0, 0, 1), (0, 0, 1), ref.sky((0, 0, 1)), ref.MATERIALS["copper"]
        )
        assert levels(image[15, 15], expected).max() <= 3, distance


def test_floor_seen_at_a_tenth_of_a_degree(offscreen):
    # The centre ray meets the floor 0.1 degrees above its plane, mid-cell.
    hit = np.array([1.0, 0.0, 3.0])
    angle = math.radians(0.1)
    distance = 2.0
    eye = hit + distance * np.array([0.0, math.sin(angle), math.cos(angle)])
    camera = Camera(eye=tuple(eye), target=tuple(hit))
    image = offscreen.render(0.0, (41, 41), camera, "chrome")
    ray = -np.array([0.0, math.sin(angle), math.cos(angle)])
    env = ref.sky(tuple(ray * np.array([1, -1, 1])))
    expected = ref.floor_colour(tuple(hit), tuple(-ray), env)
    assert levels(image[20, 20], expected).max() <= 3
    assert not has_clear_pixels(image)


# 5. Cube seams and corners -----------------------------------------------------------


def probe_faces(n):
    """A cube whose texels encode (face, x, y) in their red, green and blue bytes."""
    faces = np.zeros((6, n, n, 4), np.uint8)
    faces[..., 0] = np.arange(6)[:, None, None]
    faces[..., 1] = np.arange(n)[None, None, :]
    faces[..., 2] = np.arange(n)[None, :, None]
    faces[..., 3] = 255
    return faces


@pytest.mark.parametrize("n", [1, 2, 3, 16, 256])
def test_the_gpu_samples_every_texel_centre_back_exactly(device, n):
    faces = probe_faces(n)
    _, view = upload_cube(device, faces, label=f"probe cube {n}")
    directions = cube_directions(n, np.float32)
    got = np.rint(sample_cube(device, view, directions, "nearest") * 255).astype(np.uint8)
    mismatched = np.argwhere(np.any(got != faces, axis=-1))
    assert mismatched.size == 0, f"{len(mismatched)} texels differ, first {mismatched[:3]}"


CORNERS = [np.array([x, y, z]) / math.sqrt(3) for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]


def edge_directions(count=64):
    """Directions exactly on the 12 cube edges (two coordinates of equal magnitude)."""
    out = []
    u = np.linspace(-0.95, 0.95, count)
    for a, b, c in ((0, 1, 2), (1, 2, 0), (2, 0, 1)):
        for sa in (-1, 1):
            for sb in (-1, 1):
                d = np.zeros((count, 3))
                d[:, a], d[:, b], d[:, c] = sa, sb, u
                out.append(d / np.linalg.norm(d, axis=1, keepdims=True))
    return np.concatenate(out)


def test_edges_and_corners_sample_the_sky_without_seams(device):
    n = 256
    faces = bake_faces(n)
    _, view = upload_cube(device, faces, label="seam test cube")
    directions = np.concatenate([edge_directions(), np.array(CORNERS)])
    got = sample_cube(device, view, directions, "linear")[:, :3]
    expected = np.array([ref.sky(tuple(d)) for d in directions])
    assert np.all(np.isfinite(got))
    # Clamp-to-edge on each face: an edge sample is a texel half a texel in; the sky
    # changes by less than a level over that, so truncation (1) plus that stays <= 2.
    assert np.abs(got - expected).max() * 255 <= 2.0


def test_baked_faces_agree_across_every_shared_edge():
    n = 64
    faces = bake_faces(n).astype(int)
    dirs = cube_directions(n)
    # For every border texel, find the nearest border texel of every other face and
    # compare those whose centres are less than a texel apart (the shared edges).
    border = np.zeros((n, n), bool)
    border[0, :] = border[-1, :] = border[:, 0] = border[:, -1] = True
    pairs = 0
    for f in range(6):
        for g in range(f + 1, 6):
            a, b = dirs[f][border], dirs[g][border]
            cos = a @ b.T
            i, j = np.nonzero(cos > math.cos(1.5 * 2.0 / n))
            if len(i) == 0:
                continue
            pairs += len(i)
            ca, cb = faces[f][border][i, :3], faces[g][border][j, :3]
            # No step beyond what the continuous sky itself has between the two
            # texel centres, plus one level of truncation.
            step = 255 * np.abs(sky(a[i]) - sky(b[j]))
            assert np.all(np.abs(ca - cb) <= step + 1.0), (f, g)
    assert pairs >= 12 * n  # all twelve edges were found


# 6. The sun anywhere ------------------------------------------------------------------


def texel_solid_angles(n):
    """Exact solid angle of every texel of one face (the same for all six faces)."""

    def corner(x, y):
        return np.arctan2(x * y, np.sqrt(x * x + y * y + 1))

    e = np.linspace(-1.0, 1.0, n + 1)
    x0, x1 = e[None, :-1], e[None, 1:]
    y0, y1 = e[:-1, None], e[1:, None]
    return corner(x0, y0) - corner(x0, y1) - corner(x1, y0) + corner(x1, y1)


SUNS = {
    "seed": (0.45, 0.55, 0.85),
    "face edge": (1.0, 1.0, 0.0),
    "cube corner": (1.0, 1.0, 1.0),
    "zenith": (0.0, 1.0, 0.0),
    "below the horizon": (0.3, -0.4, -0.8),
    "face centre": (0.0, 0.0, -1.0),
}


@pytest.mark.parametrize("sun", SUNS.values(), ids=SUNS.keys())
def test_the_baked_sun_disc_keeps_its_solid_angle(sun):
    n = 256
    faces = bake_faces(n, sun=sun)
    disc = np.all(faces[..., :3] == [255, 242, 216], axis=-1)  # floor(255 * disc colour)
    area = (disc * texel_solid_angles(n)[None]).sum()
    expected = 2 * math.pi * (1 - SUN_DISC_COS)
    assert abs(area / expected - 1) < 0.05, area / expected
    # Round: every disc texel is within the cap, every texel well inside it is disc.
    cos = cube_directions(n) @ normalize_sun(sun)
    assert np.all(cos[disc] > SUN_DISC_COS)
    assert np.all(disc[cos > SUN_DISC_COS + 2e-5])


@pytest.mark.parametrize(
    "sun",
    [SUNS["face edge"], SUNS["cube corner"], SUNS["zenith"]],
    ids=["face edge", "cube corner", "zenith"],
)
def test_the_rendered_sun_disc_is_round_across_seams(device, sun):
    # The seed's preset: its truncated disc colour, its edge a step (no coverage).
    renderer = OffscreenRenderer(device, sun=sun, settings="seed")
    s = normalize_sun(sun)
    camera = Camera(eye=(0.0, 30.0, 0.0), target=tuple(np.array([0.0, 30.0, 0.0]) + s), fov=20.0)
    size = (121, 121)
    image = renderer.render(0.0, size, camera, "chrome")
    rays = rt.camera_rays(camera.eye, camera.target, camera.fov, *size, view=camera.view())
    # Linear filtering blurs the rim over one texel (2/256 rad at most), which is
    # sin(acos 0.998) * 2/256 = 5e-4 in cosine: round to within that.
    rim = math.sin(math.acos(SUN_DISC_COS)) * 2.0 / 256
    inside = rays @ s > SUN_DISC_COS + rim
    outside = rays @ s < SUN_DISC_COS - rim
    disc = np.all(image[..., :3] == [255, 242, 216], axis=-1)
    assert np.all(disc[inside]) and not np.any(disc[outside])
    assert inside.sum() > 100


def test_a_sun_below_the_horizon_lights_the_ground_side():
    faces = bake_faces(64, sun=SUNS["below the horizon"])
    assert np.any(np.all(faces[..., :3] == [255, 242, 216], axis=-1))
    with pytest.raises(ValueError):
        bake_faces(8, sun=(0.0, 0.0, 0.0))
    with pytest.raises(ValueError):
        bake_faces(8, sun=(float("nan"), 1.0, 0.0))


# 7. Long running times --------------------------------------------------------------


@pytest.mark.parametrize("t", [1e5, 1e7, 12345678.9, (2**31 - 1) / 60])
def test_long_times_show_the_same_image_as_their_phase(offscreen, t):
    size = (96, 72)
    image = offscreen.render(t, size)
    # The same frame built from docs/formulas.md in float64, directly from t.
    a = 0.4 * t
    eye = (4.5 * math.cos(a), 2.2 + 0.6 * math.sin(2 * a), 4.5 * math.sin(a))
    expected = offscreen.render(0.0, size, Camera(eye=eye), ref.material(t))
    assert levels(image, expected[..., :3] / 255.0).max() <= 1
    # And the host reduced the phases in float64 before float32.
    np.testing.assert_allclose(orbit_eye(t), eye, atol=1e-7)
    np.testing.assert_allclose(cycle_material(t), ref.material(t), atol=1e-7)


def test_the_largest_frame_number_renders(tmp_path, device, cli):
    out = tmp_path / "last.png"
    result = cli("snapshot", out, "--frame", 2**31 - 1, "--size", "32x24")
    assert result.returncode == 0, result.stderr
    result = cli("snapshot", tmp_path / "next.png", "--frame", 2**31)
    assert result.returncode == 2


def test_the_window_clock_counts_frames_not_float_increments():
    clock = FrameClock()
    clock.frames = 2**31 - 2
    clock.advance()
    assert clock.seconds() == (2**31 - 1) / 60  # exactly snapshot --frame 2**31-1
    clock.toggle_pause()
    clock.advance()
    assert clock.frames == 2**31 - 1  # paused: the clock stands still


def test_the_realtime_clock_leaves_out_paused_time():
    now = [100.0]
    clock = FrameClock(realtime=True, wallclock=lambda: now[0])
    now[0] = 101.5
    clock.toggle_pause()
    now[0] = 200.0
    assert clock.seconds() == 1.5
    clock.toggle_pause()
    now[0] = 201.0
    assert clock.seconds() == 2.5


# 8. Extreme frames ----------------------------------------------------------------------


@pytest.mark.parametrize("size", [(1, 1), (3, 2048), (2048, 3)])
def test_extreme_aspect_ratios_render_the_traced_scene(offscreen, size):
    camera = Camera.orbit(1.0)
    image = offscreen.render(1.0, size, None, "cycle")
    assert image.shape == (size[1], size[0], 4)
    assert not has_clear_pixels(image)
    expected, kind = rt.trace(camera.eye, camera.target, 70.0, *size, ref.material(1.0))
    labels = rt.seed_labels(camera.eye, camera.target, camera.fov, *size)
    inner = away_from_edges(labels, grow=0)  # frames 1 to 3 pixels across
    assert_levels(image, expected, inner, name=f"aspect-{size[0]}x{size[1]}")


def test_the_device_limit_renders_and_one_more_is_an_error(offscreen, device):
    limit = device.limits["max-texture-dimension-2d"]
    image = offscreen.render(0.0, (limit, 2))
    assert image.shape == (2, limit, 4) and not has_clear_pixels(image)
    with pytest.raises(ValueError, match=str(limit)):
        offscreen.render(0.0, (limit + 1, 2))
    with pytest.raises(ValueError, match=str(limit)):
        render(size=(2, limit + 1))


@pytest.mark.parametrize("fov", [1.0, 179.0])
def test_extreme_fields_of_view(offscreen, fov):
    camera = Camera(eye=(4.0, 2.0, 3.0), target=(0.0, 1.05, 0.0), fov=fov)
    size = (64, 48)
    image = offscreen.render(0.0, size, camera, "gold")
    assert not has_clear_pixels(image)
    # At 179 degrees the frame's lower edge looks at the floor right under the eye,
    # nearer than the near plane along the view axis: clipped, so the sky shows.
    near = camera.near
    expected, _ = rt.trace(camera.eye, camera.target, fov, *size, ref.MATERIALS["gold"], near=near)
    labels = rt.seed_labels(camera.eye, camera.target, fov, *size, near=near)
    assert_levels(image, expected, away_from_edges(labels), name=f"fov-{fov:g}")


def test_a_tiny_near_and_a_huge_far_keep_the_depth_order(offscreen):
    camera = Camera(eye=(3.0, 1.5, 3.0), target=(0.0, 1.0, 0.0), near=1e-4, far=1e6)
    size = (96, 72)
    image = offscreen.render(0.0, size, camera, "steel")
    expected, kind = rt.trace(camera.eye, camera.target, 70.0, *size, ref.MATERIALS["steel"])
    assert_levels(
        image,
        expected,
        away_from_edges(rt.seed_labels(camera.eye, camera.target, camera.fov, *size)),
        name="near-and-far",
    )
    assert not has_clear_pixels(image)


@pytest.mark.parametrize("near,far", [(1.0, 1.0), (2.0, 1.0)])
def test_near_not_below_far_is_an_error(near, far):
    with pytest.raises(ValueError, match="greater than near"):
        Camera(near=near, far=far)


@pytest.mark.parametrize("depth_format", ["depth24plus", "depth32float"])
def test_the_skybox_fills_every_background_pixel_at_200_orientations(device, depth_format):
    # z = w gives exactly 1.0 after the divide on lavapipe, so less-equal passes
    # against the cleared 1.0 with both formats; no bias is needed.
    renderer = OffscreenRenderer(device, settings=RenderSettings(depth_format=depth_format))
    rng = np.random.default_rng(200)
    failures = []
    for i in range(200):
        d = rng.normal(size=3)
        eye = rng.uniform([-6, 0.3, -6], [6, 6, 6])
        camera = Camera(eye=tuple(eye), target=tuple(eye + d), fov=rng.uniform(20, 120))
        image = renderer.render(0.0, (48, 32), camera, "chrome")
        if has_clear_pixels(image):
            failures.append(i)
    assert failures == []


# 9. Non-finite or absurd inputs -----------------------------------------------------------

BAD_CALLS = {
    "nan time": dict(time=float("nan")),
    "inf time": dict(time=float("inf")),
    "absurd time": dict(time=1e300),
    "negative time": dict(time=-1.0),
    "negative size": dict(size=(-4, 4)),
    "zero size": dict(size=(0, 0)),
    "nan material": dict(material=(float("nan"), 0, 0, 1)),
    "unknown material": dict(material="brass"),
}


@pytest.mark.parametrize("call", BAD_CALLS.values(), ids=BAD_CALLS.keys())
def test_bad_library_calls_raise_value_error(device, call):
    with pytest.raises(ValueError):
        render(**call)


def test_a_fractional_size_is_the_wrong_type(device):
    with pytest.raises(TypeError, match="size must be a whole number"):
        render(size=(10.5, 4))


BAD_CAMERAS = {
    "nan eye": dict(eye=(float("nan"), 1, 1)),
    "inf target": dict(target=(0, float("inf"), 0)),
    "absurd eye": dict(eye=(1e300, 0, 0)),
    "zero fov": dict(fov=0.0),
    "negative fov": dict(fov=-30.0),
    "nan fov": dict(fov=float("nan")),
    "zero near": dict(near=0.0),
    "inf far": dict(far=float("inf")),
    "zero up": dict(up=(0.0, 0.0, 0.0)),
}


@pytest.mark.parametrize("settings", BAD_CAMERAS.values(), ids=BAD_CAMERAS.keys())
def test_bad_cameras_raise_value_error(settings):
    with pytest.raises(ValueError):
        Camera(**settings)


finite = st.floats(-50, 50, allow_nan=False)


@settings(
    max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(
    eye=st.tuples(finite, st.floats(-5, 20), finite),
    target=st.tuples(finite, finite, finite),
    fov=st.floats(1.0, 179.0),
    time=st.floats(0.0, 1e8),
)
def test_any_legal_camera_gives_a_finite_image_without_holes(offscreen, eye, target, fov, time):
    assume(np.linalg.norm(np.subtract(target, eye)) >= 1e-9)  # the one illegal case here
    camera = Camera(eye=eye, target=target, fov=fov)
    image = offscreen.render(time, (40, 30), camera)
    assert not has_clear_pixels(image)


@given(
    values=st.lists(
        st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.just(1e300)),
        min_size=3,
        max_size=3,
    )
)
@settings(max_examples=200, deadline=None)
def test_any_camera_either_validates_or_raises_value_error(values):
    for field in ("eye", "target", "up"):
        try:
            camera = Camera(**{field: tuple(values)})
        except ValueError:
            continue
        assert np.all(np.isfinite(camera.view()))
        assert np.all(np.isfinite(camera.projection(4 / 3)))
