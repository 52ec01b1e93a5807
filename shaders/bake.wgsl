// The GPU bake of the procedural sky: all six layers written through a 2d-array storage
// view (storage_out.wgsl, in the cube's format). Each invocation bakes one (x, y) of all
// six faces, sharing the normalisation. Joined after sky.wgsl and cube_grid.wgsl.

override truncate: bool = true;  // floor(255 c) as the seed does, else round
// How the format stores a colour: 0 rgba8unorm (quantised here), 1 rgba16float,
// 2 rgba32float; the loader sets it with the format (gpu/wgsl.py, joined_source).
override texel_kind: u32 = 0u;
const SUN_SUBSAMPLES: u32 = 16u;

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

// Round towards zero to half precision: keep the top 10 of float32's 23 mantissa
// bits (exact for the normal half range the sky lives in, [2^-14, 1]).
fn truncate_to_half(c: vec3f) -> vec3f {
    return bitcast<vec3f>(bitcast<vec3u>(c) & vec3u(0xFFFFE000u));
}

// The colour as the format keeps it: quantised so that k / 255 converts back to the
// byte k exactly, or rounded towards zero to half precision with `truncate`.
fn quantised(colour: vec3f) -> vec3f {
    if texel_kind == 0u {
        var levels = colour * 255.0;
        if !truncate {
            levels += vec3f(0.5);
        }
        return floor(levels) / 255.0;
    }
    if texel_kind == 1u && truncate {
        return truncate_to_half(colour);
    }
    return colour;
}

@compute @workgroup_size(8, 8, 1)
fn cs_bake(@builtin(global_invocation_id) id: vec3u) {
    if !in_face(id) {
        return;
    }
    let grid = texel_grid(id);
    for (var face = 0u; face < 6u; face++) {
        textureStore(faces_out, id.xy, face, vec4f(quantised(face_colour(grid, face)), 1.0));
    }
}
