//! Particle rendering: one quad (six vertices) per particle, read straight from the
//! simulation's `pos`/`vel` storage buffers, drawn as a hard-edged disc coloured through
//! viridis or turbo: by speed on the fixed scale of `params` (mode 0), or by the per-slot
//! scalar `field` on the range in the `range` buffer (mode 1; src/render/field.rs). The
//! target is `Rgba8UnormSrgb`: the colormap is defined in sRGB, converted to linear here,
//! and the hardware's linear→sRGB store gives back the colormap's sRGB bytes.

struct Params {
    // World units per box side (the periodic box is [0, L]²).
    box_size: f32,
    // Disc radius in world units (already clamped to a visible minimum by the host).
    radius: f32,
    // Speeds mapped to the colour map's ends; outside is clamped.
    speed_lo: f32,
    speed_hi: f32,
    // 0: colour = |vel| on [speed_lo, speed_hi]; 1: colour = field on [range[0], range[1]].
    mode: u32,
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
    // The colour map's sRGB samples (src/render/colormap.rs), sample k at t = k / TABLE_LAST
    // (.a unused). A uniform array: a `const` table indexed at run time is copied into
    // every invocation's private memory, which made the vertex stage 2.5× slower on lavapipe.
    table: array<vec4<f32>, 52>,
}

const TABLE_LAST: u32 = 51u;

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> pos: array<vec2<f32>>;
@group(0) @binding(2) var<storage, read> vel: array<vec2<f32>>;
@group(0) @binding(3) var<storage, read> field: array<f32>;
@group(0) @binding(4) var<storage, read> range: array<f32>;

fn colormap_srgb(t: f32) -> vec3<f32> {
    let x = clamp(t, 0.0, 1.0) * f32(TABLE_LAST);
    let i = min(u32(floor(x)), TABLE_LAST - 1u);
    let f = x - f32(i);
    return mix(params.table[i].rgb, params.table[i + 1u].rgb, f);
}

fn srgb_to_linear(c: vec3<f32>) -> vec3<f32> {
    let lo = c / 12.92;
    let hi = pow((c + 0.055) / 1.055, vec3<f32>(2.4));
    return select(hi, lo, c <= vec3<f32>(0.04045));
}

struct VsOut {
    @builtin(position) clip: vec4<f32>,
    // Position inside the quad, in units of the radius: the disc is |local| <= 1.
    @location(0) local: vec2<f32>,
    @location(1) @interpolate(flat) color: vec4<f32>,
}

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> VsOut {
    // Six vertices per particle, in one non-instanced draw (lavapipe runs each instance of
    // an instanced draw through the vertex pipeline on its own).
    let particle = index / 6u;
    let vertex = index % 6u;
    // Two triangles: corners (0,1,2) and (0,2,3) of (-1,-1), (1,-1), (1,1), (-1,1),
    // computed rather than looked up in a run-time indexed array (see `table`).
    let k = select(select(vertex - 2u, 0u, vertex == 3u), vertex, vertex < 3u);
    let corner = vec2<f32>(select(-1.0, 1.0, k == 1u || k == 2u), select(-1.0, 1.0, k >= 2u));
    let world = pos[particle] + corner * params.radius;
    // x/L·2−1, y up: y = 0 is the bottom edge of the image.
    let ndc = world / params.box_size * 2.0 - vec2<f32>(1.0);

    var value = length(vel[particle]);
    var lo = params.speed_lo;
    var hi = params.speed_hi;
    if (params.mode == 1u) {
        value = field[particle];
        lo = range[0];
        hi = range[1];
    }
    let span = hi - lo;
    let t = select(0.0, (value - lo) / span, span != 0.0);

    var out: VsOut;
    out.clip = vec4<f32>(ndc, 0.0, 1.0);
    out.local = corner;
    out.color = vec4<f32>(srgb_to_linear(colormap_srgb(t)), 1.0);
    return out;
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    if dot(in.local, in.local) > 1.0 {
        discard;
    }
    return in.color;
}
