// The cube's texel grid, shared by every compute pass over its faces (the bake, the
// panorama conversion, the prefilter, the irradiance): the face table and the texel
// centres of a face of `params.size` texels.

struct BakeParams {
    sun: vec4f,   // xyz: unit sun direction (the bake's)
    size: u32,    // face size N
};

@group(0) @binding(0) var<uniform> params: BakeParams;

// The cube-map face table (wgpu_skybox/cube_faces.py, FACE_AXES): the direction of face
// coordinates (s, t) in [-1, 1]^2. tests/test_cube_faces.py checks it against the table.
fn face_direction(face: u32, s: f32, t: f32) -> vec3f {
    switch face {
        case 0u: { return vec3f(1.0, -t, -s); }
        case 1u: { return vec3f(-1.0, -t, s); }
        case 2u: { return vec3f(s, 1.0, t); }
        case 3u: { return vec3f(s, -1.0, -t); }
        case 4u: { return vec3f(s, -t, 1.0); }
        default: { return vec3f(-s, -t, -1.0); }
    }
}

// Every face direction is a signed permutation of (1, s, t), so the normalisation
// k = 1 / |(1, s, t)| serves all six faces.
struct TexelGrid {
    s: f32,
    t: f32,
    k: f32,
};

fn texel_grid(id: vec3u) -> TexelGrid {
    let n = f32(params.size);
    let s = (f32(id.x) + 0.5) / n * 2.0 - 1.0;
    let t = (f32(id.y) + 0.5) / n * 2.0 - 1.0;
    return TexelGrid(s, t, inverseSqrt(1.0 + s * s + t * t));
}

// The unit direction through the centre of texel (x, y) of face z.
fn texel_direction(id: vec3u) -> vec3f {
    let grid = texel_grid(id);
    return face_direction(id.z, grid.s, grid.t) * grid.k;
}

fn in_face(id: vec3u) -> bool {
    return id.x < params.size && id.y < params.size;
}
