// The environment evaluated exactly per pixel: the reference for the cube map.

fn environment(direction: vec3f) -> vec3f {
    let d = normalize(direction);
    let sun = frame.sun.xyz;
    // Derivatives in every case: the sky is called where control flow is uniform.
    let s = dot(d, sun);
    let width = fwidth(s);
    if sun_coverage {
        // A straight edge across the pixel: its share ramps from 0 to 1 over the
        // footprint's extent along the cosine's gradient.
        // Beside a discarded neighbour (the ray-cast sphere's rim) the width is not a
        // number: the step, as without coverage.
        let usable = width > 0.0 && width < 1.0;
        let share = clamp((s - SUN_DISC_COS) / max(width, 1e-7) + 0.5, 0.0, 1.0);
        return display_to_linear(sky_covered(d, sun, select(f32(s > SUN_DISC_COS), share, usable)));
    }
    return display_to_linear(sky(d, sun));
}

// No mips here: a rough metal reflects the same as a mirror (the plan refuses rough
// metals under the analytic sky).
fn environment_rough(direction: vec3f, roughness: f32, finest: f32) -> vec3f {
    return environment(direction);
}
