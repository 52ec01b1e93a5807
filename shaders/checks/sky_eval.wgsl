// Evaluates the WGSL sky along given directions, so it can be checked against numpy.

struct SkyEvalParams {
    sun: vec4f,
};

@group(0) @binding(0) var<uniform> eval_params: SkyEvalParams;
@group(0) @binding(1) var<storage, read> eval_directions: array<vec4f>;
@group(0) @binding(2) var<storage, read_write> eval_colours: array<vec4f>;

@compute @workgroup_size(64)
fn cs_sky(@builtin(global_invocation_id) id: vec3u) {
    if id.x >= arrayLength(&eval_directions) {
        return;
    }
    eval_colours[id.x] = vec4f(sky(eval_directions[id.x].xyz, eval_params.sun.xyz), 1.0);
}
