// Single scattering only: no multiple-scattering LUT is built, and nothing is bound for it.

fn multiple_light(h: f32, mu_s: f32) -> vec3f {
    return vec3f(0.0);
}
