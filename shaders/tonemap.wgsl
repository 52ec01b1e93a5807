// The output pass: the scene, drawn in linear float colour, scaled by the exposure,
// mapped into [0, 1] by three.js's tone mapping of that name and encoded to sRGB
// before the 8-bit write (docs/formulas.md, sections 8 and 10). Joined after an
// irradiance file: sky_light.wgsl and irradiance_sh.wgsl under exposure = "auto", else
// irradiance_none.wgsl.

override exposure: f32 = 1.0;
// exposure = "auto" (docs/formulas.md, section 15): the exposure set from the sky's
// light (sky_light.wgsl), which the sky's build rewrites when the sun moves, so the frame
// is exposed anew with no work of the host's. The rule and its constants are
// skies/exposure.py's: the camera's average metering of the sky's mean luminance L
// (band 0 of its harmonics); EV100 = log2(L S / K), clamped; exposure = L_unit / (1.2 x
// 2^EV100).
override auto_exposure: bool = false;
const LUMINANCE_UNIT: f32 = 128000.0;  // cd/m2 per unit of radiance
const LUMA: vec3f = vec3f(0.2126, 0.7152, 0.0722);  // Y of linear sRGB
const ISO: f32 = 100.0;
const REFLECTED_CALIBRATION: f32 = 12.5;  // ISO 2720's K
const SATURATION_FACTOR: f32 = 1.2;
const EV100_MIN: f32 = -2.0;
const EV100_MAX: f32 = 17.0;
// 0: ACES filmic (three.js), 1: Reinhard, 2: AgX, 3: Khronos PBR Neutral, 4: linear,
// 5: none (as three.js's NoToneMapping: no exposure, clamped by the 8-bit write)
override tone_operator: u32 = 0u;
override encode_srgb: bool = true;  // false: the tone-mapped values written as they are
// The dither (docs/formulas.md, section 16): triangular noise of one level either way
// added to the encoded value before an 8-bit target rounds it, so that a smooth gradient
// leaves no bands; off for a float target, which rounds nothing.
override dither: bool = false;
// supersample K, dithered: the scene is drawn K x K times larger and this pass averages
// each pixel's K x K values of light (clamped to the display's range) in float, encodes
// the mean and dithers it, so the 8-bit frame is rounded once (a box downsample of
// rounded, dithered bytes would band again).
override downsample: u32 = 1u;
const LEVELS: f32 = 255.0;  // of an 8-bit target

@group(0) @binding(0) var scene_colour: texture_2d<f32>;
// x: the frame's key (the bits of its time as f32, plan/uniforms.py tone_map_bytes), which
// the dither's noise hashes with the pixel, so a frame is the same bytes each time it is
// drawn.
@group(0) @binding(2) var<uniform> tone_frame: vec4u;

fn saturate3(x: vec3f) -> vec3f {
    return clamp(x, vec3f(0.0), vec3f(1.0));
}

// Stephen Hill's fit of the ACES RRT and ODT, with three.js's sRGB-to-AP1 input and
// AP1-to-sRGB output matrices and its 1 / 0.6 exposure scale. WGSL matrices are built
// from columns, as GLSL's: the columns below are three.js's, as it writes them.
fn aces_filmic(colour: vec3f) -> vec3f {
    let input = mat3x3f(
        vec3f(0.59719, 0.07600, 0.02840),
        vec3f(0.35458, 0.90834, 0.13383),
        vec3f(0.04823, 0.01566, 0.83777),
    );
    let output = mat3x3f(
        vec3f(1.60475, -0.10208, -0.00327),
        vec3f(-0.53108, 1.10813, -0.07276),
        vec3f(-0.07367, -0.00605, 1.07602),
    );
    let v = input * (colour / 0.6);
    let a = v * (v + 0.0245786) - 0.000090537;
    let b = v * (0.983729 * v + 0.4329510) + 0.238081;
    return saturate3(output * (a / b));
}

fn reinhard(x: vec3f) -> vec3f {
    return saturate3(x / (vec3f(1.0) + x));
}

// AgX as three.js has it (Filament's, after Blender's): Rec. 2020 primaries, the
// inset matrix, a log2 encoding from -12.47393 to 4.026069 EV, a sigmoid polynomial,
// the outset matrix, then back to linear sRGB.
fn agx(colour: vec3f) -> vec3f {
    let srgb_to_rec2020 = mat3x3f(
        vec3f(0.6274, 0.0691, 0.0164),
        vec3f(0.3293, 0.9195, 0.0880),
        vec3f(0.0433, 0.0113, 0.8956),
    );
    let rec2020_to_srgb = mat3x3f(
        vec3f(1.6605, -0.1246, -0.0182),
        vec3f(-0.5876, 1.1329, -0.1006),
        vec3f(-0.0728, -0.0083, 1.1187),
    );
    let inset = mat3x3f(
        vec3f(0.856627153315983, 0.137318972929847, 0.11189821299995),
        vec3f(0.0951212405381588, 0.761241990602591, 0.0767994186031903),
        vec3f(0.0482516061458583, 0.101439036467562, 0.811302368396859),
    );
    let outset = mat3x3f(
        vec3f(1.1271005818144368, -0.1413297634984383, -0.14132976349843826),
        vec3f(-0.11060664309660323, 1.157823702216272, -0.11060664309660294),
        vec3f(-0.016493938717834573, -0.016493938717834257, 1.2519364065950405),
    );
    let min_ev = -12.47393;
    let max_ev = 4.026069;
    var c = inset * (srgb_to_rec2020 * colour);
    c = (log2(max(c, vec3f(1e-10))) - min_ev) / (max_ev - min_ev);
    c = saturate3(c);
    let x2 = c * c;
    let x4 = x2 * x2;
    c = 15.5 * x4 * x2 - 40.14 * x4 * c + 31.96 * x4 - 6.868 * x2 * c + 0.4298 * x2
        + 0.1191 * c - 0.00232;
    c = pow(max(outset * c, vec3f(0.0)), vec3f(2.2));
    return saturate3(rec2020_to_srgb * c);
}

// Khronos PBR Neutral, as three.js has it.
fn neutral(colour: vec3f) -> vec3f {
    let start_compression = 0.8 - 0.04;
    let desaturation = 0.15;
    let x = min(colour.r, min(colour.g, colour.b));
    let offset = select(0.04, x - 6.25 * x * x, x < 0.08);
    let c = colour - offset;
    let peak = max(c.r, max(c.g, c.b));
    if peak < start_compression {
        return c;
    }
    let d = 1.0 - start_compression;
    let new_peak = 1.0 - d * d / (peak + d - start_compression);
    let g = 1.0 - 1.0 / (desaturation * (peak - new_peak) + 1.0);
    return mix(c * (new_peak / peak), vec3f(new_peak), g);
}

fn frame_exposure() -> f32 {
    if !auto_exposure {
        return exposure;
    }
    let luminance = dot(sky_mean_radiance(), LUMA) * LUMINANCE_UNIT;
    let ev100 = clamp(log2(max(luminance, 1e-30) * ISO / REFLECTED_CALIBRATION), EV100_MIN, EV100_MAX);
    return LUMINANCE_UNIT / (SATURATION_FACTOR * exp2(ev100));
}

fn tone_mapped(colour: vec3f) -> vec3f {
    let x = colour * frame_exposure();
    switch tone_operator {
        case 0u: { return aces_filmic(x); }
        case 1u: { return reinhard(x); }
        case 2u: { return agx(x); }
        case 3u: { return neutral(x); }
        case 4u: { return saturate3(x); }
        default: { return colour; }
    }
}

fn encoded_light(linear: vec3f) -> vec3f {
    return select(linear, srgb_encode(linear), encode_srgb);
}

fn encoded(texel: vec2i) -> vec3f {
    return encoded_light(tone_mapped(textureLoad(scene_colour, texel, 0).rgb));
}

// Jarzynski and Olano's pcg3d (JCGT 9(3), 2020): three well-mixed 32-bit words from
// three, in integer arithmetic alone, so every GPU (and the page's) gives the same.
fn pcg3d(seed: vec3u) -> vec3u {
    var v = seed * 1664525u + 1013904223u;
    v.x += v.y * v.z;
    v.y += v.z * v.x;
    v.z += v.x * v.y;
    v ^= v >> vec3u(16u);
    v.x += v.y * v.z;
    v.y += v.z * v.x;
    v.z += v.x * v.y;
    return v;
}

// Uniform in (0, 1): the top 24 bits, centred in their step (exact in f32).
fn unit_interval(words: vec3u) -> vec3f {
    return (vec3f(words >> vec3u(8u)) + 0.5) / 16777216.0;
}

// The triangular (TPDF) noise of a pixel and frame, in levels, one value a channel: the
// sum of two uniforms minus one, in (-1, 1), peaked at 0.
fn dither_noise(pixel: vec2u) -> vec3f {
    let first = pcg3d(vec3u(pixel, tone_frame.x));
    let second = pcg3d(first);
    return unit_interval(first) + unit_interval(second) - 1.0;
}

@fragment
fn fs_tone_map(@builtin(position) position: vec4f) -> @location(0) vec4f {
    let pixel = vec2i(position.xy);
    if !dither {
        return vec4f(encoded(pixel), 1.0);
    }
    // The pixel's mean light, encoded (as the host's downsample of an sRGB frame).
    var light = vec3f(0.0);
    let k = i32(downsample);
    for (var j = 0; j < k; j++) {
        for (var i = 0; i < k; i++) {
            light += saturate3(tone_mapped(textureLoad(scene_colour, pixel * k + vec2i(i, j), 0).rgb));
        }
    }
    let value = encoded_light(light / f32(k * k));
    // Black and white stay exact: clamped there, noise could only lift or lower them.
    let inside = (value > vec3f(0.0)) & (value < vec3f(1.0));
    let noisy = value + dither_noise(vec2u(pixel)) / LEVELS;
    return vec4f(select(value, noisy, inside), 1.0);
}
