// The atmosphere's sky baked into the cube's faces: each texel's view ray marched
// (atmosphere_view), and the sun's disc where the settings bake it. Joined after
// cube_grid, storage_out and atmosphere_view with what it is joined after.

// true: the disc is baked into the texels too; false: the cube holds the sky alone and the
// scene's passes draw the disc per pixel (sun.wgsl).
override disc_in_cube: bool = true;

// Subsamples a texel side when counting the disc's share on the texel: enough that its
// radius spans 16 of them; a smaller disc is counted on its own points (DISC_POINTS).
const DISC_SAMPLES_PER_RADIUS: f32 = 16.0;
// At most 64 x 64 of them: lavapipe ends an invocation's loops silently after 65,535
// iterations in all (256 x 256 lost a quarter of a disc), and six faces' marches of up
// to 4096 steps share that budget; a smaller disc is counted on its own points anyway.
const MAX_DISC_SUBSAMPLES: u32 = 64u;

// The sine of the angle between two unit vectors, from their cross product: near the
// sun the cosine is within float32's rounding of 1 (0.99998907 at its rim).
fn sine_between(a: vec3f, b: vec3f) -> f32 {
    return length(cross(a, b));
}

// The sun disc's share of the texel, counted on n^2 points of its square: right while
// the disc's radius spans enough of them (DISC_SAMPLES_PER_RADIUS).
fn disc_share_by_texel_points(grid: TexelGrid, face: u32, n: u32) -> f32 {
    let sun = atmosphere.sun_direction;
    let rim = sin(atmosphere.sun_angular_radius);
    let step = 2.0 / f32(params.size);
    // Each point weighs its solid angle, (1 + s^2 + t^2)^-3/2: the share is of the texel's
    // solid angle, not of its square (the two differ by up to 2 % across a face-64 texel).
    var inside = 0.0;
    var whole = 0.0;
    for (var i = 0u; i < n; i++) {
        for (var j = 0u; j < n; j++) {
            let k = (vec2f(f32(i), f32(j)) + 0.5) / f32(n) - 0.5;
            let q = face_direction(face, grid.s + k.x * step, grid.t + k.y * step);
            let r = inverseSqrt(dot(q, q));
            let p = q * r;
            let near = dot(p, sun) > 0.0 && sine_between(p, sun) < rim;
            whole += r * r * r;
            inside += select(0.0, r * r * r, near);
        }
    }
    return inside / whole;
}

// The face a direction lies on (its major axis; ties go to x, then y) and its texel there:
// every direction has exactly one, so points counted by texel are each counted once.
fn texel_of(d: vec3f) -> vec3u {
    let a = abs(d);
    var face = 4u;
    var st = vec2f(d.x, -d.y) / a.z;
    if a.x >= a.y && a.x >= a.z {
        face = 0u;
        st = vec2f(-d.z, -d.y) / a.x;
    } else if a.y >= a.z {
        face = 2u;
        st = vec2f(d.x, d.z) / a.y;
    }
    if face == 0u && d.x < 0.0 {
        face = 1u;
        st.x = -st.x;
    } else if face == 2u && d.y < 0.0 {
        face = 3u;
        st.y = -st.y;
    } else if face == 4u && d.z < 0.0 {
        face = 5u;
        st.x = -st.x;
    }
    let n = f32(params.size);
    let xy = clamp(floor((st + 1.0) * 0.5 * n), vec2f(0.0), vec2f(n - 1.0));
    return vec3u(u32(xy.x), u32(xy.y), face);
}

// The texel's solid angle: 2 x 2 Gauss points of the face's density (1 + s^2 + t^2)^-3/2,
// within 1e-4 of the closed form at face 16 and free of the closed form's cancellation
// in float32 at large faces.
fn texel_solid_angle(grid: TexelGrid) -> f32 {
    let step = 2.0 / f32(params.size);
    let g = step / (2.0 * sqrt(3.0));
    var sum = 0.0;
    for (var k = 0u; k < 4u; k++) {
        let s = grid.s + select(-g, g, (k & 1u) == 1u);
        let t = grid.t + select(-g, g, k >= 2u);
        let r = inverseSqrt(1.0 + s * s + t * t);
        sum += r * r * r;
    }
    return 0.25 * sum * step * step;
}

// A disc too small for the texel's points (their spacing beyond a 16th of its radius)
// is counted from its own side: DISC_POINTS points spread evenly over its solid angle
// (a Vogel spiral), each in exactly one texel, so however small the disc, the texels'
// shares add up to all of it. The share is then the texel's points' part of the disc's
// solid angle over the texel's.
const DISC_POINTS: u32 = 1024u;

fn disc_share_by_disc_points(id: vec3u, grid: TexelGrid) -> f32 {
    let sun = atmosphere.sun_direction;
    let helper = select(vec3f(1.0, 0.0, 0.0), vec3f(0.0, 1.0, 0.0), abs(sun.x) > 0.5);
    let u = normalize(cross(sun, helper));
    let v = cross(sun, u);
    let half = sin(0.5 * atmosphere.sun_angular_radius);
    let golden = PI * (3.0 - sqrt(5.0));
    var inside = 0u;
    for (var k = 0u; k < DISC_POINTS; k++) {
        // Uniform in solid angle: sin^2(theta / 2) = f sin^2(alpha / 2), f in (0, 1);
        // sin and cos of theta from the half angle keep tiny discs exact in float32.
        let sh = sqrt((f32(k) + 0.5) / f32(DISC_POINTS)) * half;
        let ch = sqrt(1.0 - sh * sh);
        let phi = golden * f32(k);
        let across = 2.0 * sh * ch;
        let p = (1.0 - 2.0 * sh * sh) * sun + across * (cos(phi) * u + sin(phi) * v);
        inside += select(0u, 1u, all(texel_of(p) == id));
    }
    let disc = 4.0 * PI * half * half;
    return f32(inside) / f32(DISC_POINTS) * disc / texel_solid_angle(grid);
}

fn disc_share(id: vec3u, grid: TexelGrid) -> f32 {
    let step = 2.0 / f32(params.size);
    let wanted = ceil(DISC_SAMPLES_PER_RADIUS * step / atmosphere.sun_angular_radius);
    if wanted > f32(MAX_DISC_SUBSAMPLES) {
        return disc_share_by_disc_points(id, grid);
    }
    return disc_share_by_texel_points(grid, id.z, clamp(u32(wanted), 16u, MAX_DISC_SUBSAMPLES));
}

fn texel_radiance(grid: TexelGrid, face: u32, id: vec2u) -> vec3f {
    let a = atmosphere;
    let d = normalize(face_direction(face, grid.s, grid.t));
    let ray = view_ray(d);
    var light = ray.light * a.sun_irradiance;
    if sun_disc && disc_in_cube && !ray.ground {
        // The texel's points lie within sqrt(2) / N (its half-diagonal) of its centre.
        let reach = a.sun_angular_radius + 1.01 * sqrt(2.0) / f32(params.size);
        let sun = a.sun_direction;
        if dot(d, sun) > 0.0 && sine_between(d, sun) < sin(min(reach, 1.5)) {
            // The disc's radiance: its irradiance over its solid angle 4 pi sin^2(alpha / 2).
            let half = sin(0.5 * a.sun_angular_radius);
            let radiance = a.sun_irradiance / (4.0 * PI * half * half);
            light += ray.through * radiance * disc_share(vec3u(id, face), grid);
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
    if all(texel == vec3u(0u)) {
        write_sun_light();
    }
    let grid = texel_grid(texel);
    for (var face = 0u; face < 6u; face++) {
        let radiance = texel_radiance(grid, face, texel.xy);
        textureStore(faces_out, texel.xy, face, vec4f(stored(radiance), 1.0));
    }
}
