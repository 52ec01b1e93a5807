// Diffuse light where there is no sky: the background all around, whose irradiance
// is pi times its radiance from every side.

fn irradiance_sky(n: vec3f) -> vec3f {
    return PI * display_to_linear(frame.background.rgb);
}

fn irradiance_sun(n: vec3f) -> vec3f {
    return vec3f(0.0);
}

fn irradiance(n: vec3f) -> vec3f {
    return irradiance_sky(n);
}

fn sky_mean_radiance() -> vec3f {
    return display_to_linear(frame.background.rgb);
}
