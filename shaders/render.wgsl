//! Particle rendering (after colormap.wgsl): one triangle (three vertices) per particle, read
//! straight from the simulation's `pos`/`vel` storage buffers, drawn as a hard-edged disc
//! coloured by speed on the fixed scale of `params` through `colormap` (mode 0), or in the
//! per-slot colour the colour pass computed (mode 1; src/render/field.rs). The target is
//! `Rgba8Unorm` holding sRGB-encoded colours, which the shaders write as they are.

struct Params {
    // World → NDC: ndc = world * ndc_scale + ndc_offset maps the periodic box [0, L]² onto
    // the frame, which lies inside the target texture with a margin (src/render/target.rs).
    ndc_scale: f32,
    // Disc radius in world units (already clamped to a visible minimum by the host).
    radius: f32,
    // Speeds mapped to the colour map's ends; outside is clamped.
    speed_lo: f32,
    speed_hi: f32,
    // 0: colour = |vel| on [speed_lo, speed_hi] through `colormap`; 1: colour = colors[i].
    mode: u32,
    ndc_offset: f32,
    _pad1: u32,
    _pad2: u32,
}

// √3 rounded up in f32, so that the triangle's sides stay outside the unit disc.
const SQRT_3: f32 = 1.7320509;

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> pos: array<vec2<f32>>;
@group(0) @binding(2) var<storage, read> vel: array<vec2<f32>>;
// The sRGB-encoded RGBA8 of each particle slot (pack4x8unorm), computed once per particle
// by the colour pass (color_field.wgsl `color_rgba`): the vertex stage then does no colour
// work but one scalar load (on lavapipe a vec4 load costs about 2.6 scalar ones) and the
// unpack; the target stores the same bytes.
@group(0) @binding(3) var<storage, read> colors: array<u32>;
@group(0) @binding(4) var<uniform> colormap: Colormap;

struct VsOut {
    @builtin(position) clip: vec4<f32>,
    // Position inside the triangle, in units of the radius: the disc is |local| <= 1.
    // Linear, not perspective-correct: w = 1, so both give the same values, but
    // llvmpipe would divide by w at every fragment (−20 % of the draw's instructions
    // at 1521 discs in a 1024² frame).
    @location(0) @interpolate(linear) local: vec2<f32>,
    @location(1) @interpolate(flat) color: vec4<f32>,
}

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> VsOut {
    // Three vertices per particle, in one non-instanced draw (lavapipe runs each instance
    // of an instanced draw through the vertex pipeline on its own). One triangle per disc,
    // not a quad's two: on lavapipe a small triangle costs its set-up and binning far more
    // than its few fragments, and the equilateral triangle whose inscribed circle is the
    // disc (corners at distance 2 from the centre, at 90°, 210° and 330°) has only 30 %
    // more area than the square. `local` is affine in the pixel position either way, so
    // the same pixels pass the disc test, but for rounding exactly at the edge.
    let particle = index / 3u;
    let vertex = index % 3u;
    let corner = select(
        select(vec2<f32>(SQRT_3, -1.0), vec2<f32>(-SQRT_3, -1.0), vertex == 1u),
        vec2<f32>(0.0, 2.0),
        vertex == 0u,
    );
    let world = pos[particle] + corner * params.radius;
    // y up: y = 0 is the bottom edge of the frame. Every corner lies inside the clip
    // volume (the margin), which keeps lavapipe's draw off its clipping path.
    let ndc = world * params.ndc_scale + vec2<f32>(params.ndc_offset);

    var color: vec4<f32>;
    if (params.mode == 1u) {
        color = unpack4x8unorm(colors[particle]);
    } else {
        color = disc_color(length(vel[particle]), params.speed_lo, params.speed_hi);
    }

    var out: VsOut;
    out.clip = vec4<f32>(ndc, 0.0, 1.0);
    out.local = corner;
    out.color = color;
    return out;
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    if dot(in.local, in.local) > 1.0 {
        discard;
    }
    return in.color;
}
