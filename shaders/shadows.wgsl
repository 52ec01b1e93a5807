// The spheres' shadows where the sun lights a surface (docs/formulas.md, section 14.4):
// the share of the sun's disc each sphere leaves uncovered, two circles' overlap on the
// sky, and the share of the sky's light it leaves on the floor, its form factor. Joined
// with sun.wgsl (the disc's radius, circles_overlap) and sky_light.wgsl (the sun).

// Each sphere's centre (xyz) and radius (w), in instance order.
@group(0) @binding(2) var<storage, read> shadow_spheres: array<vec4f>;

// Sphere k seen from `p`: the unit direction to its centre and the sine of its angular
// radius (radius / distance), or w = 0 where `p` lies on (or in) it: its own side away
// from the sun is the cosine's, and the floor under it is hidden anyway.
fn sphere_from(p: vec3f, k: u32) -> vec4f {
    let sphere = shadow_spheres[k];
    let to = sphere.xyz - p;
    let d = length(to);
    return select(vec4f(to / d, sphere.w / d), vec4f(0.0), d <= sphere.w * 1.0001);
}

// The share of the sun's disc that no sphere hides from `p`.
fn sun_visibility(p: vec3f) -> f32 {
    let sun = sky_light[9].xyz;
    let r = sun_angular_radius;
    var seen = 1.0;
    for (var k = 0u; k < arrayLength(&shadow_spheres); k++) {
        let sphere = sphere_from(p, k);
        if sphere.w <= 0.0 {
            continue;
        }
        let beta = asin(min(sphere.w, 1.0));  // the sphere's angular radius from p
        let delta = angle_between(sphere.xyz, sun);
        if delta < beta + r {
            seen *= 1.0 - circles_overlap(r, beta, delta) / (PI * r * r);
        }
    }
    return clamp(seen, 0.0, 1.0);
}

// The share of the sky's irradiance on a surface at `p` of normal `n` that the spheres
// leave: each above its horizon takes its form factor cos(phi) (radius / d)^2, exact for
// a sky of one radiance.
fn sky_visibility(p: vec3f, n: vec3f) -> f32 {
    var seen = 1.0;
    for (var k = 0u; k < arrayLength(&shadow_spheres); k++) {
        let sphere = sphere_from(p, k);
        let cosine = dot(n, sphere.xyz);
        if sphere.w > 0.0 && cosine > 0.0 {
            seen *= 1.0 - min(cosine * sphere.w * sphere.w, 1.0);
        }
    }
    return seen;
}
