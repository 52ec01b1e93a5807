// Check: atmosphere.wgsl's functions at given inputs, so the tests can hold them to closed
// forms. Joined after atmosphere and atmosphere_transmittance (for optical_depth); input
// (a, b, c, d) at binding 6, results at 7; `function` picks what is evaluated.

override function: u32 = 0u;

@group(0) @binding(6) var<storage, read> check_inputs: array<vec4f>;
@group(0) @binding(7) var<storage, read_write> check_results: array<vec4f>;

@compute @workgroup_size(64)
fn cs_atmosphere_function(@builtin(global_invocation_id) id: vec3u) {
    if id.x >= arrayLength(&check_inputs) {
        return;
    }
    let x = check_inputs[id.x];
    var out = vec4f(0.0);
    switch function {
        // (h, mu): the distances to the top and to the ground, whether it is met
        case 0u: {
            out = vec4f(distance_to_top(x.x, x.y), distance_to_ground(x.x, x.y),
                        select(0.0, 1.0, hits_ground(x.x, x.y)), horizon_cosine(x.x));
        }
        // (h, mu): the LUT's coordinates, and the ray they give back
        case 1u: {
            let uv = transmittance_uv(x.x, x.y);
            out = vec4f(uv, transmittance_ray(uv));
        }
        // (nu): both phase functions
        case 2u: {
            out = vec4f(rayleigh_phase(x.x), mie_phase(x.x), 0.0, 0.0);
        }
        // (h, mu, t): the altitude along the ray
        case 3u: {
            out = vec4f(altitude_along(x.x, x.y, x.z), 0.0, 0.0, 0.0);
        }
        // (h, mu, steps): the optical depth to the top
        default: {
            let depth = optical_depth(x.x, x.y, distance_to_top(x.x, x.y), u32(x.z));
            out = vec4f(depth, 0.0);
        }
    }
    check_results[id.x] = out;
}
