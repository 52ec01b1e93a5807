// The atmosphere shared by its passes (transmittance LUT, multiple-scattering LUT, sky
// bake): the model's parameters, its densities and phase functions, and the geometry
// of rays on a planet's scale written so float32 holds it (docs/formulas.md, section 13).
// A point is kept as its altitude h above the ground, never as r - R: r^2 is about
// 4e13 m^2 on Earth, and its rounding (2.4e6 m^2) would swamp 2Rh near the ground.

struct Atmosphere {
    rayleigh_scattering: vec3f,   // per metre, at the ground
    rayleigh_scale_height: f32,
    ozone_absorption: vec3f,      // per metre, at the tent's peak
    planet_radius: f32,
    mie_scattering: f32,
    mie_extinction: f32,
    mie_scale_height: f32,
    mie_g: f32,
    atmosphere_height: f32,
    altitude: f32,                // the eye's, above the ground
    ground_albedo: f32,
    sun_irradiance: f32,
    sun_direction: vec3f,         // unit, towards the sun
    sun_angular_radius: f32,
    // The first texel of this dispatch: a long pass runs in tiles, each submitted on its
    // own (gpu/compute.py); (0, 0) for a pass dispatched whole.
    tile_origin: vec2u,
    reserved: vec2f,
};

@group(0) @binding(1) var<uniform> atmosphere: Atmosphere;

// The effects a scene asks for; one left out is folded away by the compiler.
override use_rayleigh: bool = true;
override use_mie: bool = true;
override use_ozone: bool = true;

const PI: f32 = 3.14159265358979;
const OZONE_PEAK: f32 = 25000.0;      // metres: the tent is 1 here
const OZONE_HALF_WIDTH: f32 = 15000.0; // and 0 at 10 and 40 km

// What a point at altitude h scatters and removes, per metre.
struct Medium {
    rayleigh: vec3f,   // scattering (Rayleigh has no absorption)
    mie: vec3f,        // scattering
    extinction: vec3f,
};

fn medium_at(h: f32) -> Medium {
    var m = Medium(vec3f(0.0), vec3f(0.0), vec3f(0.0));
    let a = atmosphere;
    if use_rayleigh {
        m.rayleigh = a.rayleigh_scattering * exp(-max(h, 0.0) / a.rayleigh_scale_height);
        m.extinction += m.rayleigh;
    }
    if use_mie {
        let density = exp(-max(h, 0.0) / a.mie_scale_height);
        m.mie = vec3f(a.mie_scattering * density);
        m.extinction += vec3f(a.mie_extinction * density);
    }
    if use_ozone {
        let tent = max(0.0, 1.0 - abs(h - OZONE_PEAK) / OZONE_HALF_WIDTH);
        m.extinction += a.ozone_absorption * tent;
    }
    return m;
}

fn rayleigh_phase(nu: f32) -> f32 {
    return 3.0 / (16.0 * PI) * (1.0 + nu * nu);
}

// Cornette-Shanks: Henyey-Greenstein's shape with Rayleigh's (1 + nu^2), normalised.
fn mie_phase(nu: f32) -> f32 {
    let g = atmosphere.mie_g;
    let k = 3.0 / (8.0 * PI) * (1.0 - g * g) / (2.0 + g * g);
    return k * (1.0 + nu * nu) / pow(max(1.0 + g * g - 2.0 * g * nu, 1e-6), 1.5);
}

// A ray from altitude h (radius r = R + h) whose direction makes cosine mu with the
// vertical. h (2R + h) = r^2 - R^2 and (H - h)(2R + H + h) = top^2 - r^2 are formed
// from the small differences, not from two large squares.
fn above_ground(h: f32) -> f32 {
    return h * (2.0 * atmosphere.planet_radius + h);
}

fn below_top(h: f32) -> f32 {
    let a = atmosphere;
    return (a.atmosphere_height - h) * (2.0 * a.planet_radius + a.atmosphere_height + h);
}

// The cosine of the horizon's direction seen from altitude h (the ground's tangent).
fn horizon_cosine(h: f32) -> f32 {
    return -sqrt(above_ground(h)) / (atmosphere.planet_radius + h);
}

fn hits_ground(h: f32, mu: f32) -> bool {
    return mu < horizon_cosine(h);
}

// The distance to the ground along a ray that hits it: the nearer root of
// t^2 + 2 r mu t + (r^2 - R^2), as c / (-b + sqrt(disc)) so that it does not cancel.
fn distance_to_ground(h: f32, mu: f32) -> f32 {
    let r = atmosphere.planet_radius + h;
    let c = above_ground(h);
    let disc = max((r * mu) * (r * mu) - c, 0.0);
    return c / max(-r * mu + sqrt(disc), 1e-30);
}

// The distance to the top of the atmosphere from a point inside it (h <= H).
fn distance_to_top(h: f32, mu: f32) -> f32 {
    let r = atmosphere.planet_radius + h;
    let c = max(below_top(h), 0.0);
    let root = sqrt((r * mu) * (r * mu) + c);
    if mu >= 0.0 {
        return c / max(r * mu + root, 1e-30);
    }
    return -r * mu + root;
}

// The altitude at distance t along the ray from (h, mu), without forming r(t) - R.
fn altitude_along(h: f32, mu: f32, t: f32) -> f32 {
    let a = atmosphere;
    let r = a.planet_radius + h;
    let lift = above_ground(h) + t * (t + 2.0 * r * mu);  // r(t)^2 - R^2
    let rt = sqrt(max(r * r + t * (t + 2.0 * r * mu), 0.0));
    return max(lift, 0.0) / (rt + a.planet_radius);
}

// The transmittance LUT's parametrisation (Bruneton 2017): x_mu from the distance to
// the top between its least and greatest at that altitude, x_r = rho / rho_top.
fn transmittance_uv(h: f32, mu: f32) -> vec2f {
    let a = atmosphere;
    let rho_top = sqrt(above_ground(a.atmosphere_height));
    let rho = sqrt(above_ground(h));
    let d = distance_to_top(h, mu);
    let d_min = a.atmosphere_height - h;
    let d_max = rho + rho_top;
    let x_mu = (d - d_min) / max(d_max - d_min, 1e-6);
    return vec2f(x_mu, rho / rho_top);
}

// Its inverse: (h, mu) of the unit coordinates (x_mu, x_r).
fn transmittance_ray(x: vec2f) -> vec2f {
    let a = atmosphere;
    let rho_top = sqrt(above_ground(a.atmosphere_height));
    let rho = rho_top * x.y;
    let R = a.planet_radius;
    let h = rho * rho / (sqrt(R * R + rho * rho) + R);
    let d_min = a.atmosphere_height - h;
    let d_max = rho + rho_top;
    let d = d_min + x.x * (d_max - d_min);
    var mu = 1.0;
    if d > 0.0 {
        mu = (below_top(h) - d * d) / (2.0 * (R + h) * d);
    }
    return vec2f(h, clamp(mu, -1.0, 1.0));
}

// A texel centre's unit coordinate and back: the LUT's first and last texels hold the
// ends of the range exactly, so a lookup never extrapolates.
fn unit_from_texel(u: f32, n: f32) -> f32 {
    return (u - 0.5 / n) / (1.0 - 1.0 / n);
}

fn texel_from_unit(x: f32, n: f32) -> f32 {
    return 0.5 / n + x * (1.0 - 1.0 / n);
}

// The quadratic spacing of a march's steps: segment i of n spans t_max ((i, i+1) / n)^2,
// fine where the air is densest along a ray leaving the ground.
fn march_edge(i: u32, n: u32, t_max: f32) -> f32 {
    let u = f32(i) / f32(n);
    return t_max * u * u;
}

// The transmittance LUT as the later passes read it (built by atmosphere_transmittance).
@group(0) @binding(3) var transmittance_lut: texture_2d<f32>;
@group(0) @binding(4) var lut_sampler: sampler;

// The share of the sun's disc above the horizon at altitude h: the area of the circular
// segment above the ground's tangent, for the disc's elevation above it (the sun's above
// the level plus the horizon's dip, atan(sqrt(h (2R + h)) / R), which keeps metres).
fn sun_share(h: f32, mu_s: f32) -> f32 {
    let dip = atan2(sqrt(above_ground(h)), atmosphere.planet_radius);
    let x = clamp((asin(clamp(mu_s, -1.0, 1.0)) + dip) / atmosphere.sun_angular_radius, -1.0, 1.0);
    return 1.0 - (acos(x) - x * sqrt(max(1.0 - x * x, 0.0))) / PI;
}

// The sunlight reaching altitude h with the sun at cosine mu_s: the transmittance to the
// top times the share of the sun's disc above the horizon. The disc (not a point) makes
// the terminator a ramp as wide as the sun, so a ray lying along it is not decided by
// float32's rounding; below the horizon the lookup takes the grazing ray's depth.
fn transmittance_to_top(h: f32, mu_s: f32) -> vec3f {
    let share = sun_share(h, mu_s);
    if share <= 0.0 {
        return vec3f(0.0);
    }
    let horizon = horizon_cosine(h);
    let mu = max(mu_s, horizon);
    let n = vec2f(textureDimensions(transmittance_lut));
    let x = transmittance_uv(h, mu);
    let uv = vec2f(texel_from_unit(x.x, n.x), texel_from_unit(x.y, n.y));
    return share * exp(-textureSampleLevel(transmittance_lut, lut_sampler, uv, 0.0).rgb);
}

// A segment's share of a march (Hillaire 2020, eq. 6's integration): the light
// scattered towards the eye over a segment of extinction sigma and length dt, seen
// through the segment itself, for in-scattering s per metre.
fn segment_light(s: vec3f, sigma: vec3f, dt: f32) -> vec3f {
    let through = exp(-sigma * dt);
    let thin = sigma * dt < vec3f(1e-4);
    return select((s - s * through) / max(sigma, vec3f(1e-30)), s * dt, thin);
}
