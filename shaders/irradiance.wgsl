// The sky's irradiance as order-2 spherical harmonics (Ramamoorthi and Hanrahan 2001),
// projected from the cube's level 0 texel by texel: each texel's radiance L, weighted
// by its solid angle (2 / N)^2 / (1 + s^2 + t^2)^(3/2), times the nine real basis
// functions at its direction. Joined after cube_grid.wgsl (the face table and the
// texel grid of params.size). Two steps: each workgroup sums its 8 x 8 texels of
// all six faces into one partial; one workgroup then adds the partials and applies each
// band's cosine-lobe factor (pi, 2 pi / 3, pi / 4), so a shader evaluates E(n) directly.

@group(0) @binding(4) var source_faces: texture_2d_array<f32>;  // decoded to linear light
@group(0) @binding(5) var<storage, read_write> partials: array<array<vec4f, 9>>;
@group(0) @binding(6) var<storage, read_write> harmonics: array<vec4f, 9>;

const GROUP: u32 = 64u;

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

@compute @workgroup_size(64, 1, 1)
fn cs_irradiance_total(@builtin(local_invocation_index) index: u32) {
    var sums: array<vec4f, 9>;
    let count = arrayLength(&partials);
    for (var i = index; i < count; i += GROUP) {
        for (var k = 0u; k < 9u; k++) {
            sums[k] += partials[i][k];
        }
    }
    shared_sums[index] = sums;
    reduce_group(index);
    if index == 0u {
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
        for (var k = 0u; k < 9u; k++) {
            harmonics[k] = shared_sums[0][k] * lobe[k];
        }
    }
}

const PI_IRRADIANCE: f32 = 3.141592653589793;
