"""GPU pixels on the real device, against values computed from docs/formulas.md."""

import numpy as np
import pytest

from wgpu_skybox import PRESETS, Camera, render
from wgpu_skybox.skies.procedural import SUN_DIRECTION, sky

from helpers import raytrace as rt
from helpers import reference as ref
from helpers.images import assert_levels, away_from_edges, levels

# In `make test-quick` (the representative subset), as well as in `make test`.
pytestmark = pytest.mark.quick


def near_sun_disc_edge(rays, width=0.0006):
    """Rays close to the disc's discontinuity, where filtering may pick either side."""
    return np.abs(rays @ SUN_DIRECTION - 0.998) < width


CAMERAS = [
    Camera(eye=(4.5, 2.2, 0.0), target=(0.0, 0.9, 0.0)),
    Camera(eye=(-3.0, 1.0, 2.0), target=(0.0, 1.5, 0.0)),
    Camera(eye=(2.0, 3.0, -4.0), target=(4.0, 4.0, -9.0)),
    Camera(eye=(0.5, 2.0, 5.0), target=(5.0, 2.6, 10.0)),  # towards the sun
]


@pytest.mark.parametrize("camera", CAMERAS, ids=range(len(CAMERAS)))
def test_background_pixels_are_the_sky_along_the_view_ray(offscreen, camera):
    width, height = 160, 120
    image = offscreen.render(0.0, (width, height), camera, "chrome")
    rays = rt.camera_rays(camera.eye, camera.target, camera.fov, width, height)
    _, closest = rt.hit_sphere(camera.eye, rays)
    t_floor, _ = rt.hit_floor(camera.eye, rays, half=9.3)
    # Keep clear of the silhouette, the floor's edge (9.3 > 9) and the sun disc's rim.
    background = np.isinf(t_floor) & (closest > 1.06) & ~near_sun_disc_edge(rays)
    assert background.sum() > 1000
    diff = levels(image, sky(rays))[background]
    assert diff.max() <= 2.0, f"max {diff.max():.2f} levels"


def test_sphere_centre_pixel_is_env_times_fresnel_head_on(offscreen):
    # An odd size puts the middle pixel's centre exactly on the view axis.
    width, height = 321, 241
    for name in ("chrome", "gold", "copper", "steel"):
        camera = Camera(eye=(0.0, 1.05, 4.0), target=(0.0, 1.05, 0.0))
        image = offscreen.render(0.0, (width, height), camera, name)
        expected = ref.sphere_colour((0, 0, 1), (0, 0, 1), ref.sky((0.0, 0.0, 1.0)), PRESETS[name])
        diff = levels(image[height // 2, width // 2], expected)
        assert diff.max() <= 3.0, (name, image[height // 2, width // 2], expected)


def test_floor_shows_the_checker_at_known_world_points(offscreen):
    camera = Camera(eye=(4.0, 5.0, 6.0), target=(4.0, 0.0, 2.0))
    width, height = 200, 150
    image = offscreen.render(0.0, (width, height), camera, "chrome")
    view_proj = camera.projection(width / height) @ camera.view()
    seen = {0.85: 0, 0.28: 0}
    for cx in range(-3, 4):
        for cz in range(-3, 4):
            point = np.array([2 * cx + 1.0, 0.0, 2 * cz + 1.0])  # cell centres
            clip = view_proj @ np.append(point, 1.0)
            ndc = clip[:3] / clip[3]
            if clip[3] <= 0 or np.any(np.abs(ndc[:2]) > 0.95):
                continue
            x = int((ndc[0] + 1) / 2 * width)
            y = int((1 - ndc[1]) / 2 * height)
            ray = rt.camera_rays(camera.eye, camera.target, camera.fov, width, height)[y, x]
            t, hit = rt.hit_floor(camera.eye, ray[None, :])
            if np.isinf(t[0]) or rt.hit_sphere(camera.eye, ray[None, :])[1][0] < 1.2:
                continue
            hit = hit[0]
            v = tuple(-ray)
            env = ref.sky(ref.reflect(tuple(ray), (0.0, 1.0, 0.0)))
            expected = ref.floor_colour(tuple(hit), v, env)
            assert levels(image[y, x], expected).max() <= 3.0, (point, image[y, x], expected)
            checker = 0.85 if (cx + cz) % 2 == 0 else 0.28
            brightness = image[y, x, :3].mean() / 255
            assert abs(brightness - checker * 0.7533) < 0.12
            seen[checker] += 1
    assert seen[0.85] >= 4 and seen[0.28] >= 4


@pytest.mark.parametrize(
    "target",
    [(0, 10, 0.001), (0, -10, 0.001), (0, 10, 0), (10, 3, 0), (-3, 3, -10), (0.3, 3, 10)],
)
def test_no_pixel_keeps_the_clear_colour(offscreen, target):
    camera = Camera(eye=(0.0, 3.0, 0.0), target=target)
    image = offscreen.render(0.0, (96, 64), camera, "gold")
    assert not np.any(np.all(image[..., :3] == 0, axis=-1))


def test_the_skybox_changes_no_foreground_pixel(offscreen):
    camera = Camera(eye=(3.0, 1.5, 3.0), target=(0.0, 1.0, 0.0))
    with_sky = offscreen.render(2.0, (200, 150), camera)
    offscreen.scene_renderer.draw_skybox = False
    try:
        without_sky = offscreen.render(2.0, (200, 150), camera)
    finally:
        offscreen.scene_renderer.draw_skybox = True
    foreground = np.any(without_sky[..., :3] != 0, axis=-1)
    assert 0.2 < foreground.mean() < 0.9
    assert np.array_equal(with_sky[foreground], without_sky[foreground])
    assert not np.any(np.all(with_sky[~foreground][..., :3] == 0, axis=-1))


def test_full_frame_agrees_with_the_ray_tracer(offscreen):
    camera = Camera.orbit(1.0)
    width, height = 160, 120
    image = offscreen.render(1.0, (width, height), None, "cycle")
    expected, kind = rt.trace(camera.eye, camera.target, 70.0, width, height, ref.material(1.0))
    # Away from silhouettes (aliasing at one sample a pixel) every pixel agrees.
    assert_levels(
        image,
        expected,
        away_from_edges(rt.seed_labels(camera.eye, camera.target, camera.fov, width, height)),
        name="full-frame",
    )


def test_library_render_returns_an_rgba_image(device):
    image = render(time=1.0, size=(64, 48))
    assert image.shape == (48, 64, 4) and image.dtype == np.uint8
    assert np.all(image[..., 3] == 255)
    with pytest.raises(ValueError):
        render(size=(0, 10))
    with pytest.raises(ValueError):
        render(time=float("nan"))


@pytest.mark.parametrize("preferred", [True, False], ids=["preferred-srgb", "plain"])
def test_a_rendercanvas_offscreen_canvas_draws_the_same_frame(device, preferred):
    # The same SceneRenderer drawing into rendercanvas's offscreen canvas (imported
    # directly: rendercanvas.auto would pick glfw) gives the library's bytes exactly, in
    # the format the canvas prefers (an -srgb one) and in the plain one alike.
    from rendercanvas.offscreen import RenderCanvas

    from wgpu_skybox import SceneRenderer

    canvas = RenderCanvas(size=(160, 120), pixel_ratio=1)
    context = canvas.get_context("wgpu")
    fmt = context.get_preferred_format(device.adapter)
    assert fmt.endswith("-srgb")
    fmt = fmt if preferred else fmt.removesuffix("-srgb")
    context.configure(device=device, format=fmt)
    renderer = SceneRenderer(device, fmt)

    def draw():
        texture = context.get_current_texture()
        renderer.resize(*texture.size[:2])
        renderer.update(Camera.orbit(1.0), 1.0)
        renderer.render(texture.create_view())

    canvas.request_draw(draw)
    image = np.asarray(canvas.draw())
    np.testing.assert_array_equal(image, render(time=1.0, size=(160, 120)))


def test_culling_the_spheres_far_sides_changes_only_pixels_on_the_silhouette(device):
    # From outside, a ray that meets the mesh's far side meets its near side first, so
    # culling the far side changes nothing but pixels whose centre lies exactly on a
    # silhouette edge: the fill rule may give those to the far triangle of the edge.
    from wgpu_skybox import OffscreenRenderer

    renderer = OffscreenRenderer(device)
    rng = np.random.default_rng(10)
    changed = 0
    for i in range(40):
        eye = rng.uniform([-6, 0.2, -6], [6, 5, 6])
        if np.linalg.norm(eye - np.array([0.0, 1.05, 0.0])) < 1.01:
            continue
        camera = Camera(eye=tuple(eye), target=tuple(rng.uniform([-1, 0, -1], [1, 2, 1])))
        renderer.scene_renderer.cull_spheres = True
        culled = renderer.render(i * 0.7, (64, 48), camera)
        renderer.scene_renderer.cull_spheres = False
        full = renderer.render(i * 0.7, (64, 48), camera)
        differ = np.any(culled != full, axis=-1)
        labels = rt.seed_labels(camera.eye, camera.target, camera.fov, 64, 48)
        assert not np.any(differ & away_from_edges(labels, grow=0)), str(eye)
        changed += int(differ.sum())
    assert changed <= 10  # of 40 x 3072 pixels
