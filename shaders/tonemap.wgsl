// The tone-map pass of an HDR sky's frame: the scene, drawn in linear float colour,
// scaled by the exposure and mapped into [0, 1] (docs/formulas.md, section 10).

override exposure: f32 = 1.0;
override tone_operator: u32 = 0u;  // 0: ACES (Narkowicz's fit), 1: Reinhard

@group(0) @binding(0) var scene_colour: texture_2d<f32>;

@vertex
fn vs_tone_map(@builtin(vertex_index) index: u32) -> @builtin(position) vec4f {
    // One triangle covering the whole target: (-1, -1), (3, -1), (-1, 3).
    let corner = vec2f(f32((index << 1u) & 2u), f32(index & 2u));
    return vec4f(corner * 2.0 - 1.0, 0.0, 1.0);
}

fn aces(x: vec3f) -> vec3f {
    return clamp((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14), vec3f(0.0), vec3f(1.0));
}

fn reinhard(x: vec3f) -> vec3f {
    return x / (vec3f(1.0) + x);
}

@fragment
fn fs_tone_map(@builtin(position) position: vec4f) -> @location(0) vec4f {
    let linear = textureLoad(scene_colour, vec2i(position.xy), 0).rgb * exposure;
    return vec4f(select(aces(linear), reinhard(linear), tone_operator == 1u), 1.0);
}
