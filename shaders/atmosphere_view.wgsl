// The atmosphere's view ray, shared by the cube's bake (atmosphere_sky) and the sky-view
// LUT (atmosphere_sky_view): each ray marched in view_steps quadratically spaced segments
// (atmosphere_march), lit by the sun through the transmittance LUT, plus the
// multiple-scattering term where it is built and the ground where the ray meets it (lit
// by the sun and the sky); and the sun as a light of its own. Joined after atmosphere,
// atmosphere_multiple or atmosphere_single, atmosphere_ground_lit or
// atmosphere_ground_black, and atmosphere_march.

override view_steps: u32 = 32u;
override sun_disc: bool = true;  // the model has a sun: its light is written
override largest: f32 = 65504.0;  // what the cube's format holds (half floats: 65504)

struct ViewRay {
    light: vec3f,    // radiance towards the eye, per unit sun irradiance
    through: vec3f,  // the transmittance from the eye to the ray's end
    ground: bool,    // true: the ray ends on the ground
};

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
    let march = march_ray(h, mu, start, d, sun, t_max, view_steps);
    var light = march.light;
    let through = march.through;
    if ground && a.ground_albedo > 0.0 {
        // The ground lit by the sun and by the sky (Bruneton's and Hillaire's ground):
        // albedo / pi (T_sun(mu_g) max(mu_g, 0) + E_sky(mu_g)), seen through the air.
        let mu_ground = clamp(dot(normalize(start + t_max * d), sun), -1.0, 1.0);
        let sun_lit = transmittance_to_top(0.0, mu_ground) * max(mu_ground, 0.0);
        light += through * (sun_lit + sky_irradiance(mu_ground)) * a.ground_albedo / PI;
    }
    return ViewRay(light, through, ground);
}

// The sun as a light of its own, for the irradiance (irradiance.wgsl takes the disc out
// of its harmonics and adds this back exactly): its direction, and its irradiance through
// the air towards it where its disc is drawn and seen (else 0).
@group(0) @binding(10) var<storage, read_write> sun_light: array<vec4f, 2>;

fn write_sun_light() {
    let a = atmosphere;
    var light = vec3f(0.0);
    if sun_disc {
        let ray = view_ray(a.sun_direction);
        light = select(ray.through * a.sun_irradiance, vec3f(0.0), ray.ground);
    }
    sun_light[0] = vec4f(a.sun_direction, 0.0);
    sun_light[1] = vec4f(light, 0.0);
}
