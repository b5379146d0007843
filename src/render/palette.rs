//! The frame palette. Frames are drawn, read back and written as one byte per pixel: an
//! index into 256 sRGB colours — the background, the colour map in `MAP_LEVELS` steps
//! (what `shaders/palette.wgsl` quantises each disc's value to), the overlay's panel and
//! its text blended over the panel in steps. A run that draws solids uses
//! `Palette::with_solids`: its last entry, `SOLID`, is the solids' neutral grey, which no
//! colour map step and no overlay index shares, and its text has one step fewer
//! (`SOLID_TEXT_LEVELS`); a run without them keeps `Palette::new`, all `TEXT_LEVELS`
//! text steps, so its frames are those of a palette that never had a solid entry. PNG
//! frames are indexed-colour files with the run's palette (a quarter of the bytes to
//! draw, copy and encode that RGBA8 frames had); `to_rgba` expands a frame for the sinks
//! that need colours (the video, the figures, tests).

use crate::render::color::Colormap;
use crate::render::colormap;
use crate::render::particles::BACKGROUND_SRGB;

/// The background's index.
pub const BACKGROUND: u8 = 0;
/// Steps of the colour map: index 1 + k shows the map at t = k / (MAP_LEVELS − 1).
pub const MAP_LEVELS: u32 = 238;
/// The overlay panels' index (opaque).
pub const PANEL: u8 = 1 + MAP_LEVELS as u8;
/// Steps of text coverage in a palette without solids: index PANEL + j is the text colour
/// over the panel at coverage j / TEXT_LEVELS (j = 1 … TEXT_LEVELS).
pub const TEXT_LEVELS: u32 = 16;
/// Steps of text coverage in a palette with solids (`SOLID` takes the last index).
pub const SOLID_TEXT_LEVELS: u32 = TEXT_LEVELS - 1;
/// The solids' index in a palette with solids: the last entry.
pub const SOLID: u8 = PANEL + SOLID_TEXT_LEVELS as u8 + 1;

/// The overlay panels' colour (sRGB bytes).
pub const PANEL_RGB: [u8; 3] = [8, 8, 11];
/// The overlay text's colour (sRGB bytes).
pub const TEXT_RGB: [u8; 3] = [235, 235, 235];
/// The solids' colour (sRGB bytes): a neutral grey, apart from every colour map's ends.
pub const SOLID_RGB: [u8; 3] = [128, 128, 128];

const _: () = assert!(PANEL as u32 + TEXT_LEVELS == 255, "the palette has 256 entries");
const _: () = assert!(SOLID == 255, "the solids take the last entry");

/// The 256 colours of one run's frames (they depend on the colour map and on whether the
/// run draws solids).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Palette {
    rgb: [[u8; 3]; 256],
    /// Steps of the overlay's text: `TEXT_LEVELS`, or `SOLID_TEXT_LEVELS` with solids.
    text_levels: u32,
}

impl Palette {
    /// The palette of frames without solids.
    pub fn new(map: Colormap) -> Palette {
        Palette::build(map, TEXT_LEVELS)
    }

    /// The palette of frames that draw solids: `SOLID` is their grey.
    pub fn with_solids(map: Colormap) -> Palette {
        let mut p = Palette::build(map, SOLID_TEXT_LEVELS);
        p.rgb[SOLID as usize] = SOLID_RGB;
        p
    }

    /// `with_solids` or `new`.
    pub fn of(map: Colormap, solids: bool) -> Palette {
        if solids {
            Palette::with_solids(map)
        } else {
            Palette::new(map)
        }
    }

    fn build(map: Colormap, text_levels: u32) -> Palette {
        let mut rgb = [[0u8; 3]; 256];
        rgb[BACKGROUND as usize] = BACKGROUND_SRGB.map(|c| (c * 255.0).round() as u8);
        for k in 0..MAP_LEVELS {
            rgb[1 + k as usize] = colormap::rgb8(map, k as f32 / (MAP_LEVELS - 1) as f32);
        }
        rgb[PANEL as usize] = PANEL_RGB;
        for j in 1..=text_levels {
            let a = j as f32 / text_levels as f32;
            rgb[(PANEL as u32 + j) as usize] =
                [0, 1, 2].map(|c| (PANEL_RGB[c] as f32 + (TEXT_RGB[c] as f32 - PANEL_RGB[c] as f32) * a).round() as u8);
        }
        Palette { rgb, text_levels }
    }

    /// The colour of index `i`.
    pub fn rgb(&self, i: u8) -> [u8; 3] {
        self.rgb[i as usize]
    }

    /// The index of text at `coverage` (0 … 1) over the panel (`PANEL` itself below half a
    /// step).
    pub fn text_index(&self, coverage: f32) -> u8 {
        PANEL + (coverage.clamp(0.0, 1.0) * self.text_levels as f32).round() as u8
    }

    /// Whether index `i` is one of the text's steps (above the panel).
    pub fn is_text(&self, i: u8) -> bool {
        i > PANEL && u32::from(i - PANEL) <= self.text_levels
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
        assert_eq!(p.rgb(p.text_index(0.0)), PANEL_RGB);
        assert_eq!(p.rgb(p.text_index(1.0)), TEXT_RGB);
        assert_eq!(p.text_index(1.0), 255);
        assert_eq!(p.plte().len(), 768);
        assert_eq!(p.to_rgba(&[0, 255]), [13, 13, 18, 255, 235, 235, 235, 255]);
        let s = Palette::with_solids(Colormap::Turbo);
        assert_eq!((s.rgb(s.text_index(0.0)), s.rgb(s.text_index(1.0))), (PANEL_RGB, TEXT_RGB));
        assert_eq!(s.text_index(1.0), SOLID - 1);
        assert!(p.is_text(255) && !s.is_text(SOLID) && s.is_text(SOLID - 1) && !s.is_text(PANEL));
    }

    #[test]
    fn the_solid_grey_is_an_entry_of_its_own_and_only_with_solids() {
        for map in [Colormap::Viridis, Colormap::Turbo] {
            let p = Palette::with_solids(map);
            assert_eq!(p.rgb(SOLID), SOLID_RGB);
            let steps = (0..=1000).map(|k| map_index(k as f32 / 1000.0));
            let texts = (0..=100).map(|k| p.text_index(k as f32 / 100.0));
            for i in steps.chain(texts).chain([BACKGROUND, PANEL]) {
                assert_ne!(i, SOLID, "{map:?}: index {i} is the solids'");
                assert_ne!(p.rgb(i), SOLID_RGB, "{map:?}: index {i} has the solids' colour");
            }
            // Without solids the palette is the one of every earlier frame.
            let plain = Palette::new(map);
            assert_eq!(plain.rgb[..=PANEL as usize], p.rgb[..=PANEL as usize], "{map:?}: the map and the panel");
            assert_eq!(Palette::of(map, false), plain);
            assert_eq!(Palette::of(map, true), p);
        }
    }
}
