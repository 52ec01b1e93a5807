// A black ground (ground_albedo 0): no ground irradiance LUT is built, and nothing is
// bound for it.

fn sky_irradiance(mu_s: f32) -> vec3f {
    return vec3f(0.0);
}
