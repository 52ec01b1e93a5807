// The floor's filtered checker (floor.wgsl, light_share) at given points and footprints,
// so it can be checked against the exact box-filter integral. Joined after common,
// environment_flat and floor; group 0 binding 0 is the frame's, unused here.

@group(0) @binding(1) var<storage, read> share_inputs: array<vec4f>;  // u.x, u.y, w.x, w.y
@group(0) @binding(2) var<storage, read_write> share_results: array<vec4f>;

@compute @workgroup_size(64)
fn cs_light_share(@builtin(global_invocation_id) id: vec3u) {
    if id.x >= arrayLength(&share_inputs) {
        return;
    }
    let p = share_inputs[id.x];
    share_results[id.x] = vec4f(light_share(p.xy, p.zw), 0.0, 0.0, 1.0);
}
