// The output passes' vertex stage: one triangle covering the whole target, (-1, -1),
// (3, -1), (-1, 3), from the vertex index alone (no buffer).

@vertex
fn vs_fullscreen(@builtin(vertex_index) index: u32) -> @builtin(position) vec4f {
    let corner = vec2f(f32((index << 1u) & 2u), f32(index & 2u));
    return vec4f(corner * 2.0 - 1.0, 0.0, 1.0);
}
