// A view ray's march through the atmosphere, shared by the sky's bake and the ground's
// irradiance LUT: quadratically spaced segments (Hillaire 2020's integration), each lit
// by the sun through the transmittance LUT plus the multiple-scattering term where it is
// built, split where the ray enters and leaves the planet's shadow. The sun is an
// argument: the bake's is the model's, the LUT's each texel's own. Joined after
// atmosphere and atmosphere_multiple or atmosphere_single.

// The light gathered so far along a view ray, and the transmittance to where it is.
struct March {
    light: vec3f,
    through: vec3f,
};

// March one piece [t0, t0 + span] of the ray from (h, mu) at `start` along d, towards
// the unit `sun`.
fn march_piece(so_far: March, h: f32, mu: f32, start: vec3f, d: vec3f, sun: vec3f, t0: f32, span: f32, steps: u32) -> March {
    let a = atmosphere;
    let nu = dot(d, sun);
    let rayleigh = rayleigh_phase(nu);
    let mie = mie_phase(nu);
    var m = so_far;
    for (var i = 0u; i < steps; i++) {
        let e0 = t0 + march_edge(i, steps, span);
        let e1 = t0 + march_edge(i + 1u, steps, span);
        let t = 0.5 * (e0 + e1);
        let dt = e1 - e0;
        let h_t = altitude_along(h, mu, t);
        let mu_s = clamp(dot(start + t * d, sun) / (a.planet_radius + h_t), -1.0, 1.0);
        let air = medium_at(h_t);
        let single = (air.rayleigh * rayleigh + air.mie * mie) * transmittance_to_top(h_t, mu_s);
        let s = single + (air.rayleigh + air.mie) * multiple_light(h_t, mu_s);
        m.light += m.through * segment_light(s, air.extinction, dt);
        m.through *= exp(-air.extinction * dt);
    }
    return m;
}

// Where the ray from `start` (altitude h) along d is in the planet's shadow: within R of
// the axis through the planet's centre along the sun, on its far side. An interval (x, y)
// of t, empty when x >= y. |start|^2 - R^2 is formed as h (2R + h); the roots as q / a
// and c / q, so neither cancels.
fn shadow_interval(start: vec3f, h: f32, d: vec3f, sun: vec3f) -> vec2f {
    let os = dot(start, sun);
    let ds = dot(d, sun);
    let a = max(1.0 - ds * ds, 1e-12);
    let b = 2.0 * (dot(start, d) - os * ds);
    let c = above_ground(h) - os * os;
    let disc = b * b - 4.0 * a * c;
    if disc <= 0.0 {
        return vec2f(1.0, 0.0);
    }
    let q = -0.5 * (b + select(-1.0, 1.0, b >= 0.0) * sqrt(disc));
    var t0 = q / a;
    var t1 = t0;
    if q != 0.0 {
        t1 = c / q;
    }
    var inside = vec2f(min(t0, t1), max(t0, t1));
    // Behind the planet: os + t ds < 0.
    if ds > 0.0 {
        inside.y = min(inside.y, -os / ds);
    } else if ds < 0.0 {
        inside.x = max(inside.x, -os / ds);
    } else if os >= 0.0 {
        return vec2f(1.0, 0.0);
    }
    return inside;
}

// The ray from `start` (altitude h, cosine mu) along d over [0, t_max], in `steps`
// steps: in up to three pieces, lit, in the planet's shadow, lit again, each with its
// own quadratic steps, so a segment never straddles the shadow's edge, where a midpoint
// sample would be all lit or all dark (the sun below the horizon).
fn march_ray(h: f32, mu: f32, start: vec3f, d: vec3f, sun: vec3f, t_max: f32, steps: u32) -> March {
    let shade = clamp(shadow_interval(start, h, d, sun), vec2f(0.0), vec2f(t_max));
    var edges = array<f32, 4>(0.0, t_max, t_max, t_max);
    var pieces = 1u;
    if shade.y > shade.x {
        edges = array<f32, 4>(0.0, shade.x, shade.y, t_max);
        pieces = 3u;
    }
    var march = March(vec3f(0.0), vec3f(1.0));
    let shadow_steps = max(steps / 4u, 1u);
    let lit_length = max(t_max - (shade.y - shade.x) * f32(pieces == 3u), 1e-6);
    for (var k = 0u; k < pieces; k++) {
        let span = edges[k + 1u] - edges[k];
        if span <= 0.0 {
            continue;
        }
        var n = steps;
        if pieces == 3u && k == 1u {
            n = shadow_steps;
        } else if pieces == 3u {  // the lit pieces share the rest by their lengths
            let share = f32(steps - shadow_steps) * span / lit_length;
            n = max(u32(round(share)), 1u);
        }
        march = march_piece(march, h, mu, start, d, sun, edges[k], span, n);
    }
    return march;
}
