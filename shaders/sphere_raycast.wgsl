// The analytic sphere: each instance draws a polygon around its silhouette and
// every fragment intersects the exact sphere, writing the hit's own depth so the
// floor still meets it where it should. Concatenated after sphere.wgsl (shade_sphere).

struct RaycastVertex {
    @builtin(position) position: vec4f,
    // Interpolated at each sample, so with MSAA every sample casts its own ray and
    // the silhouette is antialiased too (at one sample a pixel, the centre as usual).
    @location(0) @interpolate(perspective, sample) world: vec3f,
    @location(1) @interpolate(flat) center_radius: vec4f,
    @location(2) @interpolate(flat) material: vec4f,
    @location(3) @interpolate(flat) roughness: f32,
};

struct RaycastFragment {
    @location(0) colour: vec4f,
    @builtin(frag_depth) depth: f32,
};

// The proxy's corners lie on the unit circle (geometry.silhouette_polygon, 16 sides):
// scaled by 1 / cos(pi / 16), its edges surround the circle.
const SILHOUETTE_WIDEN: f32 = 1.0195911582083184;

// Where a proxy corner goes: a polygon square to the eye around the sphere's
// silhouette, or, with the eye near or inside the sphere, one across the whole view.
// Either way every ray that meets the sphere crosses the polygon exactly once.
fn proxy_corner(corner: vec2f, centre: vec3f, grow: f32) -> vec3f {
    let eye = frame.eye.xyz;
    let toward = centre - eye;
    let distance = length(toward);
    if distance > 1.25 * grow {
        // The rays touching the grown sphere meet the plane through its centre, square
        // to them, on a circle of radius grow d / sqrt(d^2 - grow^2).
        let reach = grow * distance / sqrt((distance - grow) * (distance + grow));
        return centre + reach * SILHOUETTE_WIDEN * (plane_basis(toward / distance) * corner);
    }
    // Read off the matrix: clip w = forward . (p - eye), and rows x and y are the
    // rotation's scaled by the focal lengths (fx, fy). The polygon stands ten grown
    // radii ahead, kept between the near plane and halfway to the far one, far enough
    // that the rays' directions keep their precision however close the near plane is,
    // and just larger than the view there (half sizes depth / fx and depth / fy).
    let m = frame.view_proj;
    let forward = normalize(vec3f(m[0].w, m[1].w, m[2].w));
    let middle = 0.5 * (frame.near + frame.far);
    let depth = clamp(10.0 * grow, min(2.0 * frame.near, middle), middle);
    let fx = length(vec3f(m[0].x, m[1].x, m[2].x));
    let fy = length(vec3f(m[0].y, m[1].y, m[2].y));
    let half_diagonal = depth * sqrt(1.0 / (fx * fx) + 1.0 / (fy * fy));
    let span = 1.1 * half_diagonal * SILHOUETTE_WIDEN;
    return eye + depth * forward + span * (plane_basis(forward) * corner);
}

@vertex
fn vs_sphere_raycast(@location(0) corner: vec3f, instance: SphereInstance) -> RaycastVertex {
    // A little larger than the sphere, so no silhouette pixel is left uncovered: 1 %
    // and two pixels at the sphere's distance (the edge pass draws the pixels just
    // outside the silhouette too).
    let centre = instance.center_radius.xyz;
    let distance = abs((frame.view_proj * vec4f(centre, 1.0)).w);
    let grow = 1.01 * instance.center_radius.w + 2.0 * frame.pixel_angle * distance;
    let world = proxy_corner(corner.xy, centre, grow);
    var out: RaycastVertex;
    out.position = frame.view_proj * vec4f(world, 1.0);
    out.world = world;
    out.center_radius = instance.center_radius;
    out.material = instance.material;
    out.roughness = instance.roughness;
    return out;
}

// The ray through a fragment against the sphere: whether and where it hits, and the
// sphere's share of the pixel from the ray's distance to the centre.
struct RaycastHit {
    hit: bool,
    point: vec3f,
    share: f32,
    extent: f32,  // the pixel's extent in the ray's distance to the centre
};

fn raycast(in: RaycastVertex) -> RaycastHit {
    let eye = frame.eye.xyz;
    let ray = normalize(in.world - eye);
    let oc = eye - in.center_radius.xyz;
    let r = in.center_radius.w;
    let b = dot(ray, oc);
    // c = |oc|^2 - r^2 as (|oc| - r)(|oc| + r): no cancellation near the surface.
    let distance = length(oc);
    let c = (distance - r) * (distance + r);
    let disc = b * b - c;
    // The ray's closest approach to the centre, continuous across the silhouette:
    // the sphere covers the pixel's share on the inner side of r (derivatives first,
    // while every fragment of the quad is still running).
    let miss = sqrt(max(distance * distance - b * b, 0.0));
    let extent = fwidth(miss);
    var share = edge_share(r - miss, extent);
    if b >= 0.0 && c > 0.0 {
        share = 0.0;  // the closest approach lies behind the eye: nothing to cover
    }
    let root = sqrt(max(disc, 0.0));
    // Outside: the near root; inside (c < 0): the far one, as for the mesh's inner faces.
    var t = -b - root;
    if c < 0.0 {
        t = -b + root;
    }
    return RaycastHit(disc >= 0.0 && t > 0.0, eye + t * ray, select(share, 1.0, c < 0.0), extent);
}

fn raycast_depth(point: vec3f) -> f32 {
    let clip = frame.view_proj * vec4f(point, 1.0);
    return clip.z / clip.w;
}

@fragment
fn fs_sphere_raycast(in: RaycastVertex) -> RaycastFragment {
    let traced = raycast(in);
    // With edge coverage, the pixels the silhouette crosses are the edge pass's.
    if !traced.hit || (edge_coverage && traced.share < 1.0) {
        discard;
    }
    let n = (traced.point - in.center_radius.xyz) / in.center_radius.w;
    let ray = normalize(traced.point - frame.eye.xyz);
    var out: RaycastFragment;
    let colour = shade_sphere(traced.point, n, -ray, in.material, in.roughness, in.center_radius.w);
    out.colour = vec4f(written(colour), 1.0);
    out.depth = raycast_depth(traced.point);
    return out;
}

// The pixels the silhouette crosses, blended over what lies behind by the share. A
// ray that misses is shaded at the point of the silhouette nearest to it.
@fragment
fn fs_sphere_raycast_edge(in: RaycastVertex) -> RaycastFragment {
    let traced = raycast(in);
    let centre = in.center_radius.xyz;
    let eye = frame.eye.xyz;
    // Blending sees each pixel once: the proxy is a single polygon.
    if traced.share <= 0.0 || traced.share >= 1.0 {
        discard;
    }
    // Shaded in the middle of the covered strip, where the rays pass the centre at
    // r - share x extent / 2: along the rim the reflection turns fast, and the pixel's
    // centre may not even hit the sphere.
    let r = in.center_radius.w;
    let ray = normalize(in.world - eye);
    let closest = eye + dot(centre - eye, ray) * ray;
    let across = normalize(closest - centre + 1e-7 * ray);
    let m = clamp((r - 0.5 * traced.share * traced.extent) / r, 0.0, 1.0);
    let n = m * across - sqrt(1.0 - m * m) * ray;
    let point = centre + r * n;
    let v = normalize(eye - point);
    var out: RaycastFragment;
    out.colour = vec4f(written(shade_sphere(point, n, v, in.material, in.roughness, in.center_radius.w)), traced.share);
    out.depth = raycast_depth(point);
    return out;
}
