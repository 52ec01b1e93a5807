// The floor pass: a checkerboard with a faint Fresnel reflection of the sky.

const CHECKER_LIGHT: f32 = 0.85;
const CHECKER_DARK: f32 = 0.28;
const FLOOR_TINT: vec3f = vec3f(0.72, 0.74, 0.80);
const FLOOR_REFLECTION: f32 = 0.4;

@fragment
fn fs_floor(in: SurfaceVertex) -> @location(0) vec4f {
    // Cells of 2 x 2 world units; +100 keeps floor() away from zero for |x| < 200.
    let cell = floor(0.5 * in.world.xz + vec2f(100.0));
    let even = (i32(cell.x) + i32(cell.y)) % 2 == 0;
    let base = select(CHECKER_DARK, CHECKER_LIGHT, even) * FLOOR_TINT;

    let n = normalize(in.normal);
    let v = normalize(frame.eye.xyz - in.world);
    let env = environment(reflect(-v, n));
    let m = 1.0 - cos_between(n, v);
    let w = FLOOR_REFLECTION * m * m * m * m;
    return vec4f(mix(base, env, w), 1.0);
}
