// The sun as a light of its own (docs/formulas.md, section 14): a disc of the model's
// angular radius, drawn per pixel wherever the sky is seen, and the light it gives the
// metals. Functions of their arguments only, so checks can map them over directions.

// The disc's angular radius, radians (the model's sun_angular_radius).
override sun_angular_radius: f32 = 0.004675;
// Limb darkening: I(mu) / I(1) = mu^alpha a channel, mu the cosine on the sun's surface
// between its normal and the ray; alpha for R, G, B is the power law fitted to Neckel and
// Labs (1994) that real-time sun renderers use. Its mean over the disc is 2 / (alpha + 2).
const LIMB_ALPHA: vec3f = vec3f(0.397, 0.503, 0.652);
// Points the metals' light is summed over (a Vogel spiral, each of equal area).
const SUN_POINTS: u32 = 32u;
const GOLDEN_ANGLE: f32 = 2.399963229728653;

// The disc's solid angle 2 pi (1 - cos r), as 4 pi sin^2(r / 2): no cancellation.
fn sun_solid_angle() -> f32 {
    let half = sin(0.5 * sun_angular_radius);
    return 4.0 * PI * half * half;
}

// The radiance at the disc's centre that gives the irradiance `light` across it.
fn sun_centre_radiance(light: vec3f) -> vec3f {
    return light / sun_solid_angle() * (0.5 * LIMB_ALPHA + vec3f(1.0));
}

// The limb law at `x`, the distance from the disc's centre over its radius.
fn limb(x: f32) -> vec3f {
    let mu = sqrt(max(1.0 - x * x, 0.0));
    return pow(vec3f(max(mu, 1e-6)), LIMB_ALPHA) * f32(x < 1.0);
}

// The area two circles share: radii a and b, centres c apart (the lens between them).
fn circles_overlap(a: f32, b: f32, c: f32) -> f32 {
    if c >= a + b {
        return 0.0;
    }
    let small = min(a, b);
    if c <= abs(a - b) {
        return PI * small * small;
    }
    let x = clamp((c * c + a * a - b * b) / (2.0 * c * a), -1.0, 1.0);
    let y = clamp((c * c + b * b - a * a) / (2.0 * c * b), -1.0, 1.0);
    let k = (a + b - c) * (c + a - b) * (c - a + b) * (c + a + b);
    return a * a * acos(x) + b * b * acos(y) - 0.5 * sqrt(max(k, 0.0));
}

// The angle between two unit vectors, exact near zero (the cosine is not: 0.99998907 at
// the sun's rim).
fn angle_between(a: vec3f, b: vec3f) -> f32 {
    return atan2(length(cross(a, b)), dot(a, b));
}

// Gauss-Legendre nodes and weights on [-1, 1] (the positive half; each node also at -x).
const GAUSS12_NODES = array<f32, 6>(0.1252334085, 0.3678314990, 0.5873179543, 0.7699026742, 0.9041172564, 0.9815606342);
const GAUSS12_WEIGHTS = array<f32, 6>(0.2491470458, 0.2334925365, 0.2031674267, 0.1600783285, 0.1069393260, 0.0471753364);
const GAUSS6_NODES = array<f32, 3>(0.2386191861, 0.6612093865, 0.9324695142);
const GAUSS6_WEIGHTS = array<f32, 3>(0.4679139346, 0.3607615730, 0.1713244924);

fn gauss12_node(k: u32) -> f32 {
    return GAUSS12_NODES[k % 6u] * select(-1.0, 1.0, k < 6u);
}

fn gauss6_node(k: u32) -> f32 {
    return GAUSS6_NODES[k % 3u] * select(-1.0, 1.0, k < 3u);
}

// asin(s1) - asin(s0) for s0 <= s1 in [-1, 1], without the difference of two arcsines
// (their rounding, 1e-4 near 0.5 on lavapipe, swamps the span of a pixel on a large disc):
// the angle between the unit vectors (c0, s0) and (c1, s1), its sine from s1 - s0.
fn asin_span(s0: f32, s1: f32) -> f32 {
    let c0 = sqrt(max(1.0 - s0 * s0, 0.0));
    let c1 = sqrt(max(1.0 - s1 * s1, 0.0));
    let sum = s0 + s1;
    let sine = (s1 - s0) * (0.5 * (c0 + c1) + 0.5 * sum * sum / max(c0 + c1, 1e-12));
    return atan2(sine, c0 * c1 + s0 * s1);
}

// The limb law integrated over the part of the unit pixel square around the origin that
// a disc of radius `r` centred at `c` covers (pixels^2, per unit centre radiance). With
// x = c.x + r sin(psi) and y = c.y + r cos(psi) sin(phi), the law is (cos psi cos phi)^alpha
// and the area element r^2 cos^2(psi) cos(phi): smooth in both angles, however the pixel
// cuts the disc, so Gauss-Legendre (12 x 6 points) integrates it closely.
fn disc_in_pixel(c: vec2f, r: f32) -> vec3f {
    let s0 = clamp((-0.5 - c.x) / r, -1.0, 1.0);
    let s1 = clamp((0.5 - c.x) / r, -1.0, 1.0);
    // Loops with a count of 0 where nothing is covered: a software rasteriser runs the
    // lanes of a branch not taken, but leaves a loop once no lane has work.
    let outer = select(0u, 12u, s1 > s0);
    let psi0 = asin(s0);
    let psi_half = 0.5 * asin_span(s0, s1);
    var sum = vec3f(0.0);
    for (var k = 0u; k < outer; k++) {
        let psi = psi0 + psi_half * (1.0 + gauss12_node(k));
        let cos_psi = max(cos(psi), 1e-7);
        let h = r * cos_psi;
        let t0 = clamp((-0.5 - c.y) / h, -1.0, 1.0);
        let t1 = clamp((0.5 - c.y) / h, -1.0, 1.0);
        if t1 <= t0 {
            continue;
        }
        let phi0 = asin(t0);
        let phi_half = 0.5 * asin_span(t0, t1);
        var inner = vec3f(0.0);
        for (var j = 0u; j < 6u; j++) {
            let cos_phi = max(cos(phi0 + phi_half * (1.0 + gauss6_node(j))), 1e-7);
            inner += GAUSS6_WEIGHTS[j % 3u] * pow(vec3f(cos_phi), LIMB_ALPHA + vec3f(1.0));
        }
        let outer = pow(vec3f(cos_psi), LIMB_ALPHA + vec3f(2.0));
        sum += GAUSS12_WEIGHTS[k % 6u] * outer * inner * phi_half;
    }
    return sum * psi_half * r * r;
}

// The disc's mean radiance over the pixel that sees direction `d`, whose neighbours
// along the screen's x and y see d + dx and d + dy: its limb-darkened radiance
// integrated over the part of the pixel's square it covers (a box filter, so the pixels
// add up to the whole disc, its energy kept however small it is on screen). `sun`:
// towards its centre; `light`: its irradiance through the air.
fn sun_disc_radiance(d: vec3f, dx: vec3f, dy: vec3f, sun: vec3f, light: vec3f) -> vec3f {
    let r = sun_angular_radius;
    // The pixel's side as an angle: the root of its solid angle (not a number beside a
    // discarded neighbour, a sphere's rim: then as if it were the disc's size).
    let area = length(cross(dx, dy));
    let side = select(r, sqrt(area), area == area && area > 0.0);
    // Nothing of the disc within two pixels: most of the frame, told by one dot product
    // (cos x >= 1 - x^2 / 2, so this never drops a pixel the disc reaches).
    let reach = r + 2.0 * side;
    if dot(d, sun) < 1.0 - 0.5 * reach * reach {
        return vec3f(0.0);
    }
    let gamma = angle_between(d, sun);
    // The sun's centre in pixels from this one's: its offset on the tangent plane, solved
    // on the screen's axes.
    let offset = sun / dot(sun, d) - d;
    let g = mat2x2f(dot(dx, dx), dot(dx, dy), dot(dx, dy), dot(dy, dy));
    let det = g[0][0] * g[1][1] - g[0][1] * g[0][1];
    var centre = vec2f(gamma / side, 0.0);  // degenerate axes: along one of them
    if det > 1e-30 && area == area {
        let rhs = vec2f(dot(dx, offset), dot(dy, offset));
        centre = vec2f(g[1][1] * rhs.x - g[0][1] * rhs.y, g[0][0] * rhs.y - g[0][1] * rhs.x) / det;
    }
    return sun_centre_radiance(light) * disc_in_pixel(centre, r / side);
}

// GGX (Trowbridge-Reitz) with Smith's height-correlated visibility and Schlick's
// Fresnel: the specular BRDF times the cosine, for unit n, v, l.
fn ggx_times_cosine(n: vec3f, v: vec3f, l: vec3f, f0: vec3f, a: f32) -> vec3f {
    let nl = dot(n, l);
    let nv = max(dot(n, v), 1e-4);
    if nl <= 0.0 {
        return vec3f(0.0);
    }
    let h = normalize(v + l);
    let nh = clamp(dot(n, h), 0.0, 1.0);
    let a2 = a * a;
    let q = nh * nh * (a2 - 1.0) + 1.0;
    let distribution = a2 / (PI * q * q);
    let gv = nl * sqrt(nv * nv * (1.0 - a2) + a2);
    let gl = nv * sqrt(nl * nl * (1.0 - a2) + a2);
    let visibility = 0.5 / (gv + gl);
    let fresnel = f0 + (vec3f(1.0) - f0) * pow5(1.0 - clamp(dot(v, h), 0.0, 1.0));
    return fresnel * (distribution * visibility * nl);
}

// The light a metal of `roughness` reflects from the sun's disc towards v: where the lobe
// is narrow enough to change over the disc, the BRDF summed over SUN_POINTS points of it,
// each carrying its share of the limb-darkened irradiance; else the BRDF at its centre
// times all of it. A lobe narrower than the disc (a < its radius) is widened to it, which
// keeps its energy (GGX is normalised for every width) and spreads it over the disc.
fn sun_specular(n: vec3f, v: vec3f, f0: vec3f, roughness: f32, sun: vec3f, light: vec3f) -> vec3f {
    let r = sun_angular_radius;
    let a = max(roughness * roughness, r);
    // A lobe wider than eight disc radii barely changes over the disc (a relative error
    // under (r / 2a)^2, 0.4 %): the disc's centre carries all its light.
    let narrow = a < 8.0 * r;
    let frame = plane_basis(sun);
    let centre = sun_centre_radiance(light) * (sun_solid_angle() / f32(SUN_POINTS));
    var sum = vec3f(0.0);
    for (var i = 0u; i < select(0u, SUN_POINTS, narrow); i++) {
        let x = sqrt((f32(i) + 0.5) / f32(SUN_POINTS));  // equal areas: radius ~ sqrt
        let turn = f32(i) * GOLDEN_ANGLE;
        let offset = tan(r * x) * (cos(turn) * frame[0] + sin(turn) * frame[1]);
        let l = normalize(sun + offset);
        sum += ggx_times_cosine(n, v, l, f0, a) * limb(x);
    }
    return select(ggx_times_cosine(n, v, sun, f0, a) * light, sum * centre, narrow);
}
