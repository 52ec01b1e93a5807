// Rough metals by the split sum (Karis 2013; docs/formulas.md, section 17.2): the
// prefiltered light times f0 A + B, (A, B) read from the DFG table (dfg_table.wgsl) at
// (n.v, roughness). Joined after environment_cube.wgsl (its sampler).

@group(1) @binding(3) var dfg_table: texture_2d<f32>;

fn metal_fresnel(f0: vec3f, c: f32, roughness: f32) -> vec3f {
    let size = vec2f(textureDimensions(dfg_table));
    // Texel i holds i / (size - 1): the lookup spans the texel centres.
    let uv = (vec2f(c, roughness) * (size - 1.0) + 0.5) / size;
    let scale_bias = textureSampleLevel(dfg_table, sky_sampler, uv, 0.0).rg;
    return f0 * scale_bias.x + scale_bias.y;
}
