// Shared by every pass: the frame uniforms, the sky cube map and small helpers.

struct Frame {
    view_proj: mat4x4f,      // world -> clip, for the sphere and the floor
    sky_view_proj: mat4x4f,  // rotation-only view -> clip, for the skybox
    eye: vec4f,              // xyz: camera position in world space
    material: vec4f,         // rgb: metal tint, a: reflectivity
    sun: vec4f,              // xyz: unit direction towards the sun
};

@group(0) @binding(0) var<uniform> frame: Frame;
@group(0) @binding(1) var sky_cube: texture_cube<f32>;
@group(0) @binding(2) var sky_sampler: sampler;

// The environment along a world direction. An explicit level keeps the lookup
// legal in non-uniform control flow; the cube has a single mip level anyway.
fn environment(direction: vec3f) -> vec3f {
    return textureSampleLevel(sky_cube, sky_sampler, direction, 0.0).rgb;
}

// max(dot(a, b), 0) as the seed writes it, clamped above too: for unit vectors the
// dot can round past 1, and pow/Fresnel terms below need a base in [0, 1].
fn cos_between(a: vec3f, b: vec3f) -> f32 {
    return clamp(dot(a, b), 0.0, 1.0);
}

fn pow5(x: f32) -> f32 {
    let x2 = x * x;
    return x2 * x2 * x;
}

// The sphere and the floor share one vertex stage: world-space geometry, no model matrix.
struct SurfaceVertex {
    @builtin(position) position: vec4f,
    @location(0) world: vec3f,
    @location(1) normal: vec3f,
};

@vertex
fn vs_surface(@location(0) position: vec3f, @location(1) normal: vec3f) -> SurfaceVertex {
    var out: SurfaceVertex;
    out.position = frame.view_proj * vec4f(position, 1.0);
    out.world = position;
    out.normal = normal;
    return out;
}
