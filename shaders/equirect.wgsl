// An equirectangular panorama converted to the cube map, all six layers at once.
// Joined after sky.wgsl, cube_grid.wgsl (the face table and the texel grid) and
// storage_out.wgsl (the cube's storage view, in its format). An 8-bit panorama is
// sampled through an sRGB view under linear light (decoded before filtering) and
// stored encoded again. The panorama's convention is three.js's (wgpu_skybox/skies/images.py):
// column atan2(d.z, d.x) / 2 pi + 1/2, row 1/2 - asin(d.y) / pi, top row first.

@group(0) @binding(4) var panorama: texture_2d<f32>;
@group(0) @binding(5) var panorama_sampler: sampler;  // linear, repeating around

const TAU: f32 = 6.283185307179586;

fn panorama_colour(d: vec3f) -> vec3f {
    let u = atan2(d.z, d.x) / TAU + 0.5;
    let v = 0.5 - asin(clamp(d.y, -1.0, 1.0)) / (0.5 * TAU);
    return textureSampleLevel(panorama, panorama_sampler, vec2f(u, v), 0.0).rgb;
}

@compute @workgroup_size(8, 8, 1)
fn cs_equirect(@builtin(global_invocation_id) id: vec3u) {
    if !in_face(id) {
        return;
    }
    let grid = texel_grid(id);
    for (var face = 0u; face < 6u; face++) {
        let d = face_direction(face, grid.s, grid.t) * grid.k;
        textureStore(faces_out, id.xy, face, vec4f(stored(panorama_colour(d)), 1.0));
    }
}
