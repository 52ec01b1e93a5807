// The -srgb target's pass: an -srgb format encodes what a fragment hands it, and the
// frame's values are encoded already (the seed's display values, or the tone map's
// output). So the frame is drawn into a plain 8-bit texture first, rounded there by the
// device's own conversion, and this pass hands the target each byte's light,
// srgb_to_linear(k / 255), which the target encodes back to k (for every k, exactly:
// tests/gpu/test_srgb_targets.py). Joined after srgb.wgsl and fullscreen.wgsl.

@group(0) @binding(0) var frame_bytes: texture_2d<f32>;

@fragment
fn fs_srgb_target(@builtin(position) position: vec4f) -> @location(0) vec4f {
    let texel = textureLoad(frame_bytes, vec2i(position.xy), 0);
    return vec4f(srgb_to_linear(texel.rgb), texel.a);
}
