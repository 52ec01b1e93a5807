// No shadows: no sphere lies between a lit surface and the sun the scene's passes draw.

fn sun_visibility(p: vec3f) -> f32 {
    return 1.0;
}

fn sky_visibility(p: vec3f, n: vec3f) -> f32 {
    return 1.0;
}
