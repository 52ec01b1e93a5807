// The floor pass: a checkerboard with a faint Fresnel reflection of the environment.

struct FloorVertex {
    @builtin(position) position: vec4f,
    // Interpolated at each sample: with MSAA the checker's edges, which lie inside
    // the floor's two triangles, are shaded per sample and so antialiased too.
    @location(0) @interpolate(perspective, sample) world: vec3f,
};

@vertex
fn vs_floor(@location(0) corner: vec2f) -> FloorVertex {
    let half_size = frame.floor_half_size;
    let world = vec3f(corner.x * half_size, 0.0, corner.y * half_size);
    var out: FloorVertex;
    out.position = frame.view_proj * vec4f(world, 1.0);
    out.world = world;
    return out;
}

@fragment
fn fs_floor(in: FloorVertex) -> @location(0) vec4f {
    // With the seed's 2-unit cells: gx = floor(0.5 x + 100); the offset keeps floor()
    // of negative coordinates consistent for |x| < 200 cells.
    let cell = floor(in.world.xz / frame.floor_cell_size + vec2f(100.0));
    let even = (i32(cell.x) + i32(cell.y)) % 2 == 0;
    let base = select(frame.floor_dark, frame.floor_light, even) * frame.floor_tint;
    let n = vec3f(0.0, 1.0, 0.0);
    let v = normalize(frame.eye.xyz - in.world);
    let w = frame.floor_reflection * pow4(1.0 - cos_between(n, v));
    return vec4f(mix(base, environment(reflect(-v, n)), w), 1.0);
}
