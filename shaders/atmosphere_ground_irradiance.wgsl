// The ground's irradiance LUT: the sky's light falling on the ground (altitude 0) per
// unit sun irradiance, E_sky(mu_s) = integral over the upper hemisphere of L(w) cos(w),
// for the sun at cosine mu_s there. L is the bake's own in-scattered radiance
// (atmosphere_march: single scattering, and the multiple-scattering LUT's term where it
// is built), marched from the ground in ground_steps steps. The quadrature: with
// x = mu^2, mu dmu = dx / 2, so E = pi x the mean of L over x in [0, 1] and the azimuth
// from the sun in [0, pi] (the sky is symmetric about the sun's vertical plane): the
// midpoints of ground_rows values of x by ground_azimuths azimuths. One row of N texels,
// mu_s = -1 at the first texel's centre and 1 at the last's. Independent of where the
// sun is (mu_s is its axis): built once. Joined after atmosphere, atmosphere_multiple or
// atmosphere_single, and atmosphere_march.

override ground_steps: u32 = 16u;
override ground_rows: u32 = 32u;
override ground_azimuths: u32 = 16u;

@group(0) @binding(2) var lut_out: texture_storage_2d<rgba16float, write>;

@compute @workgroup_size(8, 8, 1)
fn cs_ground_irradiance(@builtin(global_invocation_id) id: vec3u) {
    let texel = id.xy + atmosphere.tile_origin;
    let size = textureDimensions(lut_out);
    if texel.x >= size.x || texel.y >= size.y {
        return;
    }
    let n = f32(size.x);
    let mu_s = clamp(2.0 * unit_from_texel((f32(texel.x) + 0.5) / n, n) - 1.0, -1.0, 1.0);
    let sun = vec3f(sqrt(max(1.0 - mu_s * mu_s, 0.0)), mu_s, 0.0);
    let start = vec3f(0.0, atmosphere.planet_radius, 0.0);
    var sum = vec3f(0.0);
    for (var i = 0u; i < ground_rows; i++) {
        let x = (f32(i) + 0.5) / f32(ground_rows);
        let mu = sqrt(x);
        let side = sqrt(1.0 - x);
        let t_max = distance_to_top(0.0, mu);
        for (var j = 0u; j < ground_azimuths; j++) {
            let phi = PI * (f32(j) + 0.5) / f32(ground_azimuths);
            let d = vec3f(side * cos(phi), mu, side * sin(phi));
            sum += march_ray(0.0, mu, start, d, sun, t_max, ground_steps).light;
        }
    }
    let irradiance = PI * sum / f32(ground_rows * ground_azimuths);
    textureStore(lut_out, texel, vec4f(irradiance, 1.0));
}
