// Check: cube_grid.wgsl's face_direction(face, s, t) for inputs (s, t, face) at binding 4.

@group(0) @binding(4) var<storage, read> check_inputs: array<vec4f>;
@group(0) @binding(5) var<storage, read_write> check_results: array<vec4f>;

@compute @workgroup_size(64)
fn cs_face_direction(@builtin(global_invocation_id) id: vec3u) {
    if id.x >= arrayLength(&check_inputs) {
        return;
    }
    let input = check_inputs[id.x];
    check_results[id.x] = vec4f(face_direction(u32(input.z), input.x, input.y), 0.0);
}
