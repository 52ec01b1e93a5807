// Mirrors read the sky at its finest level, whatever their footprint (the seed's way).

fn environment_mirror(direction: vec3f, reflected: mat2x3f) -> vec3f {
    return environment(direction);
}
