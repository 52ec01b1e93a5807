// No surface of the scene is diffuse: nothing is lit, and nothing is bound for it.

fn irradiance(n: vec3f) -> vec3f {
    return vec3f(0.0);
}
