// The floor pass: a checkerboard with a faint Fresnel reflection of the environment.

// true: the light cells' share of the pixel's footprint, exactly, instead of the cell
// at the pixel's centre (docs/formulas.md, section 9.1).
override checker_filtered: bool = false;

struct FloorVertex {
    @builtin(position) position: vec4f,
    // Interpolated at each sample: with MSAA the checker's edges, which lie inside
    // the floor's two triangles, are shaded per sample and so antialiased too.
    @location(0) @interpolate(perspective, sample) world: vec3f,
};

// The same, shaded once a pixel (MSAA then resolves the floor's far edge only).
struct FloorPixelVertex {
    @builtin(position) position: vec4f,
    @location(0) world: vec3f,
};

// The edge pass draws a ring along the border, from this far inside it (a share of
// the half size, wgpu_skybox/geometry.py BORDER_INNER) to half as far again beyond it,
// so that pixels the border crosses but whose centre lies just past it are drawn too.
const BORDER_BAND: f32 = 0.25;

fn floor_world(corner: vec2f) -> vec3f {
    let half_size = frame.floor_half_size;
    return vec3f(corner.x * half_size, 0.0, corner.y * half_size);
}

@vertex
fn vs_floor(@location(0) corner: vec2f) -> FloorVertex {
    let world = floor_world(corner);
    return FloorVertex(frame.view_proj * vec4f(world, 1.0), world);
}

@vertex
fn vs_floor_pixel(@location(0) corner: vec2f) -> FloorPixelVertex {
    let world = floor_world(corner);
    return FloorPixelVertex(frame.view_proj * vec4f(world, 1.0), world);
}

@vertex
fn vs_floor_edge(@location(0) corner: vec2f) -> FloorPixelVertex {
    let world = floor_world(corner);  // the border ring's corners
    return FloorPixelVertex(frame.view_proj * vec4f(world, 1.0), world);
}

// The floor's share of the pixel at `world`: its signed distance to the floor's
// border (positive inside), over the pixel's extent along it. Only pixels within the
// ring's band are left to the edge pass, which draws that band and no more.
fn floor_share(world: vec3f) -> f32 {
    let inside = frame.floor_half_size - max(abs(world.x), abs(world.z));
    let share = edge_share(inside, fwidth(inside));
    return select(share, 1.0, inside >= BORDER_BAND * frame.floor_half_size);
}

// The integral of the square wave that is +1 on even cells and -1 on odd ones
// (period 2 in cell units): a triangle wave, 0 at even integers, 1 at odd ones.
fn square_wave_integral(u: vec2f) -> vec2f {
    return vec2f(1.0) - abs(2.0 * fract(0.5 * u) - vec2f(1.0));
}

// The light cells' share of a box of widths `width` (cell units) centred on `u`.
// The checker is the product of two square waves, so over an axis-aligned box its
// mean is the product of their means, each a difference of the integral above.
fn light_share(u: vec2f, width: vec2f) -> f32 {
    // Within one period first (exact: u and 2 floor(u / 2) are close), so the
    // difference below keeps its precision for footprints of a thousandth of a cell.
    let r = u - 2.0 * floor(0.5 * u);
    let w = max(width, vec2f(1e-6));
    let mean = (square_wave_integral(r + 0.5 * w) - square_wave_integral(r - 0.5 * w)) / w;
    // Narrower than rounding can resolve: the cell at the centre, as unfiltered.
    let sharp = select(vec2f(-1.0), vec2f(1.0), r < vec2f(1.0));
    let m = clamp(select(mean, sharp, width < vec2f(1e-4)), vec2f(-1.0), vec2f(1.0));
    return 0.5 + 0.5 * m.x * m.y;
}

const MAX_CHECKER_TAPS: u32 = 4u;

// The light cells' share of the pixel's footprint, the parallelogram spanned by the
// derivatives du and dv (cell units). Seen at a grazing angle it is long and thin,
// and often diagonal to the cells: it is cut along its long side into pieces about
// as long as they are wide, and each piece is taken as the box with its second
// moments along x and z (exact for an axis-aligned piece).
fn footprint_share(u: vec2f, du: vec2f, dv: vec2f) -> f32 {
    // Inside one cell (most pixels near the eye): that cell, without the filter.
    let reach = 0.5 * (abs(du) + abs(dv));
    let cell = floor(u - reach);
    if all(cell == floor(u + reach)) {
        return select(0.0, 1.0, (i32(cell.x) + i32(cell.y)) % 2 == 0);
    }
    let long_is_x = dot(du, du) >= dot(dv, dv);
    let long = select(dv, du, long_is_x);
    let short = select(du, dv, long_is_x);
    let ratio = length(long) / max(length(short), 1e-6);
    let taps = u32(clamp(ceil(ratio), 1.0, f32(MAX_CHECKER_TAPS)));
    let piece = long / f32(taps);
    let width = sqrt(piece * piece + short * short);
    var share = 0.0;
    for (var i = 0u; i < taps; i++) {
        let offset = ((f32(i) + 0.5) / f32(taps) - 0.5) * long;
        share += light_share(u + offset, width);
    }
    return share / f32(taps);
}

fn shade_floor(world: vec3f) -> vec4f {
    // With the seed's 2-unit cells: gx = floor(0.5 x + 100); the offset keeps floor()
    // of negative coordinates consistent for |x| < 200 cells.
    let u = world.xz / frame.floor_cell_size + vec2f(100.0);
    // The pixel square mapped onto the floor by the derivatives, in cell units.
    let du = dpdx(u);
    let dv = dpdy(u);
    var shade: f32;
    if checker_filtered {
        shade = mix(frame.floor_dark, frame.floor_light, footprint_share(u, du, dv));
    } else {
        let cell = floor(u);
        let even = (i32(cell.x) + i32(cell.y)) % 2 == 0;
        shade = select(frame.floor_dark, frame.floor_light, even);
    }
    var base = display_to_linear(shade * frame.floor_tint);
    let n = vec3f(0.0, 1.0, 0.0);
    if sky_lit {  // [floor] lit = "sky": the checker as a diffuse albedo under the sky
        let sky = irradiance_sky(n) * sky_visibility(world, n);
        base *= (sky + irradiance_sun(n) * sun_visibility(world)) / PI;
    }
    let v = normalize(frame.eye.xyz - world);
    let w = frame.floor_reflection * pow4(1.0 - cos_between(n, v));
    let r = reflect(-v, n);
    // A flat mirror turns the view ray's spread without widening it (footprint.wgsl).
    let footprint = surface_footprint(world, n, 0.0);
    let reflected = environment_mirror(r, footprint.reflected) + sun_seen(r);
    return vec4f(written(mix(base, reflected, w)), 1.0);
}

@fragment
fn fs_floor(in: FloorVertex) -> @location(0) vec4f {
    let share = floor_share(in.world);
    if edge_coverage && share < 1.0 {
        discard;  // the edge pass draws it, over the sky
    }
    return shade_floor(in.world);
}

@fragment
fn fs_floor_pixel(in: FloorPixelVertex) -> @location(0) vec4f {
    let share = floor_share(in.world);
    if edge_coverage && share < 1.0 {
        discard;
    }
    return shade_floor(in.world);
}

// The pixels the floor's border crosses, blended over what lies behind by the share.
@fragment
fn fs_floor_edge(in: FloorPixelVertex) -> @location(0) vec4f {
    let share = floor_share(in.world);
    if share <= 0.0 || share >= 1.0 {
        discard;
    }
    return vec4f(shade_floor(in.world).rgb, share);
}
