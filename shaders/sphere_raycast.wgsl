// The analytic sphere: each instance draws its bounding cube and every fragment
// intersects the exact sphere, writing the hit's own depth so the floor still
// meets it where it should. Concatenated after sphere.wgsl (shade_metal).

struct RaycastVertex {
    @builtin(position) position: vec4f,
    // Interpolated at each sample, so with MSAA every sample casts its own ray and
    // the silhouette is antialiased too (at one sample a pixel, the centre as usual).
    @location(0) @interpolate(perspective, sample) world: vec3f,
    @location(1) @interpolate(flat) center_radius: vec4f,
    @location(2) @interpolate(flat) material: vec4f,
};

struct RaycastFragment {
    @location(0) colour: vec4f,
    @builtin(frag_depth) depth: f32,
};

@vertex
fn vs_sphere_raycast(@location(0) corner: vec3f, instance: SphereInstance) -> RaycastVertex {
    // A little larger than the sphere, so no silhouette pixel is left uncovered.
    let world = instance.center_radius.xyz + instance.center_radius.w * 1.01 * corner;
    var out: RaycastVertex;
    out.position = frame.view_proj * vec4f(world, 1.0);
    out.world = world;
    out.center_radius = instance.center_radius;
    out.material = instance.material;
    return out;
}

@fragment
fn fs_sphere_raycast(in: RaycastVertex) -> RaycastFragment {
    let eye = frame.eye.xyz;
    let ray = normalize(in.world - eye);
    let oc = eye - in.center_radius.xyz;
    let r = in.center_radius.w;
    let b = dot(ray, oc);
    // c = |oc|^2 - r^2 as (|oc| - r)(|oc| + r): no cancellation near the surface.
    let distance = length(oc);
    let c = (distance - r) * (distance + r);
    let disc = b * b - c;
    if disc < 0.0 {
        discard;
    }
    let root = sqrt(disc);
    // Outside: the near root; inside (c < 0): the far one, as for the mesh's inner faces.
    var t = -b - root;
    if c < 0.0 {
        t = -b + root;
    }
    if t <= 0.0 {
        discard;
    }
    let hit = eye + t * ray;
    let n = (hit - in.center_radius.xyz) / r;
    let clip = frame.view_proj * vec4f(hit, 1.0);
    var out: RaycastFragment;
    out.colour = vec4f(shade_metal(n, -ray, in.material), 1.0);
    out.depth = clip.z / clip.w;
    return out;
}
