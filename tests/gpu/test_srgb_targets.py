"""Any format a canvas prefers shows the snapshot's picture, byte for byte.

An -srgb target encodes what a fragment hands it (linear light to sRGB, rounded to 8
bits); a plain one stores the value as it is. The frame's values are already encoded
(the seed writes its formula's display values; linear light is encoded by the output
pass), so handed to an -srgb target as they are they are encoded twice: washed out (the
seed's frame at 640x480 would hold 173.7 levels in the mean where the snapshot holds
113.3, up to 73 apart: the snapshot's bytes put through linear_to_srgb). The plan gives an
-srgb target an output pass that rounds each value to the level a plain target stores
and hands over that level's light, srgb_to_linear(level / 255), which the target
encodes back to the same level (the first test, for each of the 256).
"""

from __future__ import annotations

import numpy as np
import pytest
import wgpu

from wgpu_skybox import SceneRenderer, render
from wgpu_skybox.gpu.offscreen import Readback
from wgpu_skybox.gpu.wgsl import shader_source
from wgpu_skybox.model.scene import SEED_SCENE
from wgpu_skybox.model.scene_file import load_scene
from wgpu_skybox.model.settings import SEED_SETTINGS
from wgpu_skybox.plan.make import make_plan

from helpers import REPO

SIZE = (160, 120)
SRGB_FORMATS = ("rgba8unorm-srgb", "bgra8unorm-srgb")

_LEVELS = """
@fragment
fn fs(@builtin(position) position: vec4f) -> @location(0) vec4f {
    return vec4f(srgb_to_linear(vec3f(floor(position.x) / 255.0)), 1.0);
}
"""


def _target(device, fmt: str, size=SIZE):
    return device.create_texture(
        size=(*size, 1),
        format=fmt,
        usage=wgpu.TextureUsage.RENDER_ATTACHMENT | wgpu.TextureUsage.COPY_SRC,
    )


def _read(device, encoder, texture) -> np.ndarray:
    """Submit ``encoder`` with the copy of ``texture``; its bytes in RGBA order."""
    readback = Readback(device, *texture.size[:2])
    readback.encode_copy(encoder, texture)
    device.queue.submit([encoder.finish()])
    image = readback.read()
    return image[..., [2, 1, 0, 3]] if str(texture.format).startswith("bgra") else image


def _frame(device, renderer, fmt: str, time: float = 1.0) -> np.ndarray:
    texture = _target(device, fmt)
    renderer.resize(*SIZE)
    renderer.update(renderer.plan.camera.at(time), time)
    encoder = device.create_command_encoder()
    renderer.encode(encoder, texture.create_view())
    return _read(device, encoder, texture)


@pytest.mark.parametrize("fmt", SRGB_FORMATS)
def test_each_level_s_light_is_stored_as_that_level(device, fmt):
    """The pass's premise: srgb.wgsl's srgb_to_linear(k / 255), written to an -srgb
    target, is stored as k, for every k from 0 to 255."""
    module = device.create_shader_module(code=shader_source("srgb", "fullscreen") + _LEVELS)
    pipeline = device.create_render_pipeline(
        layout="auto",
        vertex={"module": module, "entry_point": "vs_fullscreen"},
        primitive={"topology": "triangle-list"},
        fragment={"module": module, "entry_point": "fs", "targets": [{"format": fmt}]},
    )
    texture = _target(device, fmt, (256, 1))
    encoder = device.create_command_encoder()
    draw = encoder.begin_render_pass(
        color_attachments=[{"view": texture.create_view(), "load_op": "clear", "store_op": "store"}]
    )
    draw.set_pipeline(pipeline)
    draw.draw(3)
    draw.end()
    stored = _read(device, encoder, texture)[0, :, :3]
    assert np.array_equal(stored, np.repeat(np.arange(256, dtype=np.uint8)[:, None], 3, 1))


SCENES = {
    # The seed's own frame (no output pass on a plain target), at its preset and at fine.
    "seed": (SEED_SCENE, SEED_SETTINGS),
    "seed-fine": (SEED_SCENE, None),
    # An HDR panorama: tone mapped, encoded and dithered; the physical sky (drawn sun).
    "sunset": (load_scene(REPO / "docs" / "scenes" / "sunset.toml"), None),
    "sunrise": (load_scene(REPO / "docs" / "scenes" / "sunrise.toml"), None),
}


@pytest.mark.parametrize("name", SCENES)
@pytest.mark.parametrize("fmt", SRGB_FORMATS)
def test_an_srgb_canvas_holds_the_snapshot_s_bytes(device, name, fmt):
    """Drawn into an -srgb format, the frame's bytes are those of the plain format and of
    ``render`` (the snapshot's path), each pixel; handed over as they were (no pass), they
    were encoded twice."""
    scene, settings = SCENES[name]
    srgb = SceneRenderer(device, fmt, scene, settings)
    assert srgb.plan.srgb_target and srgb.plan.output_pass is not None
    frame = _frame(device, srgb, fmt)
    plain = _frame(device, SceneRenderer(device, "rgba8unorm", scene, settings), "rgba8unorm")
    assert np.array_equal(frame, plain)
    snapshot = np.asarray(render(scene=scene, settings=settings, time=1.0, size=SIZE))
    assert np.array_equal(frame, snapshot)


def test_a_plain_target_s_plan_is_refused_for_an_srgb_target(device):
    """A plan says which kind of target it draws for; given the other kind, the renderer
    says how to make the right one, before anything is built."""
    plan = make_plan(SEED_SCENE, SEED_SETTINGS)
    assert not plan.srgb_target and plan.output_pass is None  # the seed's: straight in
    with pytest.raises(ValueError, match=r"srgb_target=True"):
        SceneRenderer(device, "bgra8unorm-srgb", SEED_SCENE, SEED_SETTINGS, plan=plan)
    srgb_plan = make_plan(SEED_SCENE, SEED_SETTINGS, srgb_target=True)
    assert "target: an -srgb format" in srgb_plan.describe()
    with pytest.raises(ValueError, match=r"srgb_target=False"):
        SceneRenderer(device, "rgba8unorm", SEED_SCENE, SEED_SETTINGS, plan=srgb_plan)
