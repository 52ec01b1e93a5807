"""The executor: the plan's passes and draws, run by one small loop.

Every decision was made by the plan (plan/passes/): each pass's pipeline state, what it
draws (mesh, instances, environment, where), the spheres' order. This loop only binds
and draws what the plan lists; the page runs the same loop over the same data
(web/page/renderer.js, ``drawPasses``). A new pass is added in the plan and its WGSL.
"""

from __future__ import annotations

from ..plan.uniforms import TONE_MAP_FRAME_BYTES
from .frame_bindings import FrameBindings


def drawn(draw, bindings: FrameBindings) -> bool:
    """Whether ``draw`` belongs in the drawing these bindings make: the frame, or the
    faces of one sphere's probe (which leave that sphere out)."""
    inside = bindings.inside_probe
    if draw.where == "outside probes":
        return inside is None
    if draw.where == "inside probes":
        return inside is not None and draw.first != inside
    return draw.where == "everywhere"


def draw_scene(render_pass, resources, passes, bindings: FrameBindings) -> None:
    """Record ``passes`` (PassPlans) into an open render pass or render bundle."""
    render_pass.set_bind_group(0, bindings.frame)
    bound = None
    for planned in passes:
        for draw in planned.draws:
            if not drawn(draw, bindings):
                continue
            render_pass.set_pipeline(resources.pipeline(planned, bindings.sphere_cull))
            if draw.environment is not None and draw.environment != bound:
                render_pass.set_bind_group(1, _environment(draw.environment, bindings))
                bound = draw.environment
            if draw.mesh == "sphere":
                render_pass.set_vertex_buffer(1, resources.instance_buffer)
            resources.meshes[draw.mesh].draw(render_pass, draw.count, draw.first)


def _environment(name: str, bindings: FrameBindings):
    if name == "sky":
        return bindings.environment
    return bindings.probes[int(name.split()[1])].bind_group  # "probe K"


class OutputPass:
    """An output pass, drawn into ``target_format`` from the texture before it (binding
    0): the tone map (the scene's float colour exposed, tone mapped and encoded,
    shaders/tonemap.wgsl; under ``auto_exposure`` it reads the sky's irradiance buffer
    too, binding 1), or an -srgb target's (shaders/srgb_target.wgsl), with the constants
    its plan gives. Binding 2 holds the frame's key, which the dither hashes."""

    def __init__(self, resources, planned, target_format: str):
        import wgpu

        from .wgsl import shader_source

        device = resources.device
        self.name = planned.name
        module = device.create_shader_module(
            label=f"{planned.name} shader", code=shader_source(*planned.shader)
        )
        entries = [
            {
                "binding": 0,
                "visibility": wgpu.ShaderStage.FRAGMENT,
                "texture": {"sample_type": "unfilterable-float"},
            }
        ]
        state = planned.state
        constants = dict(state.constants)
        if target_format == "rgba16float":  # a float target rounds nothing
            constants.pop("dither", None)
            constants.pop("downsample", None)
        # exposure = "auto": the sky's irradiance, which the exposure is set from.
        self.irradiance = resources.irradiance_buffer if state.constant("auto_exposure") else None
        if self.irradiance is not None:
            entries.append(
                {
                    "binding": 1,
                    "visibility": wgpu.ShaderStage.FRAGMENT,
                    "buffer": {"type": "read-only-storage"},
                }
            )
        # The frame's key, which the dither's noise hashes (plan/uniforms.py).
        entries.append(
            {"binding": 2, "visibility": wgpu.ShaderStage.FRAGMENT, "buffer": {"type": "uniform"}}
        )
        self.frame_buffer = device.create_buffer(
            label=f"{planned.name} frame uniform buffer",
            size=TONE_MAP_FRAME_BYTES,
            usage=wgpu.BufferUsage.UNIFORM | wgpu.BufferUsage.COPY_DST,
        )
        self._frame = None
        self.layout = device.create_bind_group_layout(
            label=f"{planned.name} bind group layout", entries=entries
        )
        self.pipeline = device.create_render_pipeline(
            label=planned.pipeline,
            layout=device.create_pipeline_layout(bind_group_layouts=[self.layout]),
            vertex={"module": module, "entry_point": state.vertex, "buffers": []},
            primitive={"topology": "triangle-list"},
            fragment={
                "module": module,
                "entry_point": state.fragment,
                "constants": constants,
                "targets": [{"format": target_format}],
            },
        )
        resources.stats.pipelines_created += 1
        self.device, self.bind_group = device, None

    def bind(self, scene_view) -> None:
        """Read the scene's float colour from ``scene_view`` (after each resize)."""
        entries = [{"binding": 0, "resource": scene_view}]
        if self.irradiance is not None:
            entries.append({"binding": 1, "resource": {"buffer": self.irradiance}})
        entries.append({"binding": 2, "resource": {"buffer": self.frame_buffer}})
        self.bind_group = self.device.create_bind_group(
            label=f"{self.name} bind group", layout=self.layout, entries=entries
        )

    def write_frame(self, data: bytes) -> bool:
        """Write the frame's uniform (tone_map_bytes) when it changed; True if written."""
        if data == self._frame:
            return False
        self.device.queue.write_buffer(self.frame_buffer, 0, data)
        self._frame = data
        return True

    def draw(self, render_pass) -> None:
        """The full-screen triangle, into the target."""
        render_pass.set_pipeline(self.pipeline)
        render_pass.set_bind_group(0, self.bind_group)
        render_pass.draw(3)
