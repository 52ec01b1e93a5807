// The procedural sky of docs/formulas.md (section 1), once, for the analytic modes and the GPU bake.

const SKY_HORIZON: vec3f = vec3f(0.88, 0.62, 0.45);
const SKY_ZENITH: vec3f = vec3f(0.18, 0.32, 0.70);
const SKY_GROUND: vec3f = vec3f(0.10, 0.07, 0.05);
const SKY_GLOW: vec3f = vec3f(1.0, 0.85, 0.65) * 0.9;
const SUN_DISC_COS: f32 = 0.998;
const SUN_DISC: vec3f = vec3f(1.0, 0.95, 0.85);
// true: the disc's edge covers its share of a texel (the bake) or of a pixel's
// footprint (the analytic sky) instead of a step (docs/formulas.md, section 9.2).
override sun_coverage: bool = false;

// The sky without the sun's disc, clamped (steps 1 to 5 and 7).
fn sky_without_disc(d: vec3f, sun: vec3f) -> vec3f {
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
    return clamp(col, vec3f(0.0), vec3f(1.0));
}

fn sky(d: vec3f, sun: vec3f) -> vec3f {
    if clamp(dot(d, sun), 0.0, 1.0) > SUN_DISC_COS {
        return SUN_DISC;
    }
    return sky_without_disc(d, sun);
}

// The sky with the disc covering a share `coverage` of the texel or pixel (section 9.2).
fn sky_covered(d: vec3f, sun: vec3f, coverage: f32) -> vec3f {
    return mix(sky_without_disc(d, sun), SUN_DISC, coverage);
}
