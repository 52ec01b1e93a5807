"""The names a scene and the command line choose among, and the defaults the options
show, with nothing heavy imported: building the parser and printing --help need only
these (and no numpy)."""

from __future__ import annotations

# three.js's tone mappings, by its names and with its curves (docs/formulas.md, section 10).
TONE_MAPS = ("aces", "reinhard", "agx", "neutral", "linear", "none")
# How colours reach the 8-bit frame (docs/formulas.md, section 8): "seed" writes the
# formula's values as they are; "srgb" lights in linear light and encodes on output.
OUTPUT_COLORS = ("seed", "srgb")
# How an image sky's one file is laid out, when its aspect alone does not say.
IMAGE_LAYOUTS = ("cross", "panorama", "faces")
# What makes the sky when no images are given: the seed's formula, or the physical one.
SKY_MODELS = ("procedural", "atmosphere")
DEFAULT_FACE_SIZE = 256  # the procedural sky's cube face, the seed's
# The metals, in the order the seed's cycle shows them, and what --material offers.
CYCLE_ORDER = ("chrome", "gold", "copper", "steel")
MATERIAL_CHOICES = (*CYCLE_ORDER, "cycle")
# Exposure, for the frame, the window, the page and an 8-bit export alike: finite and
# within these. The frame's tone map takes a half-float colour (at most 65504): times
# 1e6 that is 6.6e10, and the operators' squares of it (4.3e21) stay within float32; an
# export maps in float64, where any float32 texel (at most 3.4e38) times 1e6 stays finite.
MIN_EXPOSURE = 1e-6
MAX_EXPOSURE = 1e6
# What export-sky writes: the layouts and the file formats.
EXPORT_LAYOUTS = ("faces", "cross", "equirect")
IMAGE_FORMATS = ("png", "exr", "hdr")
# The seed's UV-sphere mesh: latitude bands x longitude segments.
SPHERE_BANDS = 48  # latitude
SPHERE_SEGMENTS = 64  # longitude
