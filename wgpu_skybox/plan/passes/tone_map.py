"""The output pass: the frame drawn in float colour (an HDR sky, or linear light),
exposed, tone mapped and encoded into the target; and for an -srgb target, which
encodes what it is given, the frame's bytes decoded to the light the target encodes
back to them (the seed's frame too, drawn into a plain 8-bit texture first)."""

from __future__ import annotations

from ...model.scene import AUTO_EXPOSURE, TONE_MAPS
from ..pipeline_state import PipelineSpec
from ..types import DrawPlan, PassPlan

NAME = "tone map"


def plan(context) -> PassPlan | None:
    """The pass, or None when the frame is drawn straight into the target."""
    if context.tone_map is None and not context.srgb_target:
        return None
    # No tone map: the scene's 8-bit values pass through as they are ("none").
    operator, exposure = context.tone_map or ("none", 1.0)
    srgb = context.color == "srgb"
    encoding = "srgb out" if srgb else "linear out"
    scene_format = "rgba16float" if context.tone_map is not None else "rgba8unorm"
    constants = (
        ("exposure", 1.0 if exposure == AUTO_EXPOSURE else exposure),
        ("tone_operator", TONE_MAPS.index(operator)),
        ("encode_srgb", int(srgb)),
    )
    target = ()
    if context.srgb_target:
        constants += (("target_srgb", 1),)
        target = ("decoded for an -srgb target",)
        encoding += ", -srgb target"
    if exposure == AUTO_EXPOSURE:
        # Read from the sky's light on the GPU, each frame (skies/exposure.py).
        constants += (("auto_exposure", 1),)
        exposed = "exposure auto (EV100 of the sky's mean luminance)"
        light = ("sky_light", "irradiance_sh")  # the buffer, then its mean of it
    else:
        exposed, light = f"exposure {exposure:g}", ("irradiance_none",)
    dithered = ()
    if context.dither:
        # The executor clears it for a float target, which rounds nothing.
        constants += (("dither", 1),)
        dithered = ("dither",)
        k = context.settings.supersample
        if k > 1:  # the K x K samples averaged here, in float, before the dither
            constants += (("downsample", k),)
            dithered = (f"dither after a {k}x{k} box downsample",)
    state = PipelineSpec("vs_tone_map", "fs_tone_map", constants=constants)
    return PassPlan(
        kind=NAME,
        pipeline=f"tone map ({operator}, {encoding})",
        features=(operator, exposed, encoding, *dithered, *target, f"{scene_format} scene"),
        instances=1,
        per_frame=(),
        environment="flat",
        shader=(*light, "srgb", "tonemap"),
        state=state,
        draws=(DrawPlan("fullscreen", 0, 1, None, "output"),),
        triangles=1,
    )
