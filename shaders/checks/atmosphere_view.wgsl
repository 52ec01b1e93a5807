// Check: atmosphere_sky.wgsl's view ray along given directions (xyz at binding 10), its
// radiance per unit sun irradiance and its transmittance to the ray's end (at 11), so the
// tests can hold single directions (the horizon, the limb) to the float64 reference.
// Joined after the sky bake's files; the cube's own bindings (0, 9) are not used here.

@group(0) @binding(10) var<storage, read> check_directions: array<vec4f>;
@group(0) @binding(11) var<storage, read_write> check_light: array<vec4f>;

@compute @workgroup_size(64)
fn cs_atmosphere_view(@builtin(global_invocation_id) id: vec3u) {
    if id.x >= arrayLength(&check_directions) {
        return;
    }
    let ray = view_ray(normalize(check_directions[id.x].xyz));
    check_light[id.x] = vec4f(ray.light, select(0.0, 1.0, ray.ground));
}
