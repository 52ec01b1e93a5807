// The procedural sky of docs/formulas.md (section 1), once, for the analytic modes and the GPU bake.

const SKY_HORIZON: vec3f = vec3f(0.88, 0.62, 0.45);
const SKY_ZENITH: vec3f = vec3f(0.18, 0.32, 0.70);
const SKY_GROUND: vec3f = vec3f(0.10, 0.07, 0.05);
const SKY_GLOW: vec3f = vec3f(1.0, 0.85, 0.65) * 0.9;
const SUN_DISC_COS: f32 = 0.998;
const SUN_DISC: vec3f = vec3f(1.0, 0.95, 0.85);

fn sky(d: vec3f, sun: vec3f) -> vec3f {
    let a = clamp(d.y, -1.0, 1.0);
    let e = clamp(0.5 * a + 0.5, 0.0, 1.0);
    var col = mix(SKY_HORIZON, SKY_ZENITH, e);
    col = mix(col, SKY_GROUND, clamp(-1.6 * a, 0.0, 1.0));  // weight 0 above the horizon
    let s = clamp(dot(d, sun), 0.0, 1.0);
    var glow = s * s;  // s^32 by five squarings: exact, no pow()
    glow *= glow;
    glow *= glow;
    glow *= glow;
    glow *= glow;
    col += SKY_GLOW * glow;
    if s > SUN_DISC_COS {
        col = SUN_DISC;
    }
    return clamp(col, vec3f(0.0), vec3f(1.0));
}
