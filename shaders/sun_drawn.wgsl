// The physical sky's sun drawn per pixel from the sky's light (sky_light.wgsl), joined
// after sun.wgsl: the disc where the sky is seen, and its light on the metals.

// The cosine from the zenith (d.y) below which a view ray meets the planet, from the
// eye's altitude: the disc sets behind the ground there.
override horizon_cos: f32 = 0.0;

fn sun_seen(d: vec3f) -> vec3f {
    // The neighbours' directions, taken while every fragment of the quad still runs.
    let dx = dpdx(d);
    let dy = dpdy(d);
    let light = select(sky_light[10].rgb, vec3f(0.0), d.y < horizon_cos);
    return sun_disc_radiance(d, dx, dy, sky_light[9].xyz, light);
}

fn sun_reflected(n: vec3f, v: vec3f, f0: vec3f, roughness: f32) -> vec3f {
    return sun_specular(n, v, f0, roughness, sky_light[9].xyz, sky_light[10].rgb);
}
