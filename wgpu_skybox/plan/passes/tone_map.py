"""The output pass: the frame drawn in float colour (an HDR sky, or linear light),
exposed, tone mapped and encoded into the target."""

from __future__ import annotations

from ...model.scene import AUTO_EXPOSURE, TONE_MAPS
from ..pipeline_state import PipelineSpec
from ..types import DrawPlan, PassPlan

NAME = "tone map"


def plan(context) -> PassPlan | None:
    """The pass, or None when the frame is drawn straight into the target."""
    if context.tone_map is None:
        return None
    operator, exposure = context.tone_map
    srgb = context.color == "srgb"
    encoding = "srgb out" if srgb else "linear out"
    constants = (
        ("exposure", 1.0 if exposure == AUTO_EXPOSURE else exposure),
        ("tone_operator", TONE_MAPS.index(operator)),
        ("encode_srgb", int(srgb)),
    )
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
    state = PipelineSpec("vs_fullscreen", "fs_tone_map", constants=constants)
    return PassPlan(
        kind=NAME,
        pipeline=f"tone map ({operator}, {encoding})",
        features=(operator, exposed, encoding, *dithered, "rgba16float scene"),
        instances=1,
        per_frame=(),
        environment="flat",
        shader=(*light, "srgb", "fullscreen", "tonemap"),
        state=state,
        draws=(DrawPlan("fullscreen", 0, 1, None, "output"),),
        triangles=1,
    )
