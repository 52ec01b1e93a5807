// Mirrors under the analytic sky: the sun's covered edge takes the cosine's change across
// the pixel from the reflection's ray differentials (footprint.wgsl), analytic, so valid
// in the metal's branch, where fwidth is not. Joined after environment_sky.wgsl.

fn environment_mirror(direction: vec3f, reflected: mat2x3f) -> vec3f {
    let sun = frame.sun.xyz;
    let width = abs(dot(reflected[0], sun)) + abs(dot(reflected[1], sun));
    return sky_with_edge(normalize(direction), width);
}
