"""make_plan: the render plan of a scene under settings, decided once.

It reads the scene and the settings, makes the choices every pass shares (where the
sky's light comes from, the colour path, what is lit, the cube and how it is made),
then asks each pass kind of the one table (passes.RENDER_PASSES) for its pass.
Nothing after the plan looks at the scene or the settings again.
"""

from __future__ import annotations

import math
from dataclasses import replace

from ..model.atmosphere import parameter_block
from ..model.geometry import SILHOUETTE_SIDES
from ..model.scene import AUTO_EXPOSURE, SEED_SCENE, Scene
from ..model.settings import (
    RenderSettings,
    check_knobs_apply,
    resolve_settings,
    sky_kind,
)
from ..runtime.arguments import check_instance
from ..skies.colour import srgb_to_linear
from ..skies.texels import TEXEL_BYTES, cube_texels
from .compute import sky_build
from .passes import RENDER_PASSES
from .passes.context import PassContext
from .types import CubemapPlan, FrameConstants, ProbePlan, RenderPlan


def make_plan(
    scene: Scene = SEED_SCENE,
    settings: RenderSettings | None = None,
    clamped: int = 0,
    *,
    srgb_target: bool = False,
    moving_sun: bool = False,
) -> RenderPlan:
    """Derive the render plan of ``scene`` under ``settings`` (None: the scene's default,
    settings.default_quality). ``clamped``: how many
    negative values the sky's HDR images hold (skies.images.clamped_values, read by
    whoever decodes them), said in the plan; the plan itself never decodes an image.
    ``srgb_target``: the frame is drawn into an -srgb format (a canvas's preferred one),
    which gets the same bytes as a plain target through the output pass.
    ``moving_sun``: whoever draws it moves the atmosphere's sun (a window, the page, a
    live view): settings.sky_march "auto" then takes the sky-view LUT, as it does for a
    scene whose sun follows a path."""
    check_instance(scene, "scene", Scene)
    settings = resolve_settings(settings, scene)
    check_knobs_apply(scene.sky, settings)  # each knob does what it says for this sky
    has_sky = scene.sky is not None
    if not has_sky:
        environment = "flat"
    elif settings.sky == "analytic":  # the procedural sky's formula (check_knobs_apply)
        environment = "analytic"
    else:
        environment = "cube"

    color = scene.output_color
    # Diffuse surfaces take the sky's irradiance, computed from the cube only for them.
    lit = ()
    if scene.floor is not None and scene.floor.lit == "sky":
        lit += ("floor",)
    if any(s.diffuse for s in scene.spheres):
        lit += ("spheres",)
    if lit and environment == "analytic":
        raise ValueError("diffuse light is the sky cube's irradiance: leave out --sky analytic")

    # Rough metals sample the sky's prefiltered mips; nothing is built without them.
    rough = any(s.roughness > 0.0 for s in scene.spheres)
    if rough and environment == "analytic":
        raise ValueError(
            "rough metals sample the sky cube's prefiltered mips: leave out --sky analytic"
        )
    mip_levels = 1
    if rough and environment == "cube":  # down to 8 x 8 texels a face
        mip_levels = max(1, scene.sky.face_size.bit_length() - 1 - 2)

    # Only an HDR sky, or linear light, builds an output stage: the seed writes its
    # formula's values straight into the target.
    tone_map = None
    if has_sky and scene.sky.hdr:
        tone_map = (scene.sky.tone_map, scene.sky.exposure)
    elif color == "srgb":
        tone_map = ("none", 1.0)
    # The tone map dithers before the 8-bit write (docs/formulas.md, section 16); without
    # a tone map (the seed's rule, the procedural sky) there is no pass to do it in.
    dither = scene.output_dither
    if dither and tone_map is None:
        raise ValueError(
            "the dither is the tone map's, and the seed's colours are written as they "
            'are: set [output] color = "srgb" (--color srgb), or leave the dither out'
        )

    # The physical sky's sun is drawn per pixel, not baked, unless the settings bake it;
    # its light then comes from the sky's light buffer, which the build always fills.
    sun = None
    if environment == "cube" and scene.sky.layout == "atmosphere":
        model = scene.sky.atmosphere
        if model.has("sun_disc") and settings.sun_disc == "drawn":
            sun = (model.sun_angular_radius, _horizon_cos(model))

    # Shadows only where a sphere can hide the drawn sun from something it lights: the
    # floor or a diffuse sphere lit by the sky, a rough metal's highlight.
    shadows = sun is not None and bool(scene.spheres) and (bool(lit) or rough)
    # An exposure set from the light reads the sky's irradiance, lit surface or none.
    auto_exposure = tone_map is not None and tone_map[1] == AUTO_EXPOSURE

    # Mirrors read the sky at their footprint where the settings ask and something
    # reflects it (a sphere, the floor); the prefilter reads the same chain.
    reflecting = any(s.reflects == "sky" and not s.diffuse for s in scene.spheres) or (
        scene.floor is not None and scene.floor.reflection > 0.0
    )
    footprint = settings.reflections == "footprint" and reflecting

    cubemap = None
    if environment == "cube":  # a sky sampled from a cube: the skybox pass needs it
        light = bool(lit) or sun is not None or auto_exposure
        reflections = (footprint, rough and settings.metal_fresnel == "split-sum")
        march = _sky_march(scene.sky, settings, moving_sun)
        cubemap = _cubemap(
            scene.sky, settings, mip_levels, color, light, clamped, reflections, march
        )
        cubemap = replace(cubemap, sun_drawn=sun is not None)

    raycast = settings.sphere == "analytic"
    sphere_mesh = None
    if scene.spheres:
        if raycast:
            # The polygon around its silhouette each ray-cast sphere is drawn as.
            sphere_mesh = (SILHOUETTE_SIDES, SILHOUETTE_SIDES - 2)
        else:
            bands, segments = settings.sphere_bands, settings.sphere_segments
            sphere_mesh = ((bands + 1) * (segments + 1), 2 * bands * segments)
    sky_spheres = tuple(s for s in scene.spheres if s.reflects == "sky")
    probe_spheres = tuple(s for s in scene.spheres if s.reflects == "scene")
    context = PassContext(
        scene=scene,
        settings=settings,
        environment=environment,
        color=color,
        lit=lit,
        cubemap=cubemap,
        tone_map=tone_map,
        dither=dither,
        srgb_target=bool(srgb_target),
        sky_spheres=sky_spheres,
        probe_spheres=probe_spheres,
        sphere_triangles=sphere_mesh[1] if sphere_mesh else 0,
        sun=sun,
        shadows=shadows,
    )
    # Everything after the plan reads these fields only: the pipeline of each pass,
    # what it draws, the spheres in instance order, the probes.
    passes = tuple(p for kind in RENDER_PASSES if (p := kind.plan(context)) is not None)

    animated = any(s.animated for s in scene.spheres)
    per_frame = context.camera_per_frame + (("materials",) if animated else ())
    # A sun on a path moves with the frame's time: each frame puts it where the path has
    # it (the sky's steps that read the sun run again when it moved).
    sun_path = None
    if cubemap is not None and cubemap.atmosphere is not None:
        sun_path = cubemap.atmosphere.model.sun_path
    if sun_path is not None:
        per_frame += ("sun",)
    if any("re-render" in p.per_frame for p in passes):
        per_frame += ("probes",)
    first_probe = len(sky_spheres)
    probes = tuple(
        ProbePlan(
            instance=first_probe + k,
            size=sphere.probe_size,
            center=sphere.center,
            radius=sphere.radius,
            # Just outside the sphere itself, out to the scene camera's far plane.
            near=max(1e-4, 0.01 * sphere.radius),
            far=max(scene.camera.far, 10.0 * sphere.radius),
            cull=_probe_cull(scene, sphere),
        )
        for k, sphere in enumerate(probe_spheres)
    )
    shape = ()
    if scene.spheres:
        shape = (
            ("silhouette", SILHOUETTE_SIDES)
            if raycast
            else ("uv", settings.sphere_bands, settings.sphere_segments)
        )
    background = scene.background
    clear = tuple(srgb_to_linear(c) for c in background) if color == "srgb" else background
    return RenderPlan(
        spheres=sky_spheres + probe_spheres,
        probes=probes,
        sphere_shape=shape,
        depth_format=settings.depth_format,
        clear_colour=clear,
        frame_constants=FrameConstants(scene.sun, background, scene.floor),
        camera=scene.camera,
        sky_kind=sky_kind(scene.sky),
        cubemap=cubemap,
        passes=passes,
        per_frame=per_frame,
        static=not per_frame,
        sun_path=sun_path,
        probe_sizes=tuple(s.probe_size for s in probe_spheres),
        sphere_mesh=sphere_mesh,
        triangles_per_frame=sum(p.triangles for p in passes),
        msaa=settings.msaa,
        supersample=settings.supersample,
        tone_map=tone_map,
        dither=dither,
        color=color,
        srgb_target=bool(srgb_target),
        lit=lit,
        shadows=shadows,
    )


def _horizon_cos(model) -> float:
    """The cosine from the zenith below which a view ray from the eye meets the planet:
    -sqrt(1 - (R / (R + h))^2), as sqrt(h (2R + h)) / (R + h) to keep a low eye's."""
    radius, height = model.planet_radius, model.altitude
    return -math.sqrt(height * (2.0 * radius + height)) / (radius + height)


# The face size a moving sun's irradiance is projected from (CubemapPlan.irradiance_level).
MOVING_IRRADIANCE_FACE = 32

# The split sum's DFG table: texels a side (n.v by roughness; both smooth, so a small
# table holds them to half-float precision under bilinear lookup).
DFG_SIZE = 64


def _sky_march(sky, settings, moving_sun: bool) -> str:
    """How the atmosphere's sky is made ("exact" or "lut", settings.sky_march): "auto"
    takes the sky-view LUT where the sun moves (the LUT draws the disc per pixel, so a
    disc baked into the cube is marched exactly)."""
    if sky.layout != "atmosphere":
        return "exact"
    march = settings.sky_march
    baked = sky.atmosphere.has("sun_disc") and settings.sun_disc == "baked"
    if march == "lut" and baked:
        raise ValueError(
            'sky_march "lut" leaves the sun\'s disc to be drawn per pixel: leave out '
            'sun_disc "baked", or take sky_march "exact"'
        )
    if march == "auto":
        moves = moving_sun or sky.atmosphere.sun_path is not None
        march = "lut" if moves and not baked else "exact"
    return march


def _cubemap(
    sky,
    settings,
    mip_levels: int,
    color: str,
    irradiance: bool,
    clamped: int,
    reflections,
    march: str = "exact",
):
    """The sky's cube map: its format, and how it is made (baked, cut from images,
    converted from a panorama, or computed from the atmosphere). ``reflections``:
    (whether mirrors read it at their footprint, whether rough metals take the DFG
    table)."""
    footprint, dfg = reflections
    images = not sky.procedural
    if sky.hdr:  # float images: half floats, or full ones when the settings ask
        texel_format = "rgba32float" if settings.texel_format == "rgba32float" else "rgba16float"
    else:  # 8-bit images are read as they are
        texel_format = "rgba8unorm" if images else settings.texel_format
    atmosphere = None
    if sky.layout == "atmosphere":
        from .atmosphere_passes import atmosphere_plan

        cube_bytes = 6 * cube_texels(sky.face_size, mip_levels) * TEXEL_BYTES[texel_format]
        atmosphere = atmosphere_plan(
            sky.atmosphere, settings, sky.face_size, texel_format, cube_bytes, march
        )
        images = False
    cube = CubemapPlan(
        size=sky.face_size,
        format=texel_format,
        bake="gpu"
        if sky.layout in ("equirect", "atmosphere")
        else ("cpu" if images else settings.bake),
        quantize="round" if images or atmosphere else settings.quantize,
        sun=sky.sun,
        sun_edge="step" if images or atmosphere else settings.sun_edge,
        layout=sky.layout,
        sources=sky.sources,
        source_size=sky.image_size,
        mip_levels=mip_levels,
        prefilter_samples=settings.prefilter_samples if mip_levels > 1 else 0,
        srgb=color == "srgb" and not sky.hdr,
        clamped=clamped if sky.hdr else 0,
        irradiance=irradiance,
        atmosphere=atmosphere,
        # The radiance chain down to one texel: the footprint's and the prefilter's.
        radiance_levels=sky.face_size.bit_length() if footprint or mip_levels > 1 else 0,
        footprint=footprint,
        dfg_size=DFG_SIZE if dfg else 0,
    )
    if march == "lut" and irradiance and cube.radiance_levels:
        # A moving sun's irradiance, each time it moves, from a level of MOVING_IRRADIANCE_FACE
        # texels a side: 1/64 of face 256's texels, E(n) within 0.2 % (tests/gpu/test_sky_view.py).
        level = max(0, sky.face_size.bit_length() - MOVING_IRRADIANCE_FACE.bit_length())
        cube = replace(cube, irradiance_level=level)
    parameters = None
    if atmosphere is not None:
        parameters = tuple(float(v) for v in parameter_block(atmosphere.model))
    return replace(cube, build=sky_build(cube, atmosphere, parameters))


def _probe_cull(scene, sphere) -> str:
    """How the other spheres may be culled in this probe's faces: "back" or "none"."""
    # The probe's eye is its sphere's centre, which it leaves out of its faces; the
    # face views are mirrored (cube_faces.face_basis), which flips the winding.
    others = [s for s in scene.spheres if s is not sphere]
    outside = all(math.dist(s.center, sphere.center) > s.radius * (1 + 1e-6) for s in others)
    return "back" if outside else "none"
