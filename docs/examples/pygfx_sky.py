"""wgpu-skybox's physical sky as a pygfx scene's background and environment map.

Run from the repository's folder: ``python docs/examples/pygfx_sky.py [OUT.png]``
(pygfx is the [peer] extra). It writes pygfx's frame: the sunrise sky behind a rough
gold sphere that reflects it.
"""

import math
import sys

import numpy as np
import pygfx as gfx
from rendercanvas.offscreen import RenderCanvas

import wgpu_skybox as ws
from wgpu_skybox.outputs.png import write_png

WIDTH, HEIGHT = 640, 360

scene = ws.load_scene("docs/scenes/sunrise.toml")
# Exposed as wgpu-skybox's frame exposes it (pygfx has no exposure of its own), the sun's
# disc baked in (pygfx draws no sun apart), sRGB-encoded (pygfx decodes a background's
# and an environment map's texels itself).
cube = ws.sky_cube(scene, 256, exposure="auto", with_sun=True, encoding="srgb")
texture = gfx.Texture(cube, dim=2, size=(256, 256, 6), generate_mipmaps=True)

world = gfx.Scene()
world.add(gfx.Background(None, gfx.BackgroundSkyboxMaterial(map=texture)))
sphere = gfx.Mesh(
    gfx.sphere_geometry(1.0, 64, 32),
    gfx.MeshStandardMaterial(color="#ffc857", metalness=1.0, roughness=0.3, env_map=texture),
)
sphere.local.position = (-1.4, 1.0, 0.0)
world.add(sphere)

canvas = RenderCanvas(size=(WIDTH, HEIGHT), pixel_ratio=1)
renderer = gfx.renderers.WgpuRenderer(canvas)
# pygfx's fov spans the mean of the width and height; a vertical 60 degrees is this.
aspect = WIDTH / HEIGHT
fov = 2 * math.degrees(math.atan(math.tan(math.radians(30)) * (1 + aspect) / 2))
camera = gfx.PerspectiveCamera(fov, aspect)
camera.local.position = (0.0, 1.2, 4.0)
camera.look_at((0.0, 1.3, 0.0))
canvas.request_draw(lambda: renderer.render(world, camera))
frame = np.asarray(canvas.draw())
write_png(sys.argv[1] if len(sys.argv) > 1 else "pygfx-sky.png", frame[..., :3])
