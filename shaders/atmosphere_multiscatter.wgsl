// The multiple-scattering LUT (Hillaire 2020, section 5.5): at altitude h with the sun at
// cosine mu_s, the light of the second and higher orders arriving at a point, Psi =
// L2 / (1 - f_ms), from the second order L2 and the transfer f_ms gathered over
// MULTISCATTER_DIRECTIONS directions, each marched in multiscatter_steps steps, with an
// isotropic phase. Built only for a scene asking for "multiple"; independent of where
// the sun is (mu_s is the LUT's axis), so kept when the sun moves.

override multiscatter_steps: u32 = 20u;
const SQRT_DIRECTIONS: u32 = 8u;

@group(0) @binding(2) var lut_out: texture_storage_2d<rgba16float, write>;

struct Gathered {
    light: vec3f,     // second-order light towards the point, per unit phase
    transfer: vec3f,  // the share of light scattered once more on the way
};

fn gather(h: f32, mu_s: f32, d: vec3f) -> Gathered {
    let a = atmosphere;
    let mu = d.y;
    let ground = hits_ground(h, mu);
    var t_max = distance_to_top(h, mu);
    if ground {
        t_max = distance_to_ground(h, mu);
    }
    let sun = vec3f(sqrt(max(1.0 - mu_s * mu_s, 0.0)), mu_s, 0.0);
    let r = a.planet_radius + h;
    var through = vec3f(1.0);
    var g = Gathered(vec3f(0.0), vec3f(0.0));
    for (var i = 0u; i < multiscatter_steps; i++) {
        let t0 = march_edge(i, multiscatter_steps, t_max);
        let t1 = march_edge(i + 1u, multiscatter_steps, t_max);
        let t = 0.5 * (t0 + t1);
        let dt = t1 - t0;
        let h_t = altitude_along(h, mu, t);
        let p = vec3f(0.0, r, 0.0) + t * d;
        let mu_s_t = dot(p, sun) / (a.planet_radius + h_t);
        let m = medium_at(h_t);
        let scattering = m.rayleigh + m.mie;
        let lit = transmittance_to_top(h_t, mu_s_t) * scattering / (4.0 * PI);
        g.light += through * segment_light(lit, m.extinction, dt);
        g.transfer += through * segment_light(scattering, m.extinction, dt);
        through *= exp(-m.extinction * dt);
    }
    if ground && a.ground_albedo > 0.0 {
        let p = vec3f(0.0, r, 0.0) + t_max * d;
        let mu_ground = dot(normalize(p), sun);
        let lit = transmittance_to_top(0.0, mu_ground) * max(mu_ground, 0.0);
        g.light += through * lit * a.ground_albedo / PI;
    }
    return g;
}

@compute @workgroup_size(8, 8, 1)
fn cs_multiscatter(@builtin(global_invocation_id) id: vec3u) {
    let texel = id.xy + atmosphere.tile_origin;
    let size = textureDimensions(lut_out);
    if texel.x >= size.x || texel.y >= size.y {
        return;
    }
    let mu_s = (f32(texel.x) + 0.5) / f32(size.x) * 2.0 - 1.0;
    let h = (f32(texel.y) + 0.5) / f32(size.y) * atmosphere.atmosphere_height;
    var second = vec3f(0.0);
    var transfer = vec3f(0.0);
    let weight = 1.0 / f32(SQRT_DIRECTIONS * SQRT_DIRECTIONS);  // (4 pi / N) * (1 / 4 pi)
    for (var i = 0u; i < SQRT_DIRECTIONS; i++) {
        for (var j = 0u; j < SQRT_DIRECTIONS; j++) {
            let theta = 2.0 * PI * (f32(i) + 0.5) / f32(SQRT_DIRECTIONS);
            let cos_phi = 1.0 - 2.0 * (f32(j) + 0.5) / f32(SQRT_DIRECTIONS);
            let sin_phi = sqrt(max(1.0 - cos_phi * cos_phi, 0.0));
            let d = vec3f(cos(theta) * sin_phi, cos_phi, sin(theta) * sin_phi);
            let g = gather(h, mu_s, d);
            second += g.light * weight;
            transfer += g.transfer * weight;
        }
    }
    let psi = second / max(vec3f(1.0) - transfer, vec3f(1e-3));
    textureStore(lut_out, texel, vec4f(psi, 1.0));
}
