// The GPU bake: all six layers written through a 2d-array storage view. Each
// invocation bakes one (x, y) of all six faces, sharing the normalisation. One entry
// point per texel format, since a WGSL storage texture type names its format.

override truncate: bool = true;  // floor(255 c) as the seed does, else round
const SUN_SUBSAMPLES: u32 = 16u;

struct BakeParams {
    sun: vec4f,   // xyz: unit sun direction
    size: u32,    // face size N
};

@group(0) @binding(0) var<uniform> params: BakeParams;
@group(0) @binding(1) var faces_rgba8unorm: texture_storage_2d_array<rgba8unorm, write>;
@group(0) @binding(2) var faces_rgba16float: texture_storage_2d_array<rgba16float, write>;
@group(0) @binding(3) var faces_rgba32float: texture_storage_2d_array<rgba32float, write>;

// The cube-map face table (wgpu_skybox/cube_faces.py, FACE_AXES): the direction of face
// coordinates (s, t) in [-1, 1]^2. tests/test_cube_faces.py checks it against the table.
fn face_direction(face: u32, s: f32, t: f32) -> vec3f {
    switch face {
        case 0u: { return vec3f(1.0, -t, -s); }
        case 1u: { return vec3f(-1.0, -t, s); }
        case 2u: { return vec3f(s, 1.0, t); }
        case 3u: { return vec3f(s, -1.0, -t); }
        case 4u: { return vec3f(s, -t, 1.0); }
        default: { return vec3f(-s, -t, -1.0); }
    }
}

// Every face direction is a signed permutation of (1, s, t), so the normalisation
// k = 1 / |(1, s, t)| serves all six faces.
struct TexelGrid {
    s: f32,
    t: f32,
    k: f32,
};

fn texel_grid(id: vec3u) -> TexelGrid {
    let n = f32(params.size);
    let s = (f32(id.x) + 0.5) / n * 2.0 - 1.0;
    let t = (f32(id.y) + 0.5) / n * 2.0 - 1.0;
    return TexelGrid(s, t, inverseSqrt(1.0 + s * s + t * t));
}

fn face_colour(grid: TexelGrid, face: u32) -> vec3f {
    let d = face_direction(face, grid.s, grid.t) * grid.k;
    let sun = params.sun.xyz;
    if sun_coverage {
        // The texel's points lie within sqrt(2) / N (its half-diagonal) of its centre.
        let reach = 1.01 * sqrt(2.0) / f32(params.size) + 1e-6;
        let angle = acos(clamp(dot(d, sun), -1.0, 1.0));
        if abs(angle - acos(SUN_DISC_COS)) <= reach {
            return sky_covered(d, sun, sun_share(grid, face));
        }
    }
    return sky(d, sun);
}

// The disc's share of the texel, counted on SUN_SUBSAMPLES^2 points of its square.
fn sun_share(grid: TexelGrid, face: u32) -> f32 {
    let step = 2.0 / f32(params.size);
    var inside = 0u;
    for (var i = 0u; i < SUN_SUBSAMPLES; i++) {
        for (var j = 0u; j < SUN_SUBSAMPLES; j++) {
            let k = (vec2f(f32(i), f32(j)) + 0.5) / f32(SUN_SUBSAMPLES) - 0.5;
            let p = face_direction(face, grid.s + k.x * step, grid.t + k.y * step);
            inside += select(0u, 1u, dot(normalize(p), params.sun.xyz) > SUN_DISC_COS);
        }
    }
    return f32(inside) / f32(SUN_SUBSAMPLES * SUN_SUBSAMPLES);
}

fn in_face(id: vec3u) -> bool {
    return id.x < params.size && id.y < params.size;
}

@compute @workgroup_size(8, 8, 1)
fn cs_bake_rgba8unorm(@builtin(global_invocation_id) id: vec3u) {
    if !in_face(id) {
        return;
    }
    let grid = texel_grid(id);
    for (var face = 0u; face < 6u; face++) {
        // Quantise here; k / 255 then converts back to exactly the byte k.
        var levels = face_colour(grid, face) * 255.0;
        if !truncate {
            levels += vec3f(0.5);
        }
        textureStore(faces_rgba8unorm, id.xy, face, vec4f(floor(levels) / 255.0, 1.0));
    }
}

// Round towards zero to half precision: keep the top 10 of float32's 23 mantissa
// bits (exact for the normal half range the sky lives in, [2^-14, 1]).
fn truncate_to_half(c: vec3f) -> vec3f {
    return bitcast<vec3f>(bitcast<vec3u>(c) & vec3u(0xFFFFE000u));
}

@compute @workgroup_size(8, 8, 1)
fn cs_bake_rgba16float(@builtin(global_invocation_id) id: vec3u) {
    if !in_face(id) {
        return;
    }
    let grid = texel_grid(id);
    for (var face = 0u; face < 6u; face++) {
        var colour = face_colour(grid, face);
        if truncate {
            colour = truncate_to_half(colour);
        }
        textureStore(faces_rgba16float, id.xy, face, vec4f(colour, 1.0));
    }
}

@compute @workgroup_size(8, 8, 1)
fn cs_bake_rgba32float(@builtin(global_invocation_id) id: vec3u) {
    if !in_face(id) {
        return;
    }
    let grid = texel_grid(id);
    for (var face = 0u; face < 6u; face++) {
        textureStore(faces_rgba32float, id.xy, face, vec4f(face_colour(grid, face), 1.0));
    }
}
