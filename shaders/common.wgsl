// Shared by every scene pass: the frame uniforms and small numeric helpers.

struct Frame {
    view_proj: mat4x4f,      // world -> clip, for the spheres and the floor
    sky_view_proj: mat4x4f,  // rotation-only view -> clip, for the skybox
    eye: vec4f,              // xyz: camera position in world space
    sun: vec4f,              // xyz: unit direction towards the sun
    background: vec4f,       // rgb: the environment where there is no sky
    floor_tint: vec3f,       // the checker's colour
    floor_half_size: f32,    // the floor spans [-half size, half size] in x and z
    floor_light: f32,        // the light cells' shade
    floor_dark: f32,         // the dark cells' shade
    floor_cell_size: f32,    // a cell's side
    floor_reflection: f32,   // the reflection weight at grazing angles (0.4)
    pixel_angle: f32,        // a pixel's height at unit distance: 2 tan(fov / 2) / height
    near: f32,               // the view depths of the near and far planes
    far: f32,
};

// true: silhouettes are drawn by their exact share of each pixel (docs/formulas.md,
// section 9.3): the opaque pass leaves the pixels an edge crosses to an edge pass
// drawn after the sky, which blends the surface over what lies behind by that share.
override edge_coverage: bool = false;

// The share of a pixel on the inner side of an edge, from a signed distance that is
// continuous across it (positive inside): a straight edge's box filter, which ramps
// from 0 to 1 over the pixel's extent along the distance's gradient.
fn edge_share(signed_distance: f32, extent: f32) -> f32 {
    return clamp(signed_distance / max(extent, 1e-12) + 0.5, 0.0, 1.0);
}

@group(0) @binding(0) var<uniform> frame: Frame;

// max(dot(a, b), 0) as the seed writes it, clamped above too: for unit vectors the
// dot can round past 1, and (1 - c)^k below must never see a negative base.
fn cos_between(a: vec3f, b: vec3f) -> f32 {
    return clamp(dot(a, b), 0.0, 1.0);
}

// Two unit vectors square to the unit vector `axis` and to each other.
fn plane_basis(axis: vec3f) -> mat2x3f {
    var helper = vec3f(0.0, 1.0, 0.0);
    if abs(axis.y) > 0.9 {
        helper = vec3f(1.0, 0.0, 0.0);
    }
    let u = normalize(cross(axis, helper));
    return mat2x3f(u, cross(axis, u));
}

fn pow4(x: f32) -> f32 {
    let x2 = x * x;
    return x2 * x2;
}

fn pow5(x: f32) -> f32 {
    return pow4(x) * x;
}

// true: colours are lit in linear light and encoded to sRGB on output (the scene's
// [output] color = "srgb"); the seed's colours (checker, tints, metals, the procedural
// sky, the background) are display values, decoded here where light is computed.
override linear_light: bool = false;
// true: this pass's surfaces may be diffuse, lit by the sky's irradiance.
override sky_lit: bool = false;

const PI: f32 = 3.141592653589793;

// The largest finite half float. Under a tone map the scene is drawn into rgba16float
// (a probe's faces too), which turns anything larger into infinity, and the tone map
// makes that NaN: black where the sky is brightest. Every scene pass writes through
// `written`, on every target (an 8-bit one clamps at 1 anyway).
const LARGEST_HALF: f32 = 65504.0;

fn written(colour: vec3f) -> vec3f {
    return min(colour, vec3f(LARGEST_HALF));
}

// A display colour in the light the frame is computed in (srgb.wgsl, joined before).
fn display_to_linear(c: vec3f) -> vec3f {
    return select(c, srgb_to_linear(max(c, vec3f(0.0))), linear_light);
}
