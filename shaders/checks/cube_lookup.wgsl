// A compute pass that samples a cube texture along given directions: it lets the
// tests (and curious users) ask the GPU itself which texel a direction lands on.

@group(0) @binding(0) var lookup_cube: texture_cube<f32>;
@group(0) @binding(1) var lookup_sampler: sampler;
@group(0) @binding(2) var<storage, read> directions: array<vec4f>;
@group(0) @binding(3) var<storage, read_write> samples: array<vec4f>;

@compute @workgroup_size(64)
fn cs_lookup(@builtin(global_invocation_id) id: vec3u) {
    let i = id.x;
    if i >= arrayLength(&directions) {
        return;
    }
    samples[i] = textureSampleLevel(lookup_cube, lookup_sampler, directions[i].xyz, 0.0);
}
