// The environment evaluated exactly per pixel: the reference for the cube map.

fn environment(direction: vec3f) -> vec3f {
    let d = normalize(direction);
    // Derivatives: the sky is called where control flow is uniform (the skybox, the floor).
    return sky_with_edge(d, fwidth(dot(d, frame.sun.xyz)));
}

// The sky at unit `d`, the sun's cosine changing by `width` across the pixel.
fn sky_with_edge(d: vec3f, width: f32) -> vec3f {
    let sun = frame.sun.xyz;
    let s = dot(d, sun);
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

// No mips here: a rough metal reflects the sky without the sun's covered edge (the plan
// refuses rough metals under the analytic sky; this keeps derivatives out of their branch).
fn environment_rough(direction: vec3f, roughness: f32, finest: f32) -> vec3f {
    return sky_with_edge(normalize(direction), 0.0);
}
