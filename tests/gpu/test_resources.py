"""A frame creates no lasting GPU object: it writes uniforms and encodes passes."""

import gc

import wgpu

from wgpu_skybox import Camera


def live_counts():
    gc.collect()
    counts = wgpu.diagnostics.object_counts.get_dict()
    return {name: info["count"] for name, info in counts.items()}


def test_object_counts_stay_flat_over_100_frames(offscreen):
    offscreen.render(0.0, (64, 48))  # the first frame creates the target and depth
    before = live_counts()
    for frame in range(100):
        offscreen.render(frame / 60, (64, 48))
    after = live_counts()
    assert after == before


def test_depth_texture_is_recreated_on_resize_only(offscreen):
    scene = offscreen.scene_renderer
    camera = Camera()
    offscreen.render(0.0, (64, 48), camera)
    depth = scene.depth_view
    offscreen.render(1.0, (64, 48), camera)
    assert scene.depth_view is depth
    offscreen.render(1.0, (65, 48), camera)
    assert scene.depth_view is not depth


def test_probe_re_renders_create_nothing_either(device):
    from wgpu_skybox import OffscreenRenderer, Scene, Sphere

    scene = Scene(
        spheres=(
            Sphere(material="chrome", reflects="scene", probe_size=32),
            Sphere(center=(2.0, 0.5, 0.0), radius=0.5, material="cycle"),
        )
    )
    renderer = OffscreenRenderer(device, scene=scene)
    renderer.render(0.0, (48, 32))
    before = live_counts()
    for frame in range(100):
        renderer.render(frame / 60, (48, 32))
    assert live_counts() == before
    # Frame 0 repeats t = 0, so nothing it sees changed; every later frame it did.
    assert renderer.stats.probe_renders == 100


def test_writing_a_site_and_making_a_plan_import_no_wgpu():
    """web/site.py and the plan are data: a static site is written without a GPU library."""
    import subprocess
    import sys

    code = (
        "import sys, wgpu_skybox.web.site, wgpu_skybox.plan.make\n"
        "wgpu_skybox.plan.make.make_plan(); wgpu_skybox.web.site.site_data()\n"
        "print(sorted(m for m in sys.modules if m == 'wgpu' or m.startswith('wgpu.')))"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "[]"
