"""The sun's disc and its light on the metals (shaders/sun.wgsl) evaluated on the GPU,
to hold against integrals over the disc in numpy."""

from __future__ import annotations

import numpy as np

from .direction_pass import map_directions

_SHADERS = ("srgb", "common", "sun", "checks/sun_light")


def _constants(radius, sun, light, view=(0.0, 0.0, 1.0), f0=(1.0, 1.0, 1.0)) -> dict:
    constants = {"sun_angular_radius": float(radius)}
    for prefix, names, values in (
        ("sun_", "xyz", sun),
        ("light_", "rgb", light),
        ("view_", "xyz", view),
        ("f0_", "rgb", f0),
    ):
        constants |= {prefix + n: float(v) for n, v in zip(names, values)}
    return constants


def disc_radiance(device, directions, sides, *, radius, sun, light) -> np.ndarray:
    """WGSL ``sun_disc_radiance``: the disc's mean radiance over square pixels of angular
    side ``sides`` seeing ``directions``, for a sun of irradiance ``light`` (rgb)."""
    inputs = np.concatenate(
        [np.asarray(directions, np.float32), np.asarray(sides, np.float32)[..., None]], -1
    )
    out = map_directions(
        device,
        "sun disc",
        _SHADERS,
        "cs_sun_disc",
        [],
        inputs,
        first_binding=1,
        constants=_constants(radius, sun, light),
    )
    return out[..., :3].copy()


def specular(device, normals, roughness, *, radius, sun, light, view, f0) -> np.ndarray:
    """WGSL ``sun_specular``: the light a metal (``f0``, ``roughness``) of normal ``n``
    reflects from the disc towards ``view``."""
    rough = np.broadcast_to(np.asarray(roughness, np.float32), np.shape(normals)[:-1])
    inputs = np.concatenate([np.asarray(normals, np.float32), rough[..., None]], -1)
    out = map_directions(
        device,
        "sun specular",
        _SHADERS,
        "cs_sun_specular",
        [],
        inputs,
        first_binding=1,
        constants=_constants(radius, sun, light, view, f0),
    )
    return out[..., :3].copy()


def circles_overlap(device, a, b, c) -> np.ndarray:
    """WGSL ``circles_overlap``: the area circles of radii ``a`` and ``b``, centres ``c``
    apart, share."""
    inputs = np.stack(np.broadcast_arrays(a, b, c), -1).astype(np.float32)
    out = map_directions(
        device,
        "circles overlap",
        _SHADERS,
        "cs_circles_overlap",
        [],
        inputs,
        first_binding=1,
        constants=_constants(0.01, (0, 0, 1), (1, 1, 1)),
    )
    return out[..., 0].copy()
