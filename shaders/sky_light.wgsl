// The sky's light, as its build leaves it for the scene's passes (shaders/irradiance.wgsl):
// 0..8 the irradiance's order-2 harmonics, with their lobe factors; 9 the direction
// towards the sun; 10 the sun's irradiance through the air, where it is seen (else 0).

@group(0) @binding(1) var<storage, read> sky_light: array<vec4f, 11>;
