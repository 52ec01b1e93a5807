// The transmittance LUT: the optical depth from a point to the top of the atmosphere, over
// (x_mu, x_r) (atmosphere.wgsl's transmittance_uv); a lookup takes exp(-depth) of the
// filtered depth, which is smooth where the transmittance itself falls by orders of
// magnitude across a texel near the horizon. It does not depend on the sun: built once
// for a scene, kept when the sun moves. Joined after atmosphere.wgsl.

override transmittance_steps: u32 = 40u;

@group(0) @binding(2) var lut_out: texture_storage_2d<rgba16float, write>;

// The optical depth along the ray from (h, mu) over [0, t_max], by the midpoint rule on
// quadratically spaced segments (march_edge).
fn optical_depth(h: f32, mu: f32, t_max: f32, steps: u32) -> vec3f {
    var depth = vec3f(0.0);
    for (var i = 0u; i < steps; i++) {
        let t0 = march_edge(i, steps, t_max);
        let t1 = march_edge(i + 1u, steps, t_max);
        depth += medium_at(altitude_along(h, mu, 0.5 * (t0 + t1))).extinction * (t1 - t0);
    }
    return depth;
}

@compute @workgroup_size(8, 8, 1)
fn cs_transmittance(@builtin(global_invocation_id) id: vec3u) {
    let texel = id.xy + atmosphere.tile_origin;
    let size = textureDimensions(lut_out);
    if texel.x >= size.x || texel.y >= size.y {
        return;
    }
    let n = vec2f(size);
    let x = vec2f(
        unit_from_texel((f32(texel.x) + 0.5) / n.x, n.x),
        unit_from_texel((f32(texel.y) + 0.5) / n.y, n.y),
    );
    let ray = transmittance_ray(x);
    let depth = optical_depth(ray.x, ray.y, distance_to_top(ray.x, ray.y), transmittance_steps);
    textureStore(lut_out, texel, vec4f(depth, 1.0));
}
