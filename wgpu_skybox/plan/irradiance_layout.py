"""The sky irradiance's buffers as the plan counts them and the GPU side allocates them
(shaders/irradiance.wgsl): nine harmonics, then the sun's direction and light."""

from __future__ import annotations

HARMONICS = 9  # bands 0, 1 and 2
PARTIAL_BYTES = HARMONICS * 16  # nine vec4f (rgb and a pad)
SUN_LIGHT_BYTES = 2 * 16  # the sun's direction and its light (irradiance.wgsl's SunLight)
IRRADIANCE_BYTES = PARTIAL_BYTES + SUN_LIGHT_BYTES  # the harmonics, then the sun
IRRADIANCE_GROUP = 8  # texels a side a workgroup projects


def partial_sum_bytes(size: int) -> int:
    """The scratch buffer a projection of faces of ``size`` texels uses."""
    groups = -(-size // IRRADIANCE_GROUP)
    return groups * groups * PARTIAL_BYTES
