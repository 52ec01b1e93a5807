// The sky's irradiance as order-2 spherical harmonics (Ramamoorthi and Hanrahan 2001),
// projected from the cube's level 0 texel by texel: each texel's radiance L, weighted
// by its solid angle (2 / N)^2 / (1 + s^2 + t^2)^(3/2), times the nine real basis
// functions at its direction. Joined after cube_grid.wgsl (the face table and the
// texel grid of params.size). Two steps: each workgroup sums its 8 x 8 texels of
// all six faces into one partial; one workgroup then adds the partials and applies each
// band's cosine-lobe factor (pi, 2 pi / 3, pi / 4), so a shader evaluates E(n) directly.
//
// The sun is taken out where the cube holds its disc (its light as the atmosphere's bake
// wrote it, zero for other skies; sun_in_cube): a disc of 0.5 degrees rings in nine harmonics, negative for a sixth of all
// normals. It is kept beside them as a light of its own, exact (irradiance_sh.wgsl).
// What remains is windowed (Hann, as Sloan 2017's deringing) just enough that no normal's
// irradiance is negative.

struct SunLight {
    direction: vec4f,  // xyz: towards the sun
    light: vec4f,      // rgb: its irradiance where it is seen (through the air), else 0
};

@group(0) @binding(4) var source_faces: texture_2d_array<f32>;  // decoded to linear light
@group(0) @binding(5) var<storage, read_write> partials: array<array<vec4f, 9>>;
// 0..8: the harmonics with their lobe factors; 9 and 10: the sun, as SunLight.
@group(0) @binding(6) var<storage, read_write> harmonics: array<vec4f, 11>;
@group(0) @binding(7) var<storage, read> sun: SunLight;

const GROUP: u32 = 64u;
// false: the cube holds the sky alone (the disc drawn per pixel): nothing to take out.
override sun_in_cube: bool = true;

var<workgroup> shared_sums: array<array<vec4f, 9>, GROUP>;

fn basis(d: vec3f) -> array<f32, 9> {
    return array<f32, 9>(
        0.282095,
        0.488603 * d.y,
        0.488603 * d.z,
        0.488603 * d.x,
        1.092548 * d.x * d.y,
        1.092548 * d.y * d.z,
        0.315392 * (3.0 * d.z * d.z - 1.0),
        1.092548 * d.x * d.z,
        0.546274 * (d.x * d.x - d.y * d.y),
    );
}

// Sum the workgroup's 64 sums of nine into the first, by halves.
fn reduce_group(index: u32) {
    for (var half = GROUP / 2u; half > 0u; half /= 2u) {
        workgroupBarrier();
        if index < half {
            for (var k = 0u; k < 9u; k++) {
                shared_sums[index][k] += shared_sums[index + half][k];
            }
        }
    }
    workgroupBarrier();
}

@compute @workgroup_size(8, 8, 1)
fn cs_irradiance_partials(
    @builtin(global_invocation_id) id: vec3u,
    @builtin(local_invocation_index) index: u32,
    @builtin(workgroup_id) group: vec3u,
    @builtin(num_workgroups) groups: vec3u,
) {
    var sums: array<vec4f, 9>;
    if in_face(id) {
        let grid = texel_grid(id);
        let step = 2.0 / f32(params.size);
        let solid_angle = step * step * grid.k * grid.k * grid.k;
        for (var face = 0u; face < 6u; face++) {
            let d = face_direction(face, grid.s, grid.t) * grid.k;
            let radiance = textureLoad(source_faces, id.xy, face, 0).rgb * solid_angle;
            let y = basis(d);
            for (var k = 0u; k < 9u; k++) {
                sums[k] += vec4f(radiance * y[k], 0.0);
            }
        }
    }
    shared_sums[index] = sums;
    reduce_group(index);
    if index == 0u {
        partials[group.y * groups.x + group.x] = shared_sums[0];
    }
}

// The window's two factors at strength t in [0, 1]: Hann's (1 + cos(pi l / w)) / 2 at
// width w = 2 / t. t = 0 keeps every band; t = 1 gives (1/2, 0), where E(n) is
// non-negative for every non-negative sky (each direction's share, 1/4 + 1/4 cos, is).
fn window(t: f32) -> vec2f {
    return 0.5 * (1.0 + cos(PI_IRRADIANCE * t * vec2f(0.5, 1.0)));
}

fn evaluate(c: array<vec4f, 9>, n: vec3f, w: vec2f) -> vec3f {
    let y = basis(n);
    var e = c[0].rgb * y[0];
    for (var k = 1u; k < 9u; k++) {
        e += c[k].rgb * y[k] * select(w.y, w.x, k < 4u);
    }
    return e;
}

// The normals the window is tested on: a Fibonacci sphere of WINDOW_NORMALS.
const WINDOW_NORMALS: u32 = 2048u;
const WINDOW_STEPS: u32 = 12u;

fn fibonacci(i: u32) -> vec3f {
    let z = 1.0 - (2.0 * f32(i) + 1.0) / f32(WINDOW_NORMALS);
    let r = sqrt(max(1.0 - z * z, 0.0));
    let phi = PI_IRRADIANCE * (3.0 - sqrt(5.0)) * f32(i);
    return vec3f(r * cos(phi), r * sin(phi), z);
}

var<workgroup> shared_lowest: array<f32, GROUP>;

// The lowest irradiance over the test normals, less a margin of a thousandth of the
// mean (so that between them it stays above zero), over the three colours.
fn lowest(c: array<vec4f, 9>, w: vec2f, index: u32) -> f32 {
    let margin = 1e-3 * max(max(c[0].r, c[0].g), c[0].b) * 0.282095;
    workgroupBarrier();  // the last call's readers are done with shared_lowest
    var low = 3.4e38;
    for (var i = index; i < WINDOW_NORMALS; i += GROUP) {
        let e = evaluate(c, fibonacci(i), w);
        low = min(low, min(min(e.r, e.g), e.b) - margin);
    }
    shared_lowest[index] = low;
    for (var half = GROUP / 2u; half > 0u; half /= 2u) {
        workgroupBarrier();
        if index < half {
            shared_lowest[index] = min(shared_lowest[index], shared_lowest[index + half]);
        }
    }
    return workgroupUniformLoad(&shared_lowest[0]);
}

@compute @workgroup_size(64, 1, 1)
fn cs_irradiance_total(@builtin(local_invocation_index) index: u32) {
    var sums: array<vec4f, 9>;
    let count = arrayLength(&partials);
    // The nine added without a loop of their own: lavapipe ends an invocation's loops
    // after 65,535 iterations in all, and at face 8192 each thread adds 16,384 partials.
    for (var i = index; i < count; i += GROUP) {
        let p = partials[i];
        sums = array<vec4f, 9>(
            sums[0] + p[0], sums[1] + p[1], sums[2] + p[2], sums[3] + p[3], sums[4] + p[4],
            sums[5] + p[5], sums[6] + p[6], sums[7] + p[7], sums[8] + p[8],
        );
    }
    shared_sums[index] = sums;
    reduce_group(index);
    let lobe = array<f32, 9>(
        PI_IRRADIANCE,
        PI_IRRADIANCE * 2.0 / 3.0,
        PI_IRRADIANCE * 2.0 / 3.0,
        PI_IRRADIANCE * 2.0 / 3.0,
        PI_IRRADIANCE / 4.0,
        PI_IRRADIANCE / 4.0,
        PI_IRRADIANCE / 4.0,
        PI_IRRADIANCE / 4.0,
        PI_IRRADIANCE / 4.0,
    );
    let sun_y = basis(sun.direction.xyz);
    var c: array<vec4f, 9>;
    for (var k = 0u; k < 9u; k++) {
        let baked = select(vec3f(0.0), sun.light.rgb * sun_y[k], sun_in_cube);
        c[k] = (shared_sums[0][k] - vec4f(baked, 0.0)) * lobe[k];
    }
    // The weakest window that keeps every test normal's irradiance above zero: none where
    // none is needed (t = 0), else by bisection towards t = 1.
    var t = 0.0;
    if lowest(c, window(0.0), index) < 0.0 {
        var low = 0.0;
        var high = 1.0;
        for (var i = 0u; i < WINDOW_STEPS; i++) {
            let middle = 0.5 * (low + high);
            let fits = lowest(c, window(middle), index) >= 0.0;
            high = select(high, middle, fits);
            low = select(middle, low, fits);
        }
        t = high;
    }
    if index == 0u {
        let w = window(t);
        for (var k = 0u; k < 9u; k++) {
            harmonics[k] = c[k] * select(select(w.y, w.x, k < 4u), 1.0, k == 0u);
        }
        harmonics[9] = sun.direction;
        harmonics[10] = sun.light;
    }
}

const PI_IRRADIANCE: f32 = 3.141592653589793;
