// The atmosphere's sky baked into the cube's faces: each texel's view ray marched in
// view_steps quadratically spaced segments (Hillaire 2020's integration), lit by the sun
// through the transmittance LUT, plus the multiple-scattering term where it is built,
// the ground where the ray meets it, and the sun's disc. Joined after cube_grid,
// storage_out, atmosphere and atmosphere_multiple or atmosphere_single.

override view_steps: u32 = 32u;
override sun_disc: bool = true;
override largest: f32 = 65504.0;  // what the cube's format holds (half floats: 65504)
// Subsamples a texel side when counting the disc's share: enough that the disc's radius
// spans 16 of them, so its energy is right to about 1 % at any face size.
const DISC_SAMPLES_PER_RADIUS: f32 = 16.0;
const MAX_DISC_SUBSAMPLES: u32 = 256u;

struct ViewRay {
    light: vec3f,    // radiance towards the eye, per unit sun irradiance
    through: vec3f,  // the transmittance from the eye to the ray's end
    ground: bool,    // true: the ray ends on the ground
};

// The light gathered so far along a view ray, and the transmittance to where it is.
struct March {
    light: vec3f,
    through: vec3f,
};

// March one piece [t0, t0 + span] of the ray from (h, mu) at `start` along d.
fn march_piece(so_far: March, h: f32, mu: f32, start: vec3f, d: vec3f, t0: f32, span: f32, steps: u32) -> March {
    let a = atmosphere;
    let sun = a.sun_direction;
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

fn view_ray(d: vec3f) -> ViewRay {
    let a = atmosphere;
    let sun = a.sun_direction;
    var h = a.altitude;
    var mu = d.y;
    var start = vec3f(0.0, a.planet_radius + h, 0.0);
    if h > a.atmosphere_height {
        // From space: the ray enters the top of the atmosphere, or passes it by.
        let r = a.planet_radius + h;
        let c = -below_top(h);  // r^2 - top^2, from the difference
        let disc = (r * mu) * (r * mu) - c;
        if mu >= 0.0 || disc < 0.0 {
            return ViewRay(vec3f(0.0), vec3f(1.0), false);
        }
        let t_in = c / (-r * mu + sqrt(disc));
        let top = a.planet_radius + a.atmosphere_height;
        mu = clamp((r * mu + t_in) / top, -1.0, 1.0);
        start = start + t_in * d;
        h = a.atmosphere_height;
    }
    let ground = hits_ground(h, mu);
    var t_max = distance_to_top(h, mu);
    if ground {
        t_max = distance_to_ground(h, mu);
    }
    // The ray is marched in up to three pieces, lit, in the planet's shadow, lit again,
    // each with its own quadratic steps: a segment never straddles the shadow's edge,
    // where a midpoint sample would be all lit or all dark (the sun below the horizon).
    let shade = clamp(shadow_interval(start, h, d, sun), vec2f(0.0), vec2f(t_max));
    var edges = array<f32, 4>(0.0, t_max, t_max, t_max);
    var pieces = 1u;
    if shade.y > shade.x {
        edges = array<f32, 4>(0.0, shade.x, shade.y, t_max);
        pieces = 3u;
    }
    var march = March(vec3f(0.0), vec3f(1.0));
    let shadow_steps = max(view_steps / 4u, 1u);
    let lit_length = max(t_max - (shade.y - shade.x) * f32(pieces == 3u), 1e-6);
    for (var k = 0u; k < pieces; k++) {
        let span = edges[k + 1u] - edges[k];
        if span <= 0.0 {
            continue;
        }
        var steps = view_steps;
        if pieces == 3u && k == 1u {
            steps = shadow_steps;
        } else if pieces == 3u {  // the lit pieces share the rest by their lengths
            let share = f32(view_steps - shadow_steps) * span / lit_length;
            steps = max(u32(round(share)), 1u);
        }
        march = march_piece(march, h, mu, start, d, edges[k], span, steps);
    }
    var light = march.light;
    let through = march.through;
    if ground && a.ground_albedo > 0.0 {
        let mu_ground = dot(normalize(start + t_max * d), sun);
        let lit = transmittance_to_top(0.0, mu_ground) * max(mu_ground, 0.0);
        light += through * lit * a.ground_albedo / PI;
    }
    return ViewRay(light, through, ground);
}

// The sine of the angle between two unit vectors, from their cross product: near the
// sun the cosine is within float32's rounding of 1 (0.99998907 at its rim).
fn sine_between(a: vec3f, b: vec3f) -> f32 {
    return length(cross(a, b));
}

// The sun disc's share of the texel, counted on n^2 points of its square.
fn disc_share(grid: TexelGrid, face: u32) -> f32 {
    let sun = atmosphere.sun_direction;
    let rim = sin(atmosphere.sun_angular_radius);
    let step = 2.0 / f32(params.size);
    let wanted = ceil(DISC_SAMPLES_PER_RADIUS * step / atmosphere.sun_angular_radius);
    let n = clamp(u32(wanted), 16u, MAX_DISC_SUBSAMPLES);
    var inside = 0u;
    for (var i = 0u; i < n; i++) {
        for (var j = 0u; j < n; j++) {
            let k = (vec2f(f32(i), f32(j)) + 0.5) / f32(n) - 0.5;
            let p = normalize(face_direction(face, grid.s + k.x * step, grid.t + k.y * step));
            let near = dot(p, sun) > 0.0 && sine_between(p, sun) < rim;
            inside += select(0u, 1u, near);
        }
    }
    return f32(inside) / f32(n * n);
}

fn texel_radiance(grid: TexelGrid, face: u32) -> vec3f {
    let a = atmosphere;
    let d = normalize(face_direction(face, grid.s, grid.t));
    let ray = view_ray(d);
    var light = ray.light * a.sun_irradiance;
    if sun_disc && !ray.ground {
        // The texel's points lie within sqrt(2) / N (its half-diagonal) of its centre.
        let reach = a.sun_angular_radius + 1.01 * sqrt(2.0) / f32(params.size);
        let sun = a.sun_direction;
        if dot(d, sun) > 0.0 && sine_between(d, sun) < sin(min(reach, 1.5)) {
            // The disc's radiance: its irradiance over its solid angle 4 pi sin^2(alpha / 2).
            let half = sin(0.5 * a.sun_angular_radius);
            let radiance = a.sun_irradiance / (4.0 * PI * half * half);
            light += ray.through * radiance * disc_share(grid, face);
        }
    }
    return min(light, vec3f(largest));
}

@compute @workgroup_size(8, 8, 1)
fn cs_atmosphere(@builtin(global_invocation_id) id: vec3u) {
    let texel = vec3u(id.xy + atmosphere.tile_origin, id.z);
    if !in_face(texel) {
        return;
    }
    let grid = texel_grid(texel);
    for (var face = 0u; face < 6u; face++) {
        textureStore(faces_out, texel.xy, face, vec4f(stored(texel_radiance(grid, face)), 1.0));
    }
}
