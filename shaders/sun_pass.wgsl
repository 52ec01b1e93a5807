// The sun pass: the physical sky's disc over the skybox, in one triangle around it at
// depth 1.0 (clip z = w, less-equal, no depth writes), so that the disc's integral runs
// for the pixels near the sun alone. Each pixel is the sky and the disc it sees.

struct SunVertex {
    @builtin(position) position: vec4f,
    @location(0) direction: vec3f,
};

@vertex
fn vs_sun(@location(0) corner: vec3f) -> SunVertex {
    let sun = sky_light[9].xyz;
    // The disc and three pixels beyond it (a pixel at the view's centre, the widest),
    // as a tangent on the plane one unit towards the sun; the triangle's corners lie
    // twice that from its centre, so its sides touch that circle.
    let reach = tan(min(sun_angular_radius + 3.0 * frame.pixel_angle, 0.5));
    let direction = sun + reach * (plane_basis(sun) * corner.xy);
    let clip = frame.sky_view_proj * vec4f(direction, 1.0);
    var out: SunVertex;
    out.position = vec4f(clip.x, clip.y, clip.w, clip.w);  // on the far plane, as the sky
    out.direction = direction;
    return out;
}

@fragment
fn fs_sun(in: SunVertex) -> @location(0) vec4f {
    let d = normalize(in.direction);
    let sun = sun_seen(d);  // derivatives first, in uniform control flow
    return vec4f(written(environment(d) + sun), 1.0);
}
