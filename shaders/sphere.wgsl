// The sphere pass: instanced mirror-metal spheres with Schlick's Fresnel.

struct SphereInstance {
    @location(1) center_radius: vec4f,  // xyz: centre, w: radius
    @location(2) material: vec4f,       // rgb: metal tint, a: reflectivity
    @location(3) roughness: f32,        // 0: a mirror
};

struct SphereVertex {
    @builtin(position) position: vec4f,
    @location(0) world: vec3f,
    @location(1) normal: vec3f,
    @location(2) @interpolate(flat) material: vec4f,
    @location(3) @interpolate(flat) roughness: f32,
    @location(4) @interpolate(flat) radius: f32,
};

// The sky's light (the mirror's lookup, or the rough metal's prefiltered mip) and the
// sun's where the scene's passes draw it (sun_drawn.wgsl): a mirror sees its disc, a
// rough metal gets GGX over it. Both read the sky no finer than the reflection's
// footprint on a sphere of `radius` (footprint.wgsl); a rough metal's roughness is
// widened by its normal's (specular_aa) and its Fresnel is the split sum's where the
// plan builds the DFG table (dfg.wgsl). The mirror keeps Schlick's.
fn shade_metal(p: vec3f, n: vec3f, v: vec3f, material: vec4f, roughness: f32, radius: f32) -> vec3f {
    let c = cos_between(n, v);
    let f0 = display_to_linear(material.rgb) * material.a;
    let fresnel = f0 + (vec3f(1.0) - f0) * pow5(1.0 - c);
    let r = reflect(-v, n);
    let sun = sun_seen(r) * fresnel;  // derivatives in uniform flow
    let footprint = surface_footprint(p, n, 1.0 / radius);
    if roughness > 0.0 {
        let rho = widened_roughness(roughness, footprint.normal);
        let glint = sun_reflected(n, v, f0, rho) * sun_visibility(p);
        let finest = footprint_roughness(footprint.reflected);
        return environment_rough(r, rho, finest) * metal_fresnel(f0, c, rho) + glint;
    }
    return environment_mirror(r, footprint.reflected) * fresnel + sun;
}

// A sphere's colour at `p`: a metal, or (reflectivity below 0) a diffuse surface of
// albedo rgb lit by the sky's irradiance, Lambert's albedo / pi times E(n), the sun's part
// of it where no other sphere hides it. The metal is always computed: the analytic sky
// takes derivatives, which need uniform control flow.
fn shade_sphere(p: vec3f, n: vec3f, v: vec3f, material: vec4f, roughness: f32, radius: f32) -> vec3f {
    let metal = shade_metal(p, n, v, material, roughness, radius);
    let light = irradiance_sky(n) + irradiance_sun(n) * sun_visibility(p);
    let diffuse = display_to_linear(material.rgb) * light / PI;
    return select(metal, diffuse, sky_lit && material.a < 0.0);
}

// The mesh is a unit UV sphere: its vertex positions are its normals.
@vertex
fn vs_sphere(@location(0) normal: vec3f, instance: SphereInstance) -> SphereVertex {
    let world = instance.center_radius.xyz + instance.center_radius.w * normal;
    var out: SphereVertex;
    out.position = frame.view_proj * vec4f(world, 1.0);
    out.world = world;
    out.normal = normal;
    out.material = instance.material;
    out.roughness = instance.roughness;
    out.radius = instance.center_radius.w;
    return out;
}

@fragment
fn fs_sphere(in: SphereVertex) -> @location(0) vec4f {
    let n = normalize(in.normal);
    let v = normalize(frame.eye.xyz - in.world);
    return vec4f(written(shade_sphere(in.world, n, v, in.material, in.roughness, in.radius)), 1.0);
}
