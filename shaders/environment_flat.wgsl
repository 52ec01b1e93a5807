// No sky: reflections (and the background) show one flat colour; nothing is bound.

fn environment(direction: vec3f) -> vec3f {
    return display_to_linear(frame.background.rgb);
}

// No mips here: a rough metal reflects the same as a mirror (the plan refuses rough
// metals under the analytic sky).
fn environment_rough(direction: vec3f, roughness: f32, finest: f32) -> vec3f {
    return environment(direction);
}
