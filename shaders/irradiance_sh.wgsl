// Diffuse light from the sky: its irradiance E(n) as order-2 spherical harmonics
// (Ramamoorthi and Hanrahan 2001), computed from the cube on the GPU
// (shaders/irradiance.wgsl) and kept with each band's cosine-lobe factor applied,
// so E(n) is the basis evaluated at n against these nine colours, plus the sun's own
// irradiance, kept out of them: its light times the cosine towards it (exact).

fn irradiance(n: vec3f) -> vec3f {
    let c = sky_light;  // sky_light.wgsl
    var e = c[0].rgb * 0.282095;
    e += (c[1].rgb * n.y + c[2].rgb * n.z + c[3].rgb * n.x) * 0.488603;
    e += (c[4].rgb * (n.x * n.y) + c[5].rgb * (n.y * n.z) + c[7].rgb * (n.x * n.z)) * 1.092548;
    e += c[6].rgb * (0.315392 * (3.0 * n.z * n.z - 1.0));
    e += c[8].rgb * (0.546274 * (n.x * n.x - n.y * n.y));
    return max(e, vec3f(0.0)) + c[10].rgb * max(dot(n, c[9].xyz), 0.0);
}
