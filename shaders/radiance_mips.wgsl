// The sky's radiance mip chain (docs/formulas.md, section 17.1): level 0 holds the sampled
// cube's texels as sampling gives them (linear light through an sRGB view), each level
// after it the mean of the four texels of the level before, read by one bilinear lookup
// at their shared corner (a texel centre of level k lies on a corner of level k - 1).
// Joined after cube_grid.wgsl (the texel grid of `params.size`, here the level's) and
// storage_out.wgsl (the level's storage view).

@group(0) @binding(7) var source_cube: texture_cube<f32>;  // the level before (one level)
@group(0) @binding(8) var source_sampler: sampler;

@compute @workgroup_size(8, 8, 1)
fn cs_radiance_mip(@builtin(global_invocation_id) id: vec3u) {
    if !in_face(id) || id.z >= 6u {
        return;
    }
    let d = texel_direction(id);
    textureStore(faces_out, id.xy, id.z, vec4f(textureSampleLevel(source_cube, source_sampler, d, 0.0).rgb, 1.0));
}
