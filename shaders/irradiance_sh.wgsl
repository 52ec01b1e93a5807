// Diffuse light from the sky: its irradiance E(n) as order-2 spherical harmonics
// (Ramamoorthi and Hanrahan 2001), computed from the cube on the GPU
// (shaders/irradiance.wgsl) and kept with each band's cosine-lobe factor applied,
// so E(n) is the basis evaluated at n against these nine colours, plus the sun's own
// irradiance, kept out of them: its light times the cosine towards it (exact).

// The sky's part of E(n): the harmonics alone.
fn irradiance_sky(n: vec3f) -> vec3f {
    let c = sky_light;  // sky_light.wgsl
    var e = c[0].rgb * 0.282095;
    e += (c[1].rgb * n.y + c[2].rgb * n.z + c[3].rgb * n.x) * 0.488603;
    e += (c[4].rgb * (n.x * n.y) + c[5].rgb * (n.y * n.z) + c[7].rgb * (n.x * n.z)) * 1.092548;
    e += c[6].rgb * (0.315392 * (3.0 * n.z * n.z - 1.0));
    e += c[8].rgb * (0.546274 * (n.x * n.x - n.y * n.y));
    return max(e, vec3f(0.0));
}

// The sun's part: its light times the cosine towards it (exact for a disc wholly above
// the surface's horizon).
fn irradiance_sun(n: vec3f) -> vec3f {
    return sky_light[10].rgb * max(dot(n, sky_light[9].xyz), 0.0);
}

fn irradiance(n: vec3f) -> vec3f {
    return irradiance_sky(n) + irradiance_sun(n);
}

// The sky's mean radiance over every direction, the sun's drawn disc out: band 0 (stored
// with its lobe factor pi) times Y00 / pi, 0.282095 / pi.
fn sky_mean_radiance() -> vec3f {
    return sky_light[0].rgb * 0.0897936273;
}
