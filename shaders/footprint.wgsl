// A reflection's footprint (docs/formulas.md, section 17.1): how far the mirror direction
// and the normal turn across one pixel, from the view ray's spread carried to the surface
// and reflected (Igehy 1999's ray differentials). Analytic (the camera's pixel and the
// surface's curvature), so it holds in any control flow and beside a discarded neighbour.

// true: mirrors read the sky's radiance mips at their footprint (reflections_filtered.wgsl),
// and rough metals' levels are never finer than it.
override reflection_footprint: bool = false;
// The radiance chain's level-0 face size and levels (1: none).
override footprint_size: f32 = 1.0;
override footprint_levels: f32 = 1.0;

struct Footprint {
    reflected: mat2x3f,  // the mirror direction's change one pixel along screen x and y
    normal: mat2x3f,     // the normal's
};

// The unit view ray's change one pixel along the screen's x and y: the image plane one
// unit ahead of the eye holds pixels pixel_angle apart (rows x, y and w of view_proj are
// the camera's right, up and forward axes, scaled).
fn view_ray_spread(d: vec3f) -> mat2x3f {
    let m = frame.view_proj;
    let right = normalize(vec3f(m[0].x, m[1].x, m[2].x));
    let up = normalize(vec3f(m[0].y, m[1].y, m[2].y));
    let forward = normalize(vec3f(m[0].w, m[1].w, m[2].w));
    let s = frame.pixel_angle * abs(dot(d, forward));
    return mat2x3f(s * (right - d * dot(d, right)), s * (up - d * dot(d, up)));
}

// One ray differential dd of the ray d hitting a surface at distance t with normal n and
// curvature k (1 / radius for a sphere, 0 for the plane): the point moves by
// dp = t (dd - d (dd.n) / (d.n)) in the tangent plane, the normal by k dp, and the mirror
// direction r = d - 2 (d.n) n by dd - 2 ((dd.n + d.dn) n + (d.n) dn).
fn reflected_differential(d: vec3f, dd: vec3f, n: vec3f, t: f32, k: f32) -> mat2x3f {
    let dn_cos = dot(d, n);
    // Grazing: the point runs far across the pixel; a floor keeps it finite.
    let cosine = select(min(dn_cos, -1e-4), max(dn_cos, 1e-4), dn_cos > 0.0);
    let dp = t * (dd - d * (dot(dd, n) / cosine));
    let dn = k * dp;
    let dr = dd - 2.0 * ((dot(dd, n) + dot(d, dn)) * n + dn_cos * dn);
    return mat2x3f(dr, dn);
}

fn surface_footprint(p: vec3f, n: vec3f, k: f32) -> Footprint {
    let to_point = p - frame.eye.xyz;
    let t = length(to_point);
    let d = to_point / max(t, 1e-30);
    let spread = view_ray_spread(d);
    let x = reflected_differential(d, spread[0], n, t, k);
    let y = reflected_differential(d, spread[1], n, t, k);
    return Footprint(mat2x3f(x[0], y[0]), mat2x3f(x[1], y[1]));
}

// The change of the face coordinate (in [-1, 1]) of direction r moved by dr, on r's face.
fn face_shift(r: vec3f, dr: vec3f) -> vec2f {
    let a = abs(r);
    var major = r.z;
    var minor = r.xy;
    var d_major = dr.z;
    var d_minor = dr.xy;
    if a.x >= a.y && a.x >= a.z {
        major = r.x;
        minor = r.yz;
        d_major = dr.x;
        d_minor = dr.yz;
    } else if a.y >= a.z {
        major = r.y;
        minor = r.xz;
        d_major = dr.y;
        d_minor = dr.xz;
    }
    return (d_minor * major - minor * d_major) / (major * major);
}

// The footprint of r moved by the differentials `reflected`, in level-0 texels of the
// radiance chain (N / 2 of them a unit of face coordinate): its two sides' lengths.
fn footprint_texels(r: vec3f, reflected: mat2x3f) -> vec2f {
    let x = length(face_shift(r, reflected[0]));
    let y = length(face_shift(r, reflected[1]));
    return 0.5 * footprint_size * vec2f(x, y);
}

// The GGX perceptual roughness whose reflected lobe is as wide as the footprint, below
// which a rough metal's prefiltered level is never taken: the lobe's half width at half
// maximum, about 1.29 a for GGX (half vectors 0.64 a out, reflected at twice their
// angle), made half the footprint's longer side (radians: r is a unit vector). 0
// without a footprint.
fn footprint_roughness(reflected: mat2x3f) -> f32 {
    if !reflection_footprint {
        return 0.0;
    }
    let wide = max(length(reflected[0]), length(reflected[1]));
    return sqrt(min(wide / 2.58, 1.0));
}

// true: a rough metal's GGX width is widened by its normal's spread over the pixel
// (Tokuyoshi and Kaplanyan 2019, as Filament applies it: the screen-space variance
// SPECULAR_AA_VARIANCE of the normal's differentials, the kernel at most
// SPECULAR_AA_THRESHOLD in a^2), so a curve the pixel cannot resolve does not sparkle.
override specular_aa: bool = false;
const SPECULAR_AA_VARIANCE: f32 = 0.15;
const SPECULAR_AA_THRESHOLD: f32 = 0.2;

// The perceptual roughness rho (a = rho^2) a rough metal is shaded with.
fn widened_roughness(roughness: f32, normal: mat2x3f) -> f32 {
    if !specular_aa {
        return roughness;
    }
    let variance = SPECULAR_AA_VARIANCE * (dot(normal[0], normal[0]) + dot(normal[1], normal[1]));
    let kernel = min(2.0 * variance, SPECULAR_AA_THRESHOLD);
    let a = roughness * roughness;
    return sqrt(sqrt(clamp(a * a + kernel, 0.0, 1.0)));
}
