"""Vertex and index data of the skybox cube, the UV sphere and the floor quad."""

from __future__ import annotations

import math

import numpy as np

from .choices import SPHERE_BANDS, SPHERE_SEGMENTS

SPHERE_CENTER = (0.0, 1.05, 0.0)
SPHERE_RADIUS = 1.0
FLOOR_HALF_SIZE = 9.0


def skybox_cube() -> tuple[np.ndarray, np.ndarray]:
    """The 8 corners of [-1, 1]^3 (float32, (8, 3)) and 36 uint32 indices."""
    corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], np.float32)
    # Corner index = 4 * (x > 0) + 2 * (y > 0) + (z > 0); two triangles a face.
    quads = [
        (4, 6, 7, 5),  # +X
        (0, 1, 3, 2),  # -X
        (2, 3, 7, 6),  # +Y
        (0, 4, 5, 1),  # -Y
        (1, 5, 7, 3),  # +Z
        (0, 2, 6, 4),  # -Z
    ]
    indices = [i for a, b, c, d in quads for i in (a, b, c, a, c, d)]
    return corners, np.array(indices, np.uint32)


SILHOUETTE_SIDES = 16  # the ray-cast sphere's proxy: 1.3 % more area than the disc


def silhouette_polygon(sides: int = SILHOUETTE_SIDES) -> tuple[np.ndarray, np.ndarray]:
    """The ray-cast sphere's proxy: a regular polygon's corners on the unit circle
    (float32, (sides, 3), z = 0) and its fan of uint32 triangle indices.

    The vertex shader stands it facing the eye around the sphere's silhouette
    (shaders/sphere_raycast.wgsl), so every ray that meets the sphere crosses it once.
    """
    angles = np.arange(sides) * (2.0 * math.pi / sides)
    corners = np.stack([np.cos(angles), np.sin(angles), np.zeros(sides)], axis=1)
    indices = [i for k in range(1, sides - 1) for i in (0, k, k + 1)]
    return corners.astype(np.float32), np.array(indices, np.uint32)


def unit_sphere(
    bands: int = SPHERE_BANDS, segments: int = SPHERE_SEGMENTS
) -> tuple[np.ndarray, np.ndarray]:
    """The UV sphere of radius 1 at the origin: float32 normals (V, 3), uint32 indices.

    On a unit sphere the normals are the positions; each sphere instance places it.
    """
    if bands < 2 or segments < 3:
        raise ValueError("a UV sphere needs at least 2 bands and 3 segments")
    th = np.arange(bands + 1) * (math.pi / bands)
    ph = np.arange(segments + 1) * (2.0 * math.pi / segments)
    th, ph = np.meshgrid(th, ph, indexing="ij")
    normals = np.stack([np.sin(th) * np.cos(ph), np.cos(th), np.sin(th) * np.sin(ph)], axis=-1)

    row = segments + 1
    i, j = np.meshgrid(np.arange(bands), np.arange(segments), indexing="ij")
    a = (i * row + j).ravel()
    b = a + row
    quads = np.stack([a, b, a + 1, a + 1, b, b + 1], axis=1)
    return normals.reshape(-1, 3).astype(np.float32), quads.astype(np.uint32).ravel()


def floor_quad() -> tuple[np.ndarray, np.ndarray]:
    """The unit square's corners (x, z) in [-1, 1]^2; the shader scales by the half size."""
    corners = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]], np.float32)
    return corners, np.array([0, 3, 2, 0, 2, 1], np.uint32)


# The floor's border ring, in units of its half size: the edge pass draws only it.
BORDER_INNER, BORDER_OUTER = 0.75, 1.5


def floor_border(inner: float = BORDER_INNER, outer: float = BORDER_OUTER):
    """The ring between the squares of half sizes ``inner`` and ``outer`` (units of the
    floor's half size): 8 corners (x, z) and 8 triangles, wound as the floor's quad."""
    square = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]], np.float32)
    corners = np.concatenate([square * inner, square * outer]).astype(np.float32)
    indices = []
    for k in range(4):  # one trapezoid a side: inner k, k + 1 and outer k + 1, k
        a, b = k, (k + 1) % 4
        indices += [a, a + 4, b + 4, a, b + 4, b]
    return corners, np.array(indices, np.uint32)


def sun_triangle() -> tuple[np.ndarray, np.ndarray]:
    """The equilateral triangle around the unit circle (its corners 2 from the centre, at
    90, 210 and 330 degrees, z = 0; float32 (3, 3)) and its 3 uint32 indices: the sun
    pass scales it around the sun's disc."""
    half = math.sqrt(3.0)
    corners = np.array([[0.0, 2.0, 0.0], [-half, -1.0, 0.0], [half, -1.0, 0.0]], np.float32)
    return corners, np.array([0, 1, 2], np.uint32)


def mesh_data(name: str, plan) -> tuple:
    """(vertices, indices) of a mesh a render plan's draws name: "skybox", "floor",
    "floor border", "sun", or "sphere" (the plan's sphere_shape: the ray-cast sphere's proxy
    polygon, or a UV sphere of that tessellation)."""
    if name == "sphere":
        shape = plan.sphere_shape
        return silhouette_polygon() if shape[0] == "silhouette" else unit_sphere(*shape[1:])
    meshes = {"skybox": skybox_cube, "floor": floor_quad, "floor border": floor_border}
    return (meshes | {"sun": sun_triangle})[name]()
