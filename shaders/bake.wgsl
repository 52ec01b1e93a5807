// The GPU bake: one invocation per texel, all six layers written through a 2d-array
// storage view. One entry point per texel format, since WGSL storage types name it.

override truncate: bool = true;  // floor(255 c) as the seed does, else round

struct BakeParams {
    sun: vec4f,   // xyz: unit sun direction
    size: u32,    // face size N
};

@group(0) @binding(0) var<uniform> params: BakeParams;
@group(0) @binding(1) var faces_rgba8unorm: texture_storage_2d_array<rgba8unorm, write>;
@group(0) @binding(2) var faces_rgba16float: texture_storage_2d_array<rgba16float, write>;
@group(0) @binding(3) var faces_rgba32float: texture_storage_2d_array<rgba32float, write>;

fn texel_colour(id: vec3u) -> vec3f {
    let n = f32(params.size);
    let s = (f32(id.x) + 0.5) / n * 2.0 - 1.0;
    let t = (f32(id.y) + 0.5) / n * 2.0 - 1.0;
    return sky(normalize(face_direction(id.z, s, t)), params.sun.xyz);
}

fn in_face(id: vec3u) -> bool {
    return id.x < params.size && id.y < params.size;
}

@compute @workgroup_size(8, 8, 1)
fn cs_bake_rgba8unorm(@builtin(global_invocation_id) id: vec3u) {
    if !in_face(id) {
        return;
    }
    // Quantise here; k / 255 then converts back to exactly the byte k.
    var levels = texel_colour(id) * 255.0;
    if !truncate {
        levels += vec3f(0.5);
    }
    textureStore(faces_rgba8unorm, id.xy, id.z, vec4f(floor(levels) / 255.0, 1.0));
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
    var colour = texel_colour(id);
    if truncate {
        colour = truncate_to_half(colour);
    }
    textureStore(faces_rgba16float, id.xy, id.z, vec4f(colour, 1.0));
}

@compute @workgroup_size(8, 8, 1)
fn cs_bake_rgba32float(@builtin(global_invocation_id) id: vec3u) {
    if !in_face(id) {
        return;
    }
    textureStore(faces_rgba32float, id.xy, id.z, vec4f(texel_colour(id), 1.0));
}
