// No sky: reflections (and the background) show one flat colour; nothing is bound.

fn environment(direction: vec3f) -> vec3f {
    return frame.background.rgb;
}
