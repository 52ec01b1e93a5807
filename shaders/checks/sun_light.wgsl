// sun.wgsl's disc and metal light at given inputs, so they can be held against integrals
// over the disc in numpy. Joined after common and sun; the sun, its light, the view and
// the metal's colour are override constants; group 0 binding 0 (the frame) is unused.

override sun_x: f32 = 0.0;
override sun_y: f32 = 0.0;
override sun_z: f32 = 1.0;
override light_r: f32 = 1.0;
override light_g: f32 = 1.0;
override light_b: f32 = 1.0;
override view_x: f32 = 0.0;
override view_y: f32 = 0.0;
override view_z: f32 = 1.0;
override f0_r: f32 = 1.0;
override f0_g: f32 = 1.0;
override f0_b: f32 = 1.0;

@group(0) @binding(1) var<storage, read> sun_inputs: array<vec4f>;
@group(0) @binding(2) var<storage, read_write> sun_results: array<vec4f>;

fn check_sun() -> vec3f {
    return normalize(vec3f(sun_x, sun_y, sun_z));
}

// Input: a direction and a pixel's angular side (square pixels on the tangent plane).
@compute @workgroup_size(64)
fn cs_sun_disc(@builtin(global_invocation_id) id: vec3u) {
    if id.x >= arrayLength(&sun_inputs) {
        return;
    }
    let p = sun_inputs[id.x];
    let light = vec3f(light_r, light_g, light_b);
    let d = normalize(p.xyz);
    let axes = plane_basis(d);
    let radiance = sun_disc_radiance(d, p.w * axes[0], p.w * axes[1], check_sun(), light);
    sun_results[id.x] = vec4f(radiance, 1.0);
}

// Input: a normal and a roughness.
@compute @workgroup_size(64)
fn cs_sun_specular(@builtin(global_invocation_id) id: vec3u) {
    if id.x >= arrayLength(&sun_inputs) {
        return;
    }
    let p = sun_inputs[id.x];
    let v = normalize(vec3f(view_x, view_y, view_z));
    let light = vec3f(light_r, light_g, light_b);
    let f0 = vec3f(f0_r, f0_g, f0_b);
    let reflected = sun_specular(normalize(p.xyz), v, f0, p.w, check_sun(), light);
    sun_results[id.x] = vec4f(reflected, 1.0);
}

// Input: two radii and the distance between the centres.
@compute @workgroup_size(64)
fn cs_circles_overlap(@builtin(global_invocation_id) id: vec3u) {
    if id.x >= arrayLength(&sun_inputs) {
        return;
    }
    let p = sun_inputs[id.x];
    sun_results[id.x] = vec4f(circles_overlap(p.x, p.y, p.z), 0.0, 0.0, 1.0);
}
