//! The colour maps of the particle renderer (viridis, turbo): 52 sRGB samples each
//! (matplotlib's `_viridis_data` and `_turbo_data`, every 5th of 256 entries), the one
//! copy of them — `uniform_bytes` is what the GPU's `colormap` uniform holds
//! (shaders/colormap.wgsl) — and the shader's linear interpolation on the CPU, so colour
//! bars and legends drawn on the CPU match the discs drawn on the GPU.

use crate::render::color::Colormap;

/// Index of the last sample: sample k sits at t = k / `VIRIDIS_LAST`.
pub const VIRIDIS_LAST: usize = 51;

/// viridis in sRGB (components in [0, 1]) at t = k / 51, k = 0 ..= 51 (matplotlib entries
/// 0, 5, …, 255).
pub const VIRIDIS: [[f32; 3]; VIRIDIS_LAST + 1] = [
    [0.267004, 0.004874, 0.329415], // 0
    [0.273809, 0.031497, 0.358853], // 5
    [0.278791, 0.062145, 0.386592], // 10
    [0.281924, 0.089666, 0.412415], // 15
    [0.283197, 0.115680, 0.436115], // 20
    [0.282623, 0.140926, 0.457517], // 25
    [0.280255, 0.165693, 0.476498], // 30
    [0.276194, 0.190074, 0.493001], // 35
    [0.270595, 0.214069, 0.507052], // 40
    [0.263663, 0.237631, 0.518762], // 45
    [0.255645, 0.260703, 0.528312], // 50
    [0.246811, 0.283237, 0.535941], // 55
    [0.237441, 0.305202, 0.541921], // 60
    [0.227802, 0.326594, 0.546532], // 65
    [0.218130, 0.347432, 0.550038], // 70
    [0.208623, 0.367752, 0.552675], // 75
    [0.199430, 0.387607, 0.554642], // 80
    [0.190631, 0.407061, 0.556089], // 85
    [0.182256, 0.426184, 0.557120], // 90
    [0.174274, 0.445044, 0.557792], // 95
    [0.166617, 0.463708, 0.558119], // 100
    [0.159194, 0.482237, 0.558073], // 105
    [0.151918, 0.500685, 0.557587], // 110
    [0.144759, 0.519093, 0.556572], // 115
    [0.137770, 0.537492, 0.554906], // 120
    [0.131172, 0.555899, 0.552459], // 125
    [0.125394, 0.574318, 0.549086], // 130
    [0.121148, 0.592739, 0.544641], // 135
    [0.119423, 0.611141, 0.538982], // 140
    [0.121380, 0.629492, 0.531973], // 145
    [0.128087, 0.647749, 0.523491], // 150
    [0.140210, 0.665859, 0.513427], // 155
    [0.157851, 0.683765, 0.501686], // 160
    [0.180653, 0.701402, 0.488189], // 165
    [0.208030, 0.718701, 0.472873], // 170
    [0.239374, 0.735588, 0.455688], // 175
    [0.274149, 0.751988, 0.436601], // 180
    [0.311925, 0.767822, 0.415586], // 185
    [0.352360, 0.783011, 0.392636], // 190
    [0.395174, 0.797475, 0.367757], // 195
    [0.440137, 0.811138, 0.340967], // 200
    [0.487026, 0.823929, 0.312321], // 205
    [0.535621, 0.835785, 0.281908], // 210
    [0.585678, 0.846661, 0.249897], // 215
    [0.636902, 0.856542, 0.216620], // 220
    [0.688944, 0.865448, 0.182725], // 225
    [0.741388, 0.873449, 0.149561], // 230
    [0.793760, 0.880678, 0.120005], // 235
    [0.845561, 0.887322, 0.099702], // 240
    [0.896320, 0.893616, 0.096335], // 245
    [0.945636, 0.899815, 0.112838], // 250
    [0.993248, 0.906157, 0.143936], // 255
];

/// Index of turbo's last sample (as `VIRIDIS_LAST`).
pub const TURBO_LAST: usize = 51;

/// turbo in sRGB at t = k / 51 (matplotlib `_turbo_data` entries 0, 5, …, 255).
pub const TURBO: [[f32; 3]; TURBO_LAST + 1] = [
    [0.189950, 0.071760, 0.232170], // 0
    [0.212910, 0.129470, 0.373140], // 5
    [0.232360, 0.186030, 0.500040], // 10
    [0.248300, 0.241430, 0.612860], // 15
    [0.260740, 0.295680, 0.711620], // 20
    [0.269670, 0.348780, 0.796310], // 25
    [0.275090, 0.400720, 0.866920], // 30
    [0.277010, 0.451520, 0.923470], // 35
    [0.275430, 0.501150, 0.965940], // 40
    [0.268780, 0.549950, 0.993030], // 45
    [0.249460, 0.599430, 0.998350], // 50
    [0.220390, 0.649010, 0.984360], // 55
    [0.186250, 0.697750, 0.954980], // 60
    [0.151730, 0.744720, 0.914160], // 65
    [0.121510, 0.788960, 0.865810], // 70
    [0.100260, 0.829550, 0.813890], // 75
    [0.092670, 0.865540, 0.762300], // 80
    [0.103420, 0.896000, 0.715000], // 85
    [0.135260, 0.921970, 0.665560], // 90
    [0.184910, 0.944840, 0.607130], // 95
    [0.247970, 0.964230, 0.543030], // 100
    [0.320060, 0.979740, 0.476540], // 105
    [0.396780, 0.990980, 0.410980], // 110
    [0.473750, 0.997550, 0.349630], // 115
    [0.546580, 0.999070, 0.295810], // 120
    [0.610880, 0.995140, 0.252800], // 125
    [0.664280, 0.985240, 0.223700], // 130
    [0.715770, 0.968750, 0.208150], // 135
    [0.766080, 0.946270, 0.203110], // 140
    [0.814100, 0.918610, 0.205520], // 145
    [0.858680, 0.886550, 0.212300], // 150
    [0.898700, 0.850870, 0.220380], // 155
    [0.933010, 0.812360, 0.226670], // 160
    [0.960490, 0.771810, 0.228110], // 165
    [0.980000, 0.730000, 0.221610], // 170
    [0.991630, 0.684080, 0.207060], // 175
    [0.996540, 0.631930, 0.187380], // 180
    [0.995170, 0.575490, 0.164120], // 185
    [0.987990, 0.516670, 0.138830], // 190
    [0.975450, 0.457400, 0.113050], // 195
    [0.958010, 0.399580, 0.088310], // 200
    [0.936120, 0.345130, 0.066160], // 205
    [0.910240, 0.295990, 0.048140], // 210
    [0.880660, 0.253340, 0.035210], // 215
    [0.846620, 0.214070, 0.024870], // 220
    [0.807990, 0.177530, 0.016600], // 225
    [0.764760, 0.143740, 0.010410], // 230
    [0.716920, 0.112680, 0.006290], // 235
    [0.664490, 0.084360, 0.004240], // 240
    [0.607460, 0.058780, 0.004270], // 245
    [0.545830, 0.035930, 0.006380], // 250
    [0.479600, 0.015830, 0.010550], // 255
];

/// The samples of `map`.
pub fn table(map: Colormap) -> &'static [[f32; 3]] {
    match map {
        Colormap::Viridis => &VIRIDIS,
        Colormap::Turbo => &TURBO,
    }
}

/// Samples in `shaders/colormap.wgsl`'s `Colormap.table`.
pub const GPU_SAMPLES: usize = 52;

/// The contents of the GPU's `Colormap` uniform for `map`: its samples as vec4s (a = 1).
pub fn uniform_bytes(map: Colormap) -> Vec<u8> {
    let table = table(map);
    assert_eq!(table.len(), GPU_SAMPLES, "colormap.wgsl holds {GPU_SAMPLES} samples");
    table.iter().flat_map(|&[r, g, b]| [r, g, b, 1.0f32]).flat_map(f32::to_le_bytes).collect()
}

/// `map` at t (clamped to [0, 1], NaN as 0) in sRGB components, interpolated as
/// `colormap_srgb` in `shaders/colormap.wgsl` does.
pub fn srgb(map: Colormap, t: f32) -> [f32; 3] {
    let table = table(map);
    let last = table.len() - 1;
    let x = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) } * last as f32;
    let i = (x.floor() as usize).min(last - 1);
    let f = x - i as f32;
    let (a, b) = (table[i], table[i + 1]);
    [0, 1, 2].map(|c| a[c] + (b[c] - a[c]) * f)
}

/// `srgb` as 8-bit sRGB, rounded: the bytes of the GPU's discs (within one level where the
/// shader's `mix` rounds the interpolation differently).
pub fn rgb8(map: Colormap, t: f32) -> [u8; 3] {
    srgb(map, t).map(|c| (c * 255.0).round().clamp(0.0, 255.0) as u8)
}

/// viridis at t (clamped to [0, 1]) in sRGB components, interpolated as `colormap_srgb` in
/// `shaders/colormap.wgsl` does.
pub fn viridis_srgb(t: f32) -> [f32; 3] {
    srgb(Colormap::Viridis, t)
}

/// `viridis_srgb` as 8-bit sRGB, rounded: what the renderer stores for a disc of speed
/// `lo + t (hi − lo)` (within one level where the shader's `mix` rounds differently).
pub fn viridis_rgb8(t: f32) -> [u8; 3] {
    viridis_srgb(t).map(|c| (c * 255.0).round().clamp(0.0, 255.0) as u8)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tables_fit_the_shaders_uniform_block() {
        let src = include_str!("../../shaders/colormap.wgsl");
        for (map, last) in [(Colormap::Viridis, VIRIDIS_LAST), (Colormap::Turbo, TURBO_LAST)] {
            assert_eq!(table(map).len(), last + 1);
            assert!(src.contains(&format!("const TABLE_LAST: u32 = {last}u;")), "TABLE_LAST in colormap.wgsl");
            assert!(src.contains(&format!("table: array<vec4<f32>, {GPU_SAMPLES}>,")), "table in colormap.wgsl");
            let bytes = uniform_bytes(map);
            assert_eq!(bytes.len(), 16 * GPU_SAMPLES);
            assert_eq!(f32::from_le_bytes(bytes[16..20].try_into().unwrap()), table(map)[1][0]);
        }
    }

    #[test]
    fn turbo_endpoints_are_matplotlibs() {
        // matplotlib: turbo(0) = #30123b, turbo(1) = #7a0403.
        assert_eq!(rgb8(Colormap::Turbo, 0.0), [0x30, 0x12, 0x3b]);
        assert_eq!(rgb8(Colormap::Turbo, 1.0), [0x7a, 0x04, 0x03]);
        assert_eq!(rgb8(Colormap::Viridis, 0.5), viridis_rgb8(0.5));
    }

    #[test]
    fn interpolation_hits_the_samples_and_clamps() {
        for (k, s) in VIRIDIS.iter().enumerate() {
            let c = viridis_srgb(k as f32 / VIRIDIS_LAST as f32);
            for i in 0..3 {
                assert!((c[i] - s[i]).abs() < 1e-6, "sample {k}: {c:?} vs {s:?}");
            }
        }
        assert_eq!(viridis_srgb(-1.0), VIRIDIS[0]);
        assert_eq!(viridis_srgb(f32::NAN), VIRIDIS[0]);
        assert_eq!(viridis_srgb(2.0), VIRIDIS[VIRIDIS_LAST]);
        // matplotlib's endpoints: #440154 and #fde725.
        assert_eq!(viridis_rgb8(0.0), [0x44, 0x01, 0x54]);
        assert_eq!(viridis_rgb8(1.0), [0xfd, 0xe7, 0x25]);
    }
}
