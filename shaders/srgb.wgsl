// The sRGB transfer function (IEC 61966-2-1) both ways, as three.js's sRGBTransferOETF
// and sRGBTransferEOTF: joined before common.wgsl (display colours decoded where light
// is computed) and tonemap.wgsl (encoded on output, decoded again for an sRGB target).

fn srgb_to_linear(c: vec3f) -> vec3f {
    let curve = pow(c * 0.9478672986 + vec3f(0.0521327014), vec3f(2.4));
    return select(curve, c * 0.0773993808, c <= vec3f(0.04045));
}

fn srgb_encode(linear: vec3f) -> vec3f {
    let c = clamp(linear, vec3f(0.0), vec3f(1.0));
    let curve = 1.055 * pow(c, vec3f(1.0 / 2.4)) - 0.055;
    return select(curve, c * 12.92, c <= vec3f(0.0031308));
}
