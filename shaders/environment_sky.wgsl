// The environment evaluated exactly per pixel: the reference for the cube map.

fn environment(direction: vec3f) -> vec3f {
    return sky(normalize(direction), frame.sun.xyz);
}
