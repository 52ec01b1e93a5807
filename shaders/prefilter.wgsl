// The sky's GGX-prefiltered mip chain for rough metals (docs/formulas.md, sections 11 and
// 16.2): each texel of a level is the environment seen through a GGX lobe of that level's
// roughness around its direction (N = V = R, the split-sum approximation), estimated
// with `samples` Hammersley points by filtered importance sampling (Krivanek and Colbert
// 2008): each sample reads the sky's radiance mip chain at the level whose texels cover
// the solid angle its density gives it, so a bright sun is spread over the lobe instead
// of landing on a few samples whole. Joined after sky.wgsl, cube_grid.wgsl (the face
// table and the texel grid of `params.size`, here the level's) and storage_out.wgsl (the
// level's storage view). The chain holds linear light under linear light, so the lobe
// averages it; an 8-bit cube stores it encoded again.

struct PrefilterParams {
    roughness: f32,
    samples: u32,
};

@group(0) @binding(6) var<uniform> prefilter: PrefilterParams;
@group(0) @binding(7) var source_cube: texture_cube<f32>;  // the radiance chain, every level
@group(0) @binding(8) var source_sampler: sampler;

const PI: f32 = 3.141592653589793;

// The i-th of n Hammersley points in [0, 1)^2 (the radical inverse in base 2).
fn hammersley(i: u32, n: u32) -> vec2f {
    return vec2f((f32(i) + 0.5) / f32(n), f32(reverseBits(i)) * 2.3283064365386963e-10);
}

// A half vector drawn from the GGX distribution of width a = roughness^2 around n.
fn ggx_half_vector(xi: vec2f, n: vec3f, a: f32) -> vec3f {
    let phi = 2.0 * PI * xi.x;
    let cos_theta = sqrt((1.0 - xi.y) / (1.0 + (a * a - 1.0) * xi.y));
    let sin_theta = sqrt(max(1.0 - cos_theta * cos_theta, 0.0));
    let h = vec3f(sin_theta * cos(phi), sin_theta * sin(phi), cos_theta);
    let up = select(vec3f(1.0, 0.0, 0.0), vec3f(0.0, 0.0, 1.0), abs(n.z) < 0.999);
    let tangent = normalize(cross(up, n));
    let bitangent = cross(n, tangent);
    return normalize(tangent * h.x + bitangent * h.y + n * h.z);
}

// The mip level a sample of density `pdf` (per steradian) reads: the one whose texels'
// solid angle is the sample's, 1 / (samples pdf), against a texel's of level 0,
// 4 pi / (6 N^2): half the log2 of their ratio. Krivanek and Colbert add a bias of one
// level; measured against 16,384 samples on a sun of 10^4 and more, none is closer at
// every count (+1 and +2 are further everywhere, -1/2 at 1024 samples; docs/formulas.md 11).
fn sample_level(pdf: f32, samples: u32) -> f32 {
    let size = f32(textureDimensions(source_cube).x);
    let texel = 4.0 * PI / (6.0 * size * size);
    let sample = 1.0 / (f32(samples) * pdf);
    let top = f32(textureNumLevels(source_cube) - 1u);
    return clamp(0.5 * log2(sample / texel), 0.0, top);
}

fn prefiltered(n: vec3f) -> vec3f {
    let a = prefilter.roughness * prefilter.roughness;
    let a2 = a * a;
    var total = vec3f(0.0);
    var weight = 0.0;
    for (var i = 0u; i < prefilter.samples; i++) {
        let h = ggx_half_vector(hammersley(i, prefilter.samples), n, a);
        let n_dot_h = clamp(dot(n, h), 0.0, 1.0);
        let l = 2.0 * n_dot_h * h - n;  // the view is the normal: V = N
        let n_dot_l = dot(n, l);
        if n_dot_l > 0.0 {
            // The density of l: D(h) (n.h) / (4 v.h), with v = n: D(h) / 4.
            let q = n_dot_h * n_dot_h * (a2 - 1.0) + 1.0;
            let pdf = a2 / (PI * q * q) / 4.0;
            let level = sample_level(pdf, prefilter.samples);
            total += textureSampleLevel(source_cube, source_sampler, l, level).rgb * n_dot_l;
            weight += n_dot_l;
        }
    }
    return total / max(weight, 1e-6);
}

// One face an invocation (the dispatch's z): lavapipe ends an invocation's loops after
// 65,535 iterations in all, which six faces of 65,536 samples passed at 10,923.
@compute @workgroup_size(8, 8, 1)
fn cs_prefilter(@builtin(global_invocation_id) id: vec3u) {
    if !in_face(id) || id.z >= 6u {
        return;
    }
    textureStore(faces_out, id.xy, id.z, vec4f(stored(prefiltered(texel_direction(id))), 1.0));
}
