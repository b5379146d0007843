//! Particle rendering: one instanced quad per particle, read straight from the
//! simulation's `pos`/`vel` storage buffers, drawn as a hard-edged disc coloured by
//! speed through viridis on a fixed scale. The target is `Rgba8UnormSrgb`: the colormap
//! is defined in sRGB, converted to linear here, and the hardware's linear→sRGB store
//! gives back the colormap's sRGB bytes.

struct Params {
    // World units per box side (the periodic box is [0, L]²).
    box_size: f32,
    // Disc radius in world units (already clamped to a visible minimum by the host).
    radius: f32,
    // Speeds mapped to viridis(0) and viridis(1); outside is clamped.
    speed_lo: f32,
    speed_hi: f32,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> pos: array<vec2<f32>>;
@group(0) @binding(2) var<storage, read> vel: array<vec2<f32>>;

// matplotlib's viridis (matplotlib/_cm_listed.py `_viridis_data`, 256 entries, sRGB):
// every 5th entry, i.e. entries 0, 5, ..., 255 at t = k / 51, interpolated linearly
// (largest deviation from the full table: 0.62 of an 8-bit step).
const VIRIDIS_LAST: u32 = 51u;
const VIRIDIS = array<vec3<f32>, 52>(
    vec3<f32>(0.267004, 0.004874, 0.329415), // 0
    vec3<f32>(0.273809, 0.031497, 0.358853), // 5
    vec3<f32>(0.278791, 0.062145, 0.386592), // 10
    vec3<f32>(0.281924, 0.089666, 0.412415), // 15
    vec3<f32>(0.283197, 0.115680, 0.436115), // 20
    vec3<f32>(0.282623, 0.140926, 0.457517), // 25
    vec3<f32>(0.280255, 0.165693, 0.476498), // 30
    vec3<f32>(0.276194, 0.190074, 0.493001), // 35
    vec3<f32>(0.270595, 0.214069, 0.507052), // 40
    vec3<f32>(0.263663, 0.237631, 0.518762), // 45
    vec3<f32>(0.255645, 0.260703, 0.528312), // 50
    vec3<f32>(0.246811, 0.283237, 0.535941), // 55
    vec3<f32>(0.237441, 0.305202, 0.541921), // 60
    vec3<f32>(0.227802, 0.326594, 0.546532), // 65
    vec3<f32>(0.218130, 0.347432, 0.550038), // 70
    vec3<f32>(0.208623, 0.367752, 0.552675), // 75
    vec3<f32>(0.199430, 0.387607, 0.554642), // 80
    vec3<f32>(0.190631, 0.407061, 0.556089), // 85
    vec3<f32>(0.182256, 0.426184, 0.557120), // 90
    vec3<f32>(0.174274, 0.445044, 0.557792), // 95
    vec3<f32>(0.166617, 0.463708, 0.558119), // 100
    vec3<f32>(0.159194, 0.482237, 0.558073), // 105
    vec3<f32>(0.151918, 0.500685, 0.557587), // 110
    vec3<f32>(0.144759, 0.519093, 0.556572), // 115
    vec3<f32>(0.137770, 0.537492, 0.554906), // 120
    vec3<f32>(0.131172, 0.555899, 0.552459), // 125
    vec3<f32>(0.125394, 0.574318, 0.549086), // 130
    vec3<f32>(0.121148, 0.592739, 0.544641), // 135
    vec3<f32>(0.119423, 0.611141, 0.538982), // 140
    vec3<f32>(0.121380, 0.629492, 0.531973), // 145
    vec3<f32>(0.128087, 0.647749, 0.523491), // 150
    vec3<f32>(0.140210, 0.665859, 0.513427), // 155
    vec3<f32>(0.157851, 0.683765, 0.501686), // 160
    vec3<f32>(0.180653, 0.701402, 0.488189), // 165
    vec3<f32>(0.208030, 0.718701, 0.472873), // 170
    vec3<f32>(0.239374, 0.735588, 0.455688), // 175
    vec3<f32>(0.274149, 0.751988, 0.436601), // 180
    vec3<f32>(0.311925, 0.767822, 0.415586), // 185
    vec3<f32>(0.352360, 0.783011, 0.392636), // 190
    vec3<f32>(0.395174, 0.797475, 0.367757), // 195
    vec3<f32>(0.440137, 0.811138, 0.340967), // 200
    vec3<f32>(0.487026, 0.823929, 0.312321), // 205
    vec3<f32>(0.535621, 0.835785, 0.281908), // 210
    vec3<f32>(0.585678, 0.846661, 0.249897), // 215
    vec3<f32>(0.636902, 0.856542, 0.216620), // 220
    vec3<f32>(0.688944, 0.865448, 0.182725), // 225
    vec3<f32>(0.741388, 0.873449, 0.149561), // 230
    vec3<f32>(0.793760, 0.880678, 0.120005), // 235
    vec3<f32>(0.845561, 0.887322, 0.099702), // 240
    vec3<f32>(0.896320, 0.893616, 0.096335), // 245
    vec3<f32>(0.945636, 0.899815, 0.112838), // 250
    vec3<f32>(0.993248, 0.906157, 0.143936), // 255
);

fn viridis_srgb(t: f32) -> vec3<f32> {
    let x = clamp(t, 0.0, 1.0) * f32(VIRIDIS_LAST);
    let i = min(u32(floor(x)), VIRIDIS_LAST - 1u);
    let f = x - f32(i);
    return mix(VIRIDIS[i], VIRIDIS[i + 1u], f);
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
fn vs_main(@builtin(vertex_index) vertex: u32, @builtin(instance_index) particle: u32) -> VsOut {
    // Two triangles: (0,1,2) and (0,2,3) of the corners (-1,-1), (1,-1), (1,1), (-1,1).
    var corners = array<vec2<f32>, 6>(
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, -1.0), vec2<f32>(1.0, 1.0),
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, 1.0), vec2<f32>(-1.0, 1.0),
    );
    let corner = corners[vertex];
    let world = pos[particle] + corner * params.radius;
    // x/L·2−1, y up: y = 0 is the bottom edge of the image.
    let ndc = world / params.box_size * 2.0 - vec2<f32>(1.0);

    let speed = length(vel[particle]);
    let span = params.speed_hi - params.speed_lo;
    let t = select(0.0, (speed - params.speed_lo) / span, span != 0.0);

    var out: VsOut;
    out.clip = vec4<f32>(ndc, 0.0, 1.0);
    out.local = corner;
    out.color = vec4<f32>(srgb_to_linear(viridis_srgb(t)), 1.0);
    return out;
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    if dot(in.local, in.local) > 1.0 {
        discard;
    }
    return in.color;
}
