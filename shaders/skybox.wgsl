// The skybox pass: a unit cube around the camera, drawn last at depth exactly 1.0.

struct SkyboxVertex {
    @builtin(position) position: vec4f,
    @location(0) direction: vec3f,
};

@vertex
fn vs_skybox(@location(0) position: vec3f) -> SkyboxVertex {
    let clip = frame.sky_view_proj * vec4f(position, 1.0);
    var out: SkyboxVertex;
    // z = w: after the divide every skybox fragment lies on the far plane, so with
    // less-equal it passes only where the cleared depth 1.0 was left untouched.
    out.position = vec4f(clip.x, clip.y, clip.w, clip.w);
    out.direction = position;  // the cube corner doubles as the sampling direction
    return out;
}

@fragment
fn fs_skybox(in: SkyboxVertex) -> @location(0) vec4f {
    // The physical sky's disc is the sun pass's (sun_pass.wgsl), drawn over this.
    return vec4f(written(environment(normalize(in.direction))), 1.0);
}
