//! The frame palette. Frames are drawn, read back and written as one byte per pixel: an
//! index into 256 sRGB colours — the background, the colour map in `MAP_LEVELS` steps
//! (what `shaders/palette.wgsl` quantises each disc's value to), the overlay's panel and
//! its text blended over the panel in `TEXT_LEVELS` steps. PNG frames are indexed-colour
//! files with this palette (a quarter of the bytes to draw, copy and encode that RGBA8
//! frames had); `to_rgba` expands a frame for the sinks that need colours (the video,
//! the figures, tests).

use crate::render::color::Colormap;
use crate::render::colormap;
use crate::render::particles::BACKGROUND_SRGB;

/// The background's index.
pub const BACKGROUND: u8 = 0;
/// Steps of the colour map: index 1 + k shows the map at t = k / (MAP_LEVELS − 1).
pub const MAP_LEVELS: u32 = 238;
/// The overlay panels' index (opaque).
pub const PANEL: u8 = 1 + MAP_LEVELS as u8;
/// Steps of text coverage: index PANEL + j is the text colour over the panel at coverage
/// j / TEXT_LEVELS (j = 1 … TEXT_LEVELS).
pub const TEXT_LEVELS: u32 = 16;

/// The overlay panels' colour (sRGB bytes).
pub const PANEL_RGB: [u8; 3] = [8, 8, 11];
/// The overlay text's colour (sRGB bytes).
pub const TEXT_RGB: [u8; 3] = [235, 235, 235];

const _: () = assert!(PANEL as u32 + TEXT_LEVELS == 255, "the palette has 256 entries");

/// The 256 colours of one run's frames (they depend on the colour map only).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Palette {
    rgb: [[u8; 3]; 256],
}

impl Palette {
    pub fn new(map: Colormap) -> Palette {
        let mut rgb = [[0u8; 3]; 256];
        rgb[BACKGROUND as usize] = BACKGROUND_SRGB.map(|c| (c * 255.0).round() as u8);
        for k in 0..MAP_LEVELS {
            rgb[1 + k as usize] = colormap::rgb8(map, k as f32 / (MAP_LEVELS - 1) as f32);
        }
        rgb[PANEL as usize] = PANEL_RGB;
        for j in 1..=TEXT_LEVELS {
            let a = j as f32 / TEXT_LEVELS as f32;
            rgb[(PANEL as u32 + j) as usize] =
                [0, 1, 2].map(|c| (PANEL_RGB[c] as f32 + (TEXT_RGB[c] as f32 - PANEL_RGB[c] as f32) * a).round() as u8);
        }
        Palette { rgb }
    }

    /// The colour of index `i`.
    pub fn rgb(&self, i: u8) -> [u8; 3] {
        self.rgb[i as usize]
    }

    /// The PNG `PLTE` chunk's contents: 256 RGB triples.
    pub fn plte(&self) -> Vec<u8> {
        self.rgb.iter().flatten().copied().collect()
    }

    /// A frame of indices as RGBA8 (opaque).
    pub fn to_rgba(&self, indices: &[u8]) -> Vec<u8> {
        let mut rgba = Vec::with_capacity(4 * indices.len());
        for &i in indices {
            let [r, g, b] = self.rgb[i as usize];
            rgba.extend_from_slice(&[r, g, b, 255]);
        }
        rgba
    }
}

/// The index of a disc whose value sits at `t` on the range (clamped to [0, 1]; a
/// non-finite t as 0): the nearest of the map's steps, as `map_index` in
/// `shaders/palette.wgsl` computes it.
pub fn map_index(t: f32) -> u8 {
    let t = if t.is_finite() { t.clamp(0.0, 1.0) } else { 0.0 };
    1 + (t * (MAP_LEVELS - 1) as f32 + 0.5).floor() as u8
}

/// The index of text at `coverage` (0 … 1) over the panel (`PANEL` itself below half a
/// step).
pub fn text_index(coverage: f32) -> u8 {
    PANEL + (coverage.clamp(0.0, 1.0) * TEXT_LEVELS as f32).round() as u8
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_map_steps_span_the_colour_map() {
        let p = Palette::new(Colormap::Viridis);
        assert_eq!(p.rgb(map_index(0.0)), colormap::rgb8(Colormap::Viridis, 0.0));
        assert_eq!(p.rgb(map_index(1.0)), colormap::rgb8(Colormap::Viridis, 1.0));
        assert_eq!(map_index(1.0), PANEL - 1);
        assert_eq!(map_index(-3.0), 1);
        assert_eq!(map_index(f32::NAN), 1);
        assert_eq!(map_index(7.0), map_index(1.0));
        // The nearest step is within two levels of the continuous map in viridis.
        let worst = (0..=10_000)
            .map(|k| k as f32 / 10_000.0)
            .map(|t| {
                let (a, b) = (p.rgb(map_index(t)), colormap::rgb8(Colormap::Viridis, t));
                (0..3).map(|c| a[c].abs_diff(b[c])).max().unwrap()
            })
            .max()
            .unwrap();
        assert!(worst <= 2, "a step is {worst} levels from the map");
        // One step is at most a couple of levels of any channel.
        for k in 1..MAP_LEVELS as u8 {
            let (a, b) = (p.rgb(k), p.rgb(k + 1));
            assert!((0..3).all(|c| a[c].abs_diff(b[c]) <= 3), "step {k}: {a:?} → {b:?}");
        }
    }

    #[test]
    fn text_runs_from_the_panel_to_the_text_colour() {
        let p = Palette::new(Colormap::Turbo);
        assert_eq!(p.rgb(text_index(0.0)), PANEL_RGB);
        assert_eq!(p.rgb(text_index(1.0)), TEXT_RGB);
        assert_eq!(text_index(1.0), 255);
        assert_eq!(p.plte().len(), 768);
        assert_eq!(p.to_rgba(&[0, 255]), [13, 13, 18, 255, 235, 235, 235, 255]);
    }
}
