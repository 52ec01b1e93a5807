// The split sum's DFG table (Karis 2013; docs/formulas.md, section 17.2): for a GGX metal
// of perceptual roughness rho seen at n.v = c, the scale A and bias B of f0 in
//   integral of f_GGX(v, l) (n.l) dl = f0 A + B  (Schlick's Fresnel inside the integral),
// with the height-correlated Smith visibility, by DFG_SAMPLES importance-sampled half
// vectors. Texel (i, j) holds c = i / (N - 1) (at least C_LOWEST) and rho = j / (N - 1),
// so that a lookup maps both to the texel centres' span.

struct DfgGrid {
    size: u32,
};

@group(0) @binding(0) var<uniform> grid: DfgGrid;
@group(0) @binding(1) var table: texture_storage_2d<rgba16float, write>;

const PI: f32 = 3.141592653589793;
const DFG_SAMPLES: u32 = 1024u;
const C_LOWEST: f32 = 1e-3;

fn hammersley(i: u32, n: u32) -> vec2f {
    return vec2f((f32(i) + 0.5) / f32(n), f32(reverseBits(i)) * 2.3283064365386963e-10);
}

// (A, B) at n.v = c for GGX width a = rho^2, around n = z with v in the xz plane.
fn dfg(c: f32, a: f32) -> vec2f {
    let v = vec3f(sqrt(1.0 - c * c), 0.0, c);
    let a2 = a * a;
    var sum = vec2f(0.0);
    for (var i = 0u; i < DFG_SAMPLES; i++) {
        let xi = hammersley(i, DFG_SAMPLES);
        let phi = 2.0 * PI * xi.x;
        let cos_h = sqrt((1.0 - xi.y) / (1.0 + (a2 - 1.0) * xi.y));
        let sin_h = sqrt(max(1.0 - cos_h * cos_h, 0.0));
        let h = vec3f(sin_h * cos(phi), sin_h * sin(phi), cos_h);
        let vh = dot(v, h);
        let l = 2.0 * vh * h - v;
        let nl = l.z;
        if nl > 0.0 && vh > 0.0 {
            // pdf(l) = D n.h / (4 v.h): f (n.l) / pdf = Vis 4 v.h (n.l) / n.h, Vis the
            // height-correlated Smith term G / (4 n.v n.l).
            let gv = nl * sqrt(c * c * (1.0 - a2) + a2);
            let gl = c * sqrt(nl * nl * (1.0 - a2) + a2);
            let weight = (0.5 / (gv + gl)) * 4.0 * vh * nl / cos_h;
            let fc = pow(1.0 - vh, 5.0);
            sum += weight * vec2f(1.0 - fc, fc);
        }
    }
    return sum / f32(DFG_SAMPLES);
}

@compute @workgroup_size(8, 8, 1)
fn cs_dfg_table(@builtin(global_invocation_id) id: vec3u) {
    if id.x >= grid.size || id.y >= grid.size {
        return;
    }
    let last = f32(grid.size - 1u);
    let c = max(f32(id.x) / last, C_LOWEST);
    let rho = f32(id.y) / last;
    textureStore(table, id.xy, vec4f(dfg(c, rho * rho), 0.0, 1.0));
}
