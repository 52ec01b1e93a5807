"""The CPU side of skies: the procedural formula and its numpy bake, image and HDR
files read from disk, cube faces and directions, colour, texel formats, the baked-cube cache.

Layer rule: modules here may import ``runtime``; never a folder above.
"""
