// Mirrors read the sky at their footprint (docs/formulas.md, section 17.1): the pixel's
// footprint on the sky, a parallelogram spanned by the reflection's differentials, is
// cut into a grid of pieces about as long as they are wide (two across its shorter side,
// up to MIRROR_TAPS / 2 along its longer one), and each piece read from the radiance mip
// chain (plan/compute.py) at the level whose texels match it. A box filter of the sky so
// made stays sharp across a sphere's rim and does not alias along it. Joined after
// environment_cube.wgsl (its sampler and environment_light) and footprint.wgsl.

@group(1) @binding(2) var radiance_mips: texture_cube<f32>;

const MIRROR_TAPS: u32 = 16u;
// A bilinear lookup at a level spreads over about twice its texels along each side: a
// piece is read that much finer, one level.
const PIECE_BIAS: f32 = 1.0;

fn environment_mirror(direction: vec3f, reflected: mat2x3f) -> vec3f {
    let sides = footprint_texels(direction, reflected);
    let long_is_x = sides.x >= sides.y;
    let long = select(reflected[1], reflected[0], long_is_x);
    let short = select(reflected[0], reflected[1], long_is_x);
    let long_side = max(sides.x, sides.y);
    let short_side = min(sides.x, sides.y);
    if long_side <= 1.0 {
        // Within one texel of level 0 (most of a flat mirror, a sphere's middle): one
        // bilinear lookup spans the footprint already.
        return environment_light(textureSampleLevel(radiance_mips, sky_sampler, direction, 0.0).rgb);
    }
    let along = u32(clamp(ceil(2.0 * long_side / max(short_side, 1e-12)), 2.0, f32(MIRROR_TAPS / 2u)));
    let piece = max(long_side / f32(along), 0.5 * short_side);
    let level = clamp(log2(max(piece, 1e-12)) - PIECE_BIAS, 0.0, footprint_levels - 1.0);
    var sum = vec3f(0.0);
    for (var i = 0u; i < along; i++) {
        let offset = ((f32(i) + 0.5) / f32(along) - 0.5) * long;
        for (var j = 0u; j < 2u; j++) {
            let across = (f32(j) - 0.5) * 0.5 * short;
            sum += textureSampleLevel(radiance_mips, sky_sampler, direction + offset + across, level).rgb;
        }
    }
    return environment_light(sum / f32(2u * along));
}
