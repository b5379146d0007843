// colormap.wgsl — prepended to render.wgsl and color_field.wgsl (src/gpu/shader.rs): the
// colour map lookup of src/render/colormap.rs, on the GPU. The including shader declares
// `colormap: Colormap`, a uniform the host fills with the map's sRGB samples
// (`colormap::uniform_bytes`); a uniform, because a `const` table indexed at run time is
// copied into every invocation's private memory, which made lavapipe's vertex stage 2.5×
// slower.

struct Colormap {
    // Sample k at t = k / TABLE_LAST, sRGB (.a unused).
    table: array<vec4<f32>, 52>,
}

const TABLE_LAST: u32 = 51u;

// The map at t (clamped to [0, 1]) in sRGB, interpolated linearly between samples.
fn colormap_srgb(t: f32) -> vec3<f32> {
    let x = clamp(t, 0.0, 1.0) * f32(TABLE_LAST);
    let i = min(u32(floor(x)), TABLE_LAST - 1u);
    let f = x - f32(i);
    return mix(colormap.table[i].rgb, colormap.table[i + 1u].rgb, f);
}

// The sRGB-encoded RGBA of a disc whose value is `value` on the range [lo, hi] (an empty
// range draws the map's low end). The target is Rgba8Unorm holding sRGB bytes, so the
// store rounds the map's interpolated sRGB value: the bytes of `colormap::rgb8`.
fn disc_color(value: f32, lo: f32, hi: f32) -> vec4<f32> {
    let span = hi - lo;
    let t = select(0.0, (value - lo) / span, span != 0.0);
    return vec4<f32>(colormap_srgb(t), 1.0);
}
