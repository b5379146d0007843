//! Figure drawing for `iisph figures`, all in Rust: an RGB [`Canvas`] that plotters' bitmap
//! backend draws into, the embedded font (a DejaVu Sans subset, `assets/fonts/`, drawn
//! with ab_glyph by [`backend`] — no system font lookup), panel grids of rendered frames with a
//! viridis colour bar ([`panels`]), line charts ([`chart`]), and PNG output through `image`.

pub mod backend;
pub mod chart;
pub mod panels;

use std::path::Path;
use std::sync::OnceLock;

use anyhow::Context;
use backend::TextBackend;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::FontStyle;

/// The family every text in the figures is drawn with (plotters' default "sans-serif",
/// so chart meshes and legends find it too).
pub const FONT_FAMILY: &str = "sans-serif";

/// DejaVu Sans cut down to ASCII and the symbols the figures use (see
/// assets/fonts/LICENSE-DejaVu.txt for the characters, the command and the license).
pub static FONT_TTF: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans-subset.ttf");

/// Registers [`FONT_TTF`] as [`FONT_FAMILY`] with plotters (once per process).
pub fn register_font() -> anyhow::Result<()> {
    static DONE: OnceLock<bool> = OnceLock::new();
    let ok = *DONE.get_or_init(|| plotters::style::register_font(FONT_FAMILY, FontStyle::Normal, FONT_TTF).is_ok());
    anyhow::ensure!(ok, "the embedded font assets/fonts/DejaVuSans-subset.ttf does not parse");
    Ok(())
}

/// An 8-bit RGB image, top row first, that plotters draws into.
pub struct Canvas {
    pub width: u32,
    pub height: u32,
    rgb: Vec<u8>,
}

impl Canvas {
    /// A `width` × `height` canvas filled with `background`.
    pub fn new(width: u32, height: u32, background: RGBColor) -> Canvas {
        let RGBColor(r, g, b) = background;
        let rgb = [r, g, b].repeat(width as usize * height as usize);
        Canvas { width, height, rgb }
    }

    /// plotters' drawing area over the whole canvas, text in the embedded font
    /// ([`backend::TextBackend`]; the font is registered with plotters too, for the
    /// layout estimates plotters makes itself).
    pub fn area(&mut self) -> anyhow::Result<DrawingArea<TextBackend<'_>, Shift>> {
        register_font()?;
        Ok(TextBackend::with_buffer(&mut self.rgb, (self.width, self.height)).into_drawing_area())
    }

    /// Copies a tightly packed RGBA8 image (alpha ignored) with its top-left corner at
    /// (x, y); what falls outside the canvas is cut off.
    pub fn blit_rgba(&mut self, x: u32, y: u32, width: u32, height: u32, rgba: &[u8]) {
        assert_eq!(rgba.len(), width as usize * height as usize * 4, "RGBA size");
        let w = width.min(self.width.saturating_sub(x)) as usize;
        for row in 0..height.min(self.height.saturating_sub(y)) as usize {
            let src = &rgba[row * width as usize * 4..][..w * 4];
            let at = ((y as usize + row) * self.width as usize + x as usize) * 3;
            for (d, s) in self.rgb[at..at + w * 3].chunks_exact_mut(3).zip(src.chunks_exact(4)) {
                d.copy_from_slice(&s[..3]);
            }
        }
    }

    /// Sets one pixel (ignored outside the canvas).
    pub fn put(&mut self, x: u32, y: u32, rgb: [u8; 3]) {
        if x < self.width && y < self.height {
            let at = (y as usize * self.width as usize + x as usize) * 3;
            self.rgb[at..at + 3].copy_from_slice(&rgb);
        }
    }

    /// The pixels, RGB8, top row first.
    pub fn rgb(&self) -> &[u8] {
        &self.rgb
    }

    /// Writes the canvas as an RGB8 PNG, through a temporary file and a rename, so the
    /// file is whole or absent.
    pub fn save_png(&self, path: &Path) -> anyhow::Result<()> {
        use image::ImageEncoder;
        let mut png = Vec::new();
        image::codecs::png::PngEncoder::new(&mut png)
            .write_image(&self.rgb, self.width, self.height, image::ExtendedColorType::Rgb8)
            .with_context(|| format!("cannot encode {}", path.display()))?;
        crate::output::atomic::write(path, png)
    }
}

/// A text style of the embedded font: `size` pixels, `color`, anchored at `anchor`.
pub fn text_style(size: f64, color: &RGBColor, anchor: (HPos, VPos)) -> TextStyle<'_> {
    TextStyle::from((FONT_FAMILY, size).into_font()).color(color).pos(Pos::new(anchor.0, anchor.1))
}

/// Draws `text` at (x, y) (the anchor point) onto `area`.
pub fn draw_text<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    text: &str,
    at: (i32, i32),
    size: f64,
    color: &RGBColor,
    anchor: (HPos, VPos),
) -> anyhow::Result<()> {
    area.draw_text(text, &text_style(size, color, anchor), at)
        .map_err(|e| anyhow::anyhow!("drawing text {text:?}: {e}"))
}

/// A plotters drawing error as anyhow (plotters' errors borrow the backend's type).
pub fn plot_err<E: std::error::Error + Send + Sync>(e: DrawingAreaErrorKind<E>) -> anyhow::Error {
    anyhow::anyhow!("drawing failed: {e}")
}

/// Formats t for a label: up to 2 decimals, trailing zeros dropped ("0", "0.1", "2.5").
pub fn fmt_time(t: f64) -> String {
    let s = format!("{t:.2}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.into()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn embedded_font_is_small_and_registers() {
        assert!(FONT_TTF.len() < 100_000, "font subset is {} bytes", FONT_TTF.len());
        register_font().unwrap();
        register_font().unwrap();
    }

    #[test]
    fn text_draws_pixels() {
        let mut c = Canvas::new(120, 40, WHITE);
        {
            let area = c.area().unwrap();
            draw_text(&area, "t = 2π ν ρ² ⁻³ ·", (4, 20), 18.0, &BLACK, (HPos::Left, VPos::Center)).unwrap();
            area.present().unwrap();
        }
        let dark = c.rgb().chunks_exact(3).filter(|p| p[0] < 128).count();
        assert!(dark > 100, "only {dark} dark pixels: the font drew nothing");
    }

    #[test]
    fn blit_clips_and_drops_alpha() {
        let mut c = Canvas::new(4, 3, BLACK);
        let rgba: Vec<u8> = (0..3 * 3).flat_map(|i| [i as u8 + 1, 100, 200, 7]).collect();
        c.blit_rgba(2, 1, 3, 3, &rgba);
        assert_eq!(&c.rgb()[(4 + 2) * 3..(4 + 2) * 3 + 3], &[1, 100, 200]);
        assert_eq!(&c.rgb()[(4 + 3) * 3..(4 + 3) * 3 + 3], &[2, 100, 200]);
        assert_eq!(&c.rgb()[(2 * 4 + 2) * 3..(2 * 4 + 2) * 3 + 3], &[4, 100, 200]);
        assert_eq!(&c.rgb()[..3], &[0, 0, 0]);
    }

    #[test]
    fn times_format_short() {
        assert_eq!(fmt_time(0.0), "0");
        assert_eq!(fmt_time(1.0), "1");
        assert_eq!(fmt_time(0.1 + 1e-12), "0.1");
        assert_eq!(fmt_time(4.983), "4.98");
    }
}
