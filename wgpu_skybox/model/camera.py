"""Camera maths in float64: look-at, a [0, 1]-depth perspective and the seed's orbit.

Matrices are row-major numpy arrays acting on column vectors (``clip = P @ V @ p``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..runtime.arguments import Vector3, check_number, check_vector

WORLD_UP = np.array([0.0, 1.0, 0.0])
ORBIT_TARGET = (0.0, 0.9, 0.0)
ORBIT_RADIUS = 4.5
ORBIT_HEIGHT = 2.2
ORBIT_BOB = 0.6
ORBIT_SPEED = 0.4  # radians per second
DEFAULT_FOV = 70.0
DEFAULT_NEAR = 0.1
DEFAULT_FAR = 50.0
MAX_COORDINATE = 1e6
# Closer than this the view direction is lost in rounding (or underflows).
MIN_VIEW_DISTANCE = 1e-9


def look_at(eye: Vector3, target: Vector3, up: Vector3 = WORLD_UP) -> np.ndarray:
    """Right-handed view matrix looking from ``eye`` towards ``target``.

    Straight along ``up`` (or against it) the usual cross product vanishes; the roll
    is then found as three.js's ``lookAt`` finds it (from the view nudged by 1e-4),
    so it is the one a three.js user sees, and the basis stays finite. No fixed rule
    can be continuous on every direction (the hairy ball theorem), so a camera that
    moves through the poles should carry its own up from frame to frame: see
    ``Camera.moved_to``.
    """
    eye = check_vector(eye, "eye", limit=MAX_COORDINATE)
    target = check_vector(target, "target", limit=MAX_COORDINATE)
    up = check_vector(up, "up")
    if not 1e-12 < math.hypot(*up) < 1e150:
        raise ValueError("up must be a non-zero vector")
    return _view_matrix(eye, target, up)


def _cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _unit(v):
    length = math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
    if length == 0.0:
        return (0.0, 0.0, 0.0), 0.0  # the callers refuse a zero length
    return (v[0] / length, v[1] / length, v[2] / length), length


def _view_matrix(eye, target, up) -> np.ndarray:
    """look_at on checked 3-tuples, in plain float64 arithmetic (a frame calls it twice)."""
    forward, length = _unit((target[0] - eye[0], target[1] - eye[1], target[2] - eye[2]))
    if not length >= MIN_VIEW_DISTANCE:
        raise ValueError("the eye and the target must be different points")
    unit_up = _unit(up)[0]
    right = _cross(forward, unit_up)
    if math.sqrt(right[0] ** 2 + right[1] ** 2 + right[2] ** 2) < 1e-9:
        # Straight along up: three.js's Matrix4.lookAt nudges the view by 1e-4 along z
        # (along x when up is z) to find its right vector; the same nudge gives the
        # same roll here (tests/skies/test_sky_images.py holds the two side by side), while
        # the view itself stays exactly where it was asked to look.
        nudge = (1e-4, 0.0, 0.0) if abs(unit_up[2]) == 1.0 else (0.0, 0.0, 1e-4)
        back = _unit(tuple(-f + n for f, n in zip(forward, nudge)))[0]
        right = _cross((-back[0], -back[1], -back[2]), unit_up)
        along = sum(r * f for r, f in zip(right, forward))
        right = tuple(r - along * f for r, f in zip(right, forward))  # square to the view
        if math.sqrt(right[0] ** 2 + right[1] ** 2 + right[2] ** 2) < 1e-12:
            magnitudes = [abs(c) for c in forward]
            axis = magnitudes.index(min(magnitudes))  # the world axis least aligned
            right = _cross(forward, tuple(float(k == axis) for k in range(3)))
    right = _unit(right)[0]
    true_up = _cross(right, forward)
    back = (-forward[0], -forward[1], -forward[2])

    def dot(a):
        return a[0] * eye[0] + a[1] * eye[1] + a[2] * eye[2]

    return np.array(
        [
            [*right, -dot(right)],
            [*true_up, -dot(true_up)],
            [*back, -dot(back)],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


def perspective(fov_degrees: float, aspect: float, near: float, far: float) -> np.ndarray:
    """Right-handed perspective projection mapping view depth near..far to 0..1."""
    fov_degrees = check_number(fov_degrees, "fov_degrees", 0.01, 179.99)
    aspect = check_number(aspect, "aspect", 1e-9, 1e9)
    near = check_number(near, "near", 1e-6, 1e6)
    far = check_number(far, "far", near, 1e9)
    if not far > near:
        raise ValueError(f"far ({far}) must be greater than near ({near})")
    f = 1.0 / math.tan(math.radians(fov_degrees) / 2.0)
    proj = np.zeros((4, 4))
    proj[0, 0] = f / aspect
    proj[1, 1] = f
    proj[2, 2] = far / (near - far)
    proj[2, 3] = near * far / (near - far)
    proj[3, 2] = -1.0
    return proj


def orbit_eye(
    time: float,
    radius: float = ORBIT_RADIUS,
    height: float = ORBIT_HEIGHT,
    bob: float = ORBIT_BOB,
    speed: float = ORBIT_SPEED,
) -> np.ndarray:
    """The scripted orbit (the seed's by default): eye position at ``time`` seconds."""
    # Reduce the angle modulo 2 pi in float64 so very long run times keep their
    # precision before anything reaches the GPU in float32.
    a = math.fmod(speed * float(time), 2.0 * math.pi)
    return np.array([radius * math.cos(a), height + bob * math.sin(2.0 * a), radius * math.sin(a)])


@dataclass(frozen=True)
class Camera:
    """A pinhole camera: position, look-at target and projection settings."""

    eye: tuple = (ORBIT_RADIUS, ORBIT_HEIGHT, 0.0)
    target: tuple = ORBIT_TARGET
    fov: float = DEFAULT_FOV
    near: float = DEFAULT_NEAR
    far: float = DEFAULT_FAR
    up: tuple = field(default=(0.0, 1.0, 0.0))

    def __post_init__(self):
        object.__setattr__(self, "eye", check_vector(self.eye, "eye", limit=MAX_COORDINATE))
        object.__setattr__(
            self, "target", check_vector(self.target, "target", limit=MAX_COORDINATE)
        )
        if not math.dist(self.eye, self.target) >= MIN_VIEW_DISTANCE:
            raise ValueError(
                f"the eye and the target must be different points, at least "
                f"{MIN_VIEW_DISTANCE:g} apart"
            )
        object.__setattr__(self, "up", check_vector(self.up, "up", limit=MAX_COORDINATE))
        if not math.hypot(*self.up) > 1e-12:
            raise ValueError("the up vector must not be zero")
        object.__setattr__(self, "fov", check_number(self.fov, "fov", 0.01, 179.99))
        object.__setattr__(self, "near", check_number(self.near, "near", 1e-6, 1e6))
        object.__setattr__(self, "far", check_number(self.far, "far", None, 1e9))
        if not self.far > self.near:
            raise ValueError(f"far ({self.far}) must be greater than near ({self.near})")

    @classmethod
    def orbit(cls, time: float, **settings) -> Camera:
        """The seed's orbiting camera at ``time`` seconds (other fields as given)."""
        settings.setdefault("target", ORBIT_TARGET)
        return cls(eye=tuple(orbit_eye(time)), **settings)

    def moved_to(self, eye, target=None) -> Camera:
        """This camera at a new pose, keeping its current up vector.

        The up vector is carried along (parallel transport), so over a sequence of
        small moves the roll changes as little as the view direction does, even
        straight through the zenith or the nadir where a fixed world up flips.
        """
        target = self.target if target is None else target
        true_up = self.view()[1, :3]
        return Camera(
            eye=eye,
            target=target,
            fov=self.fov,
            near=self.near,
            far=self.far,
            up=tuple(true_up),
        )

    def view(self) -> np.ndarray:
        """The world-to-view matrix."""
        return _view_matrix(self.eye, self.target, self.up)  # checked when made

    def sky_view(self) -> np.ndarray:
        """The rotation-only view: the same look-at from the origin."""
        direction, _ = _unit(tuple(t - e for t, e in zip(self.target, self.eye)))
        return _view_matrix((0.0, 0.0, 0.0), direction, self.up)

    def projection(self, aspect: float) -> np.ndarray:
        """The projection matrix for a frame of the given width / height."""
        return perspective(self.fov, aspect, self.near, self.far)
