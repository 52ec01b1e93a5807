// A lit ground (ground_albedo > 0): the sky's irradiance on the ground per unit sun
// irradiance, for the sun at cosine mu_s there, from the ground's irradiance LUT
// (atmosphere_ground_irradiance), filtered between its texels.

@group(0) @binding(6) var ground_irradiance_lut: texture_2d<f32>;

fn sky_irradiance(mu_s: f32) -> vec3f {
    let n = f32(textureDimensions(ground_irradiance_lut).x);
    let u = texel_from_unit(clamp(0.5 * mu_s + 0.5, 0.0, 1.0), n);
    return textureSampleLevel(ground_irradiance_lut, lut_sampler, vec2f(u, 0.5), 0.0).rgb;
}
