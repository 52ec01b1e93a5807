// shadows.wgsl's shares at given points of the floor (normal +Y), so they can be held
// against Monte-Carlo integrals in numpy. Joined after common, sky_light, sun and shadows:
// group 0 binding 1 the sky's light (the sun's direction), 2 the spheres.

@group(0) @binding(3) var<storage, read> shadow_inputs: array<vec4f>;  // xyz: a point
@group(0) @binding(4) var<storage, read_write> shadow_results: array<vec4f>;

@compute @workgroup_size(64)
fn cs_shadows(@builtin(global_invocation_id) id: vec3u) {
    if id.x >= arrayLength(&shadow_inputs) {
        return;
    }
    let p = shadow_inputs[id.x].xyz;
    let up = vec3f(0.0, 1.0, 0.0);
    shadow_results[id.x] = vec4f(sun_visibility(p), sky_visibility(p, up), 0.0, 1.0);
}
