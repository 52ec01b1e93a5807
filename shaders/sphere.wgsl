// The sphere pass: a mirror metal with Schlick's Fresnel, reflecting the sky cube.

@fragment
fn fs_sphere(in: SurfaceVertex) -> @location(0) vec4f {
    let n = normalize(in.normal);
    let v = normalize(frame.eye.xyz - in.world);
    let c = cos_between(n, v);
    let env = environment(reflect(-v, n));
    let f0 = frame.material.rgb * frame.material.a;
    let fresnel = f0 + (vec3f(1.0) - f0) * pow5(1.0 - c);
    return vec4f(env * fresnel, 1.0);
}
