// The cube layers a compute pass writes, in the cube's texel format: the loader puts
// the format in place of TEXEL_FORMAT (WGSL names a storage texture's format in its
// type), so each pass is written once for every format (wgpu_skybox/wgsl.py).

@group(0) @binding(9) var faces_out: texture_storage_2d_array<TEXEL_FORMAT, write>;

// true: the texels are display values (an 8-bit cube under linear light): light
// computed in linear light is encoded to sRGB before it is stored.
override store_srgb: bool = false;

fn stored(linear: vec3f) -> vec3f {
    let c = clamp(linear, vec3f(0.0), vec3f(1.0));
    let curve = 1.055 * pow(c, vec3f(1.0 / 2.4)) - 0.055;
    return select(linear, select(curve, c * 12.92, c <= vec3f(0.0031308)), store_srgb);
}
