"""The six face cameras of a sphere's probe, and their frame uniforms (no GPU here: the
desktop's probes and the page's scene.json use the same bytes)."""

from __future__ import annotations

import numpy as np

from ..model.camera import perspective
from ..plan.uniforms import frame_bytes
from ..skies.cube_faces import face_basis


class _FaceCamera:
    """The minimum of Camera that frame uniforms need, for one cube face."""

    def __init__(self, eye, face: int, near: float, far: float):
        forward, right, up = face_basis(face)
        self.eye = tuple(eye)
        rotation = np.eye(4)
        rotation[0, :3], rotation[1, :3], rotation[2, :3] = right, up, -forward
        self._rotation = rotation
        self._view = rotation.copy()
        self._view[:3, 3] = -rotation[:3, :3] @ np.asarray(eye, float)
        self.near, self.far = near, far

    def view(self):
        return self._view

    def sky_view(self):
        return self._rotation

    def projection(self, aspect):
        return perspective(90.0, 1.0, self.near, self.far)


def face_uniforms(constants, probe) -> list[bytes]:
    """The frame uniforms of the six face renders of a probe (plan.ProbePlan), with the
    scene's frame constants (plan.FrameConstants)."""
    return [
        frame_bytes(_FaceCamera(probe.center, f, probe.near, probe.far), 1.0, constants, probe.size)
        for f in range(6)
    ]
