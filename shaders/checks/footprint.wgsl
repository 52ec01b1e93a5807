// footprint.wgsl's ray differentials at given points, so they can be held against
// finite differences of the mirror direction between neighbouring pixels in numpy.
// Joined after common and footprint: group 0 binding 0 the frame (its camera).
// Input: xyz a point hit by the camera's ray; w the surface's curvature k (> 0: a sphere
// of radius 1 / k centred at the origin, normal p k; 0: the floor, normal +Y).

@group(0) @binding(1) var<storage, read> footprint_inputs: array<vec4f>;
@group(0) @binding(2) var<storage, read_write> footprint_results: array<vec4f>;

// 0: the mirror direction's change along the screen's x, 1: along y, 2: the normal's
// along x, 3: the footprint's GGX roughness (in x).
override footprint_output: u32 = 0u;

@compute @workgroup_size(64)
fn cs_footprint(@builtin(global_invocation_id) id: vec3u) {
    if id.x >= arrayLength(&footprint_inputs) {
        return;
    }
    let input = footprint_inputs[id.x];
    let p = input.xyz;
    let k = input.w;
    let n = select(vec3f(0.0, 1.0, 0.0), p * k, k > 0.0);
    let footprint = surface_footprint(p, n, k);
    var out = vec3f(footprint_roughness(footprint.reflected), 0.0, 0.0);
    switch footprint_output {
        case 0u: { out = footprint.reflected[0]; }
        case 1u: { out = footprint.reflected[1]; }
        case 2u: { out = footprint.normal[0]; }
        default: {}
    }
    footprint_results[id.x] = vec4f(out, 1.0);
}
