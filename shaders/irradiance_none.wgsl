// No surface of the scene is diffuse: nothing is lit, and nothing is bound for it.

fn irradiance_sky(n: vec3f) -> vec3f {
    return vec3f(0.0);
}

fn irradiance_sun(n: vec3f) -> vec3f {
    return vec3f(0.0);
}

fn irradiance(n: vec3f) -> vec3f {
    return vec3f(0.0);
}

fn sky_mean_radiance() -> vec3f {
    return vec3f(0.0);
}
