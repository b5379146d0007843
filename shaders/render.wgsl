//! Particle rendering: one instanced quad per particle, read straight from the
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
    // Speeds mapped to viridis(0) and viridis(1); outside is clamped.
    speed_lo: f32,
    speed_hi: f32,
    // 0: colour = |vel| on [speed_lo, speed_hi]; 1: colour = field on [range[0], range[1]].
    mode: u32,
    // MAP_VIRIDIS or MAP_TURBO.
    colormap: u32,
    _pad0: u32,
    _pad1: u32,
}

const MAP_VIRIDIS: u32 = 0u;
const MAP_TURBO: u32 = 1u;

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> pos: array<vec2<f32>>;
@group(0) @binding(2) var<storage, read> vel: array<vec2<f32>>;
@group(0) @binding(3) var<storage, read> field: array<f32>;
@group(0) @binding(4) var<storage, read> range: array<f32>;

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

// Google's turbo (matplotlib/_cm_listed.py `_turbo_data`, 256 entries, sRGB), sampled
// like viridis: entries 0, 5, ..., 255 at t = k / 51, interpolated linearly.
const TURBO_LAST: u32 = 51u;
const TURBO = array<vec3<f32>, 52>(
    vec3<f32>(0.189950, 0.071760, 0.232170), // 0
    vec3<f32>(0.212910, 0.129470, 0.373140), // 5
    vec3<f32>(0.232360, 0.186030, 0.500040), // 10
    vec3<f32>(0.248300, 0.241430, 0.612860), // 15
    vec3<f32>(0.260740, 0.295680, 0.711620), // 20
    vec3<f32>(0.269670, 0.348780, 0.796310), // 25
    vec3<f32>(0.275090, 0.400720, 0.866920), // 30
    vec3<f32>(0.277010, 0.451520, 0.923470), // 35
    vec3<f32>(0.275430, 0.501150, 0.965940), // 40
    vec3<f32>(0.268780, 0.549950, 0.993030), // 45
    vec3<f32>(0.249460, 0.599430, 0.998350), // 50
    vec3<f32>(0.220390, 0.649010, 0.984360), // 55
    vec3<f32>(0.186250, 0.697750, 0.954980), // 60
    vec3<f32>(0.151730, 0.744720, 0.914160), // 65
    vec3<f32>(0.121510, 0.788960, 0.865810), // 70
    vec3<f32>(0.100260, 0.829550, 0.813890), // 75
    vec3<f32>(0.092670, 0.865540, 0.762300), // 80
    vec3<f32>(0.103420, 0.896000, 0.715000), // 85
    vec3<f32>(0.135260, 0.921970, 0.665560), // 90
    vec3<f32>(0.184910, 0.944840, 0.607130), // 95
    vec3<f32>(0.247970, 0.964230, 0.543030), // 100
    vec3<f32>(0.320060, 0.979740, 0.476540), // 105
    vec3<f32>(0.396780, 0.990980, 0.410980), // 110
    vec3<f32>(0.473750, 0.997550, 0.349630), // 115
    vec3<f32>(0.546580, 0.999070, 0.295810), // 120
    vec3<f32>(0.610880, 0.995140, 0.252800), // 125
    vec3<f32>(0.664280, 0.985240, 0.223700), // 130
    vec3<f32>(0.715770, 0.968750, 0.208150), // 135
    vec3<f32>(0.766080, 0.946270, 0.203110), // 140
    vec3<f32>(0.814100, 0.918610, 0.205520), // 145
    vec3<f32>(0.858680, 0.886550, 0.212300), // 150
    vec3<f32>(0.898700, 0.850870, 0.220380), // 155
    vec3<f32>(0.933010, 0.812360, 0.226670), // 160
    vec3<f32>(0.960490, 0.771810, 0.228110), // 165
    vec3<f32>(0.980000, 0.730000, 0.221610), // 170
    vec3<f32>(0.991630, 0.684080, 0.207060), // 175
    vec3<f32>(0.996540, 0.631930, 0.187380), // 180
    vec3<f32>(0.995170, 0.575490, 0.164120), // 185
    vec3<f32>(0.987990, 0.516670, 0.138830), // 190
    vec3<f32>(0.975450, 0.457400, 0.113050), // 195
    vec3<f32>(0.958010, 0.399580, 0.088310), // 200
    vec3<f32>(0.936120, 0.345130, 0.066160), // 205
    vec3<f32>(0.910240, 0.295990, 0.048140), // 210
    vec3<f32>(0.880660, 0.253340, 0.035210), // 215
    vec3<f32>(0.846620, 0.214070, 0.024870), // 220
    vec3<f32>(0.807990, 0.177530, 0.016600), // 225
    vec3<f32>(0.764760, 0.143740, 0.010410), // 230
    vec3<f32>(0.716920, 0.112680, 0.006290), // 235
    vec3<f32>(0.664490, 0.084360, 0.004240), // 240
    vec3<f32>(0.607460, 0.058780, 0.004270), // 245
    vec3<f32>(0.545830, 0.035930, 0.006380), // 250
    vec3<f32>(0.479600, 0.015830, 0.010550), // 255
);

fn viridis_srgb(t: f32) -> vec3<f32> {
    let x = clamp(t, 0.0, 1.0) * f32(VIRIDIS_LAST);
    let i = min(u32(floor(x)), VIRIDIS_LAST - 1u);
    let f = x - f32(i);
    return mix(VIRIDIS[i], VIRIDIS[i + 1u], f);
}

fn turbo_srgb(t: f32) -> vec3<f32> {
    let x = clamp(t, 0.0, 1.0) * f32(TURBO_LAST);
    let i = min(u32(floor(x)), TURBO_LAST - 1u);
    let f = x - f32(i);
    return mix(TURBO[i], TURBO[i + 1u], f);
}

fn colormap_srgb(t: f32) -> vec3<f32> {
    if (params.colormap == MAP_TURBO) {
        return turbo_srgb(t);
    }
    return viridis_srgb(t);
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
