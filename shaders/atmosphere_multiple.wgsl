// Multiple scattering asked for: the light of the second and higher orders at a point,
// per unit sun irradiance, from the multiple-scattering LUT (atmosphere_multiscatter).

@group(0) @binding(5) var multiscatter_lut: texture_2d<f32>;

fn multiple_light(h: f32, mu_s: f32) -> vec3f {
    // The LUT's texel centres sit at mu_s = 2 (i + 0.5) / N - 1, h = H (j + 0.5) / N.
    let uv = vec2f(mu_s * 0.5 + 0.5, h / atmosphere.atmosphere_height);
    return textureSampleLevel(multiscatter_lut, lut_sampler, clamp(uv, vec2f(0.0), vec2f(1.0)), 0.0).rgb;
}
