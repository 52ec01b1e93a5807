"""What one drawing of the scene binds, and drawing a list of passes with it.

The frame's own pass and each probe face use the same passes with other bindings.
"""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass
class FrameBindings:
    """What one drawing of the scene binds: its camera, its environment, its probes."""

    frame: object  # the group-0 bind group (camera and scene uniforms)
    environment: object | None  # the group-1 bind group of the sky's cube, if any
    probes: list = field(default_factory=list)
    inside_probe: int | None = None  # the sphere instance whose cube is being rendered


def draw_passes(render_pass, passes, bindings: FrameBindings) -> None:
    """Draw ``passes`` in order into an open render pass."""
    render_pass.set_bind_group(0, bindings.frame)
    if bindings.environment is not None:
        render_pass.set_bind_group(1, bindings.environment)
    for scene_pass in passes:
        scene_pass.draw(render_pass, bindings)
