// The environment from the baked sky cube map (the seed's way).

@group(1) @binding(0) var sky_cube: texture_cube<f32>;
@group(1) @binding(1) var sky_sampler: sampler;

// An explicit level keeps the lookup legal in non-uniform control flow; the cube
// has a single mip level anyway.
fn environment(direction: vec3f) -> vec3f {
    return textureSampleLevel(sky_cube, sky_sampler, direction, 0.0).rgb;
}
