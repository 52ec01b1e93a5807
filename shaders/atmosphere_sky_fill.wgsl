// The cube's faces filled from the sky-view LUT (atmosphere_sky_view) by one bilinear
// lookup a texel, in place of a march a texel (atmosphere_sky): a moved sun's sky costs
// the LUT's texels, not the cube's. The sun's disc is drawn per pixel (sun.wgsl), never
// baked here. Joined after cube_grid, storage_out, atmosphere_view and
// atmosphere_sky_view with what they are joined after.

@group(0) @binding(7) var sky_view_lut: texture_2d<f32>;

@compute @workgroup_size(8, 8, 1)
fn cs_sky_fill(@builtin(global_invocation_id) id: vec3u) {
    let texel = vec3u(id.xy + atmosphere.tile_origin, id.z);
    if !in_face(texel) {
        return;
    }
    if all(texel == vec3u(0u)) {
        write_sun_light();  // one march, along the sun itself
    }
    let frame = sun_azimuth_frame();
    let theta_h = horizon_zenith_angle();
    // The horizon lies between two rows of texels (an even height): a direction is read
    // from its own side's rows alone, so that no lookup blends the ground into the sky.
    let half_texel = 0.5 / f32(textureDimensions(sky_view_lut).y);
    for (var face = 0u; face < 6u; face++) {
        let d = texel_direction(vec3u(texel.xy, face));
        var uv = sky_view_uv(d, frame, theta_h);
        uv.y = select(max(uv.y, 0.5 + half_texel), min(uv.y, 0.5 - half_texel), uv.y < 0.5);
        let light = textureSampleLevel(sky_view_lut, lut_sampler, uv, 0.0).rgb;
        textureStore(faces_out, texel.xy, face, vec4f(stored(light), 1.0));
    }
}
