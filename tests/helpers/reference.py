"""Independent scalar transcriptions of docs/formulas.md, for the tests to compare with.

Written per direction in plain Python (math, not numpy), so they share no code with
the package: a mistake in the vectorised implementation cannot hide here.
"""

from __future__ import annotations

import math

HORIZON = (0.88, 0.62, 0.45)
ZENITH = (0.18, 0.32, 0.70)
GROUND = (0.10, 0.07, 0.05)
_SUN_RAW = (0.45, 0.55, 0.85)
SUN = tuple(c / math.sqrt(sum(x * x for x in _SUN_RAW)) for c in _SUN_RAW)

MATERIALS = {
    "chrome": (0.95, 0.96, 0.98, 1.00),
    "gold": (1.00, 0.78, 0.34, 0.95),
    "copper": (0.95, 0.55, 0.38, 0.92),
    "steel": (0.70, 0.72, 0.76, 0.78),
}
CYCLE = ("chrome", "gold", "copper", "steel")


def clamp(x, lo, hi):
    return max(lo, min(hi, x))


def mix(a, b, w):
    return tuple(x + (y - x) * w for x, y in zip(a, b))


def dot(a, b):
    return sum(x * y for x, y in zip(a, b))


def normalize(v):
    n = math.sqrt(dot(v, v))
    return tuple(x / n for x in v)


def sub(a, b):
    return tuple(x - y for x, y in zip(a, b))


def reflect(i, n):
    k = 2.0 * dot(n, i)
    return tuple(x - k * y for x, y in zip(i, n))


def sky(d, sun=SUN):
    """docs/formulas.md, section 1, steps 1 to 7."""
    a = clamp(d[1], -1.0, 1.0)
    e = clamp(0.5 * a + 0.5, 0.0, 1.0)
    col = mix(HORIZON, ZENITH, e)
    if a < 0:
        col = mix(col, GROUND, clamp(-1.6 * a, 0.0, 1.0))
    s = clamp(dot(d, sun), 0.0, 1.0)
    col = tuple(c + g * 0.9 * s**32 for c, g in zip(col, (1.0, 0.85, 0.65)))
    if s > 0.998:
        col = (1.0, 0.95, 0.85)
    return tuple(clamp(c, 0.0, 1.0) for c in col)


def face_direction(face, x, y, n):
    """docs/formulas.md, section 2: texel (x, y) of a face of size n, normalised."""
    s = (x + 0.5) / n * 2 - 1
    t = (y + 0.5) / n * 2 - 1
    v = [(1, -t, -s), (-1, -t, s), (s, 1, t), (s, -1, -t), (s, -t, 1), (-s, -t, -1)][face]
    return normalize(v)


def material(t):
    """The four-metal cycle at time t."""
    u = t / 3.0
    i = math.floor(u) % 4
    k = (i + 1) % 4
    f = u - math.floor(u)
    return mix(MATERIALS[CYCLE[i]], MATERIALS[CYCLE[k]], f)


def sphere_colour(n, v, env, mat):
    """Mirror metal with Schlick's Fresnel."""
    c = max(dot(n, v), 0.0)
    f0 = tuple(m * mat[3] for m in mat[:3])
    return tuple(e * (f + (1 - f) * (1 - c) ** 5) for e, f in zip(env, f0))


def floor_colour(p, v, env):
    """Polished checker at world point p."""
    gx = math.floor(0.5 * p[0] + 100)
    gz = math.floor(0.5 * p[2] + 100)
    checker = 0.85 if (gx + gz) % 2 == 0 else 0.28
    base = tuple(checker * c for c in (0.72, 0.74, 0.80))
    w = 0.4 * (1 - max(v[1], 0.0)) ** 4
    return mix(base, env, w)
