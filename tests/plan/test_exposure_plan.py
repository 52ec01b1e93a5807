"""exposure = "auto" and the physical sky's lit floor as the scene and the plan say them:
the physical sky's defaults, the plan's irradiance step and tone map feature, the
scene file's key, and the 8-bit sky's refusal."""

from __future__ import annotations

from dataclasses import replace

import pytest

from wgpu_skybox.model.atmosphere import Atmosphere
from wgpu_skybox.model.scene import SEED_SCENE, Floor, Scene, Sky, Sphere
from wgpu_skybox.model.scene_file import parse_scene
from wgpu_skybox.model.settings import RenderSettings
from wgpu_skybox.plan.make import make_plan

PHYSICAL = Sky(atmosphere=Atmosphere(sun_elevation=-6.0), face_size=32)
UNLIT = {"spheres": (Sphere(),), "floor": Floor(lit="none")}  # nothing takes the sky's light


@pytest.mark.quick
def test_the_physical_sky_s_exposure_is_auto_and_an_image_sky_s_one():
    assert PHYSICAL.exposure == "auto"
    assert Sky(atmosphere=Atmosphere(), exposure=10).exposure == 10.0
    assert Sky(atmosphere=Atmosphere(), exposure="auto").exposure == "auto"


@pytest.mark.quick
@pytest.mark.parametrize("value", ["auto", 2.0])
def test_an_8_bit_sky_refuses_auto_as_any_exposure(value):
    """The seed's sky is shown as it is: "auto" is refused as a number is, by the one
    message."""
    with pytest.raises(ValueError, match="exposure and tone_map apply to HDR skies"):
        Sky(exposure=value)


@pytest.mark.quick
@pytest.mark.parametrize("value", ["Auto", "", "2"])
def test_a_word_other_than_auto_is_no_exposure(value):
    with pytest.raises(TypeError, match='exposure must be "auto" or a number'):
        Sky(atmosphere=Atmosphere(), exposure=value)


@pytest.mark.quick
def test_auto_builds_the_irradiance_and_reads_it_in_the_tone_map():
    """No surface is lit, yet the irradiance is built: the exposure reads it. A fixed
    exposure builds none, and its tone map is the one of before (binding nothing). The
    sun baked into the cube: a drawn one reads the sky's light buffer for itself."""
    baked = RenderSettings(sun_disc="baked")
    auto = make_plan(Scene(sky=PHYSICAL, **UNLIT), baked)
    assert auto.lit == () and auto.cubemap.irradiance
    assert auto.cubemap.build.step("irradiance total").again == "sun"  # a moved sun
    tone = auto.output_pass
    assert tone.state.constant("auto_exposure") == 1
    assert tone.shader == ("sky_light", "irradiance_sh", "srgb", "fullscreen", "tonemap")
    feature = "exposure auto (EV100 of the sky's mean luminance)"
    assert feature in tone.features
    assert auto.to_json()["tone_map"] == ["aces", "auto"]
    assert feature in auto.to_json()["passes"][-1]["features"]
    assert feature in auto.describe()
    fixed = make_plan(Scene(sky=replace(PHYSICAL, exposure=10.0), **UNLIT), baked)
    assert not fixed.cubemap.irradiance
    assert fixed.output_pass.state.constant("auto_exposure") is None
    assert fixed.output_pass.state.constant("exposure") == 10.0
    assert fixed.output_pass.shader == ("irradiance_none", "srgb", "fullscreen", "tonemap")
    assert "exposure 10" in fixed.output_pass.features


@pytest.mark.quick
def test_a_physical_sky_lights_the_floor_unless_told():
    """Floor.lit left unset is the scene's: "sky" under the atmosphere, "none" under the
    seed's sky (the seed's bytes) and without a sky; a given "none" stays."""
    assert Scene(sky=PHYSICAL).floor.lit == "sky"
    assert make_plan(Scene(sky=PHYSICAL)).lit == ("floor",)
    assert SEED_SCENE.floor.lit == "none" and make_plan(SEED_SCENE).lit == ()
    assert Scene(sky=None).floor.lit == "none"
    assert Scene(sky=PHYSICAL, floor=Floor(lit="none")).floor.lit == "none"
    # The choice follows the sky a scene is given, as the command line gives it.
    assert replace(SEED_SCENE, sky=PHYSICAL).floor.lit == "sky"
    assert replace(Scene(sky=PHYSICAL), sky=Sky()).floor.lit == "none"
    assert replace(Scene(sky=PHYSICAL, floor=Floor(lit="none")), sky=PHYSICAL).floor.lit == "none"


@pytest.mark.quick
def test_the_scene_file_takes_exposure_auto():
    scene = parse_scene('[sky]\nmodel = "atmosphere"\nexposure = "auto"\n[floor]\n')
    assert scene.sky.exposure == "auto" and scene.floor.lit == "sky"
    scene = parse_scene('[sky]\nmodel = "atmosphere"\nexposure = 4\n[floor]\nlit = "none"\n')
    assert scene.sky.exposure == 4.0 and scene.floor.lit == "none"
