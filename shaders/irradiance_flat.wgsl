// Diffuse light where there is no sky: the background all around, whose irradiance
// is pi times its radiance from every side.

fn irradiance(n: vec3f) -> vec3f {
    return PI * display_to_linear(frame.background.rgb);
}
