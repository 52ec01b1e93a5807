// Rough metals with Schlick's Fresnel at the view angle, as mirrors have it.

fn metal_fresnel(f0: vec3f, c: f32, roughness: f32) -> vec3f {
    return f0 + (vec3f(1.0) - f0) * pow5(1.0 - c);
}
