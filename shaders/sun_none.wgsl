// No sun drawn by the scene's passes: the sky's own pixels hold it (the procedural
// formula, an image, a disc baked into the cube), or there is no sky.

fn sun_seen(d: vec3f) -> vec3f {
    return vec3f(0.0);
}

fn sun_reflected(n: vec3f, v: vec3f, f0: vec3f, roughness: f32) -> vec3f {
    return vec3f(0.0);
}
