"""The cube map's texel formats and how a baked texel is made.

Numpy dtype names (np.dtype takes them): this module imports no numpy, so the settings
read it at start-up.
"""

TEXEL_DTYPES = {"rgba8unorm": "uint8", "rgba16float": "float16", "rgba32float": "float32"}
TEXEL_BYTES = {"rgba8unorm": 4, "rgba16float": 8, "rgba32float": 16}
TEXEL_FORMATS = tuple(TEXEL_DTYPES)
# 8-bit display values, decoded to linear light when sampled; storage cannot write it
# (a compute pass writes rgba8unorm, copied into it).
SRGB_FORMAT = "rgba8unorm-srgb"
QUANTIZE_MODES = ("truncate", "round")  # how a float becomes an 8-bit texel
SUN_EDGE_MODES = ("step", "coverage")  # coverage: the disc's share of each texel/pixel


def mip_size(size: int, level: int) -> int:
    """The face size of mip ``level`` of a cube whose faces are ``size`` texels."""
    return max(1, size >> level)


def cube_texels(size: int, levels: int = 1) -> int:
    """The texels of one face of a cube of face ``size`` with ``levels`` mips."""
    return sum(mip_size(size, level) ** 2 for level in range(levels))
