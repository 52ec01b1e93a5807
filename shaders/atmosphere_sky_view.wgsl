// The sky-view LUT (Hillaire 2020, section 5): the radiance of every view direction
// around the eye, over the direction's angle from the zenith and its azimuth from the
// sun's. The sky is symmetric about the vertical plane through the sun, so azimuths
// 0 .. pi cover it. A moved sun marches these texels (far fewer than the cube's) and the
// cube is filled from them by lookup (atmosphere_sky_fill). Joined after
// atmosphere_view and what it is joined after.
//
// Its coordinates (u, v) in [0, 1]^2 (docs/formulas.md, "The sky-view LUT"):
//   u = sin(phi / 2), phi the azimuth from the sun's: cos(phi) = 1 - 2 u^2;
//   v = (1 - sqrt(1 - theta / theta_h)) / 2 above the horizon (theta_h, the horizon's
//   angle from the zenith, at v = 1/2), (1 + sqrt((theta - theta_h) / (pi - theta_h))) / 2
//   below it: quadratic towards the horizon on both sides, so that the horizon's texel
//   rows span ever less angle as the LUT grows, and no texel holds both ground and sky.

@group(0) @binding(2) var sky_view_out: texture_storage_2d<rgba16float, write>;

// The horizon's angle from the zenith at the eye (the ground's tangent, beyond pi / 2).
fn horizon_zenith_angle() -> f32 {
    return acos(clamp(horizon_cosine(atmosphere.altitude), -1.0, 1.0));
}

// The unit horizontal direction of the sun's azimuth (x, z), and its left-hand normal.
fn sun_azimuth_frame() -> mat2x2f {
    let s = atmosphere.sun_direction;
    let flat_length = length(s.xz);
    // A sun at the zenith has no azimuth: any frame serves, the sky is symmetric.
    let along = select(vec2f(0.0, -1.0), s.xz / flat_length, flat_length > 1e-6);
    return mat2x2f(along, vec2f(-along.y, along.x));
}

fn sky_view_uv(d: vec3f, frame: mat2x2f, theta_h: f32) -> vec2f {
    let flat_length = length(d.xz);
    let flat = select(frame[0], d.xz / flat_length, flat_length > 1e-6);
    let u = clamp(0.5 * length(flat - frame[0]), 0.0, 1.0);
    // The angle from the zenith by atan2: acos loses it near the zenith in float32.
    let theta = atan2(flat_length, d.y);
    var v: f32;
    if theta < theta_h {
        v = 0.5 * (1.0 - sqrt(max(1.0 - theta / theta_h, 0.0)));
    } else {
        v = 0.5 * (1.0 + sqrt(min((theta - theta_h) / (PI - theta_h), 1.0)));
    }
    return vec2f(u, v);
}

fn sky_view_direction(uv: vec2f, frame: mat2x2f, theta_h: f32) -> vec3f {
    var theta: f32;
    if uv.y < 0.5 {
        let c = 1.0 - 2.0 * uv.y;
        theta = theta_h * (1.0 - c * c);
    } else {
        let c = 2.0 * uv.y - 1.0;
        theta = theta_h + (PI - theta_h) * c * c;
    }
    let cos_phi = 1.0 - 2.0 * uv.x * uv.x;
    let sin_phi = 2.0 * uv.x * sqrt(max(1.0 - uv.x * uv.x, 0.0));
    let flat = frame[0] * cos_phi + frame[1] * sin_phi;
    return vec3f(sin(theta) * flat.x, cos(theta), sin(theta) * flat.y);
}

@compute @workgroup_size(8, 8, 1)
fn cs_sky_view(@builtin(global_invocation_id) id: vec3u) {
    let texel = id.xy + atmosphere.tile_origin;
    let size = textureDimensions(sky_view_out);
    if texel.x >= size.x || texel.y >= size.y {
        return;
    }
    let uv = (vec2f(texel) + 0.5) / vec2f(size);
    let d = sky_view_direction(uv, sun_azimuth_frame(), horizon_zenith_angle());
    let light = min(view_ray(d).light * atmosphere.sun_irradiance, vec3f(largest));
    textureStore(sky_view_out, texel, vec4f(light, 1.0));
}
