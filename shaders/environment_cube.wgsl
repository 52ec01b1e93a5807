// The environment from the baked sky cube map (the seed's way).

@group(1) @binding(0) var sky_cube: texture_cube<f32>;
@group(1) @binding(1) var sky_sampler: sampler;

// true: float texels holding display values (the procedural sky baked in float under
// linear light), decoded after sampling; 8-bit ones are decoded by an sRGB view.
override environment_display: bool = false;

fn environment_light(c: vec3f) -> vec3f {
    return select(c, srgb_to_linear(max(c, vec3f(0.0))), environment_display);
}

// An explicit level keeps the lookup legal in non-uniform control flow; the cube
// has a single mip level anyway.
fn environment(direction: vec3f) -> vec3f {
    return environment_light(textureSampleLevel(sky_cube, sky_sampler, direction, 0.0).rgb);
}

// The sky's GGX-prefiltered mip chain: level k holds roughness k / (levels - 1). One
// level (the plan builds no mips when no material is rough): the mirror's lookup.
// `finest`: the roughness whose lobe is as wide as the reflection's footprint
// (footprint.wgsl), below which the lookup never goes.
override sky_mip_levels: f32 = 1.0;

fn environment_rough(direction: vec3f, roughness: f32, finest: f32) -> vec3f {
    let level = max(roughness, finest) * (sky_mip_levels - 1.0);
    return environment_light(textureSampleLevel(sky_cube, sky_sampler, direction, level).rgb);
}
