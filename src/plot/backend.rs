//! [`TextBackend`]: plotters' `BitMapBackend` with its text drawn by ab_glyph directly from
//! the embedded font. plotters 0.3.7's own ab_glyph text path places each glyph at the pen
//! position without its left side bearing (so "t = 0" reads "t= 0"); this one lays glyphs
//! out by advance, bearing and kerning, anchors the whole line, and honours rotations.

use std::sync::OnceLock;

use ab_glyph::{point, Font, FontRef, Glyph, PxScale, ScaleFont};
use plotters::prelude::*;
use plotters_backend::text_anchor::{HPos, VPos};
use plotters_backend::{BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingErrorKind};

use super::FONT_TTF;

/// The embedded font, parsed once.
pub fn font() -> &'static FontRef<'static> {
    static FONT: OnceLock<FontRef<'static>> = OnceLock::new();
    FONT.get_or_init(|| {
        FontRef::try_from_slice(FONT_TTF).expect("the embedded font assets/fonts/DejaVuSans-subset.ttf parses")
    })
}

/// A line of text laid out at the origin: the box is [0, width] × [0, height] with the
/// baseline at `ascent`.
struct Line {
    glyphs: Vec<Glyph>,
    width: f32,
    height: f32,
}

/// Lays `text` out at `size` pixels (the font's ascent − descent, as plotters sizes fonts).
fn layout(text: &str, size: f64) -> Line {
    let scale = PxScale::from(size as f32);
    let f = font().as_scaled(scale);
    let ascent = f.ascent();
    let mut caret = 0.0f32;
    let mut prev = None;
    let mut glyphs = Vec::with_capacity(text.len());
    for c in text.chars() {
        let id = f.glyph_id(c);
        if let Some(p) = prev {
            caret += f.kern(p, id);
        }
        glyphs.push(id.with_scale_and_position(scale, point(caret, ascent)));
        caret += f.h_advance(id);
        prev = Some(id);
    }
    Line { glyphs, width: caret, height: ascent - f.descent() }
}

/// The width and height in whole pixels that `text` takes at `size`.
pub fn text_size(text: &str, size: f64) -> (u32, u32) {
    let l = layout(text, size);
    (l.width.ceil().max(0.0) as u32, l.height.ceil().max(0.0) as u32)
}

/// `BitMapBackend` with correct text (see the module note); everything else is delegated.
pub struct TextBackend<'a> {
    inner: BitMapBackend<'a>,
}

impl<'a> TextBackend<'a> {
    /// Over an RGB8 buffer of `size.0 × size.1` pixels.
    pub fn with_buffer(buf: &'a mut [u8], size: (u32, u32)) -> TextBackend<'a> {
        TextBackend { inner: BitMapBackend::with_buffer(buf, size) }
    }
}

type Result<E> = std::result::Result<(), DrawingErrorKind<E>>;

impl DrawingBackend for TextBackend<'_> {
    type ErrorType = <BitMapBackend<'static> as DrawingBackend>::ErrorType;

    fn get_size(&self) -> (u32, u32) {
        self.inner.get_size()
    }

    fn ensure_prepared(&mut self) -> Result<Self::ErrorType> {
        self.inner.ensure_prepared()
    }

    fn present(&mut self) -> Result<Self::ErrorType> {
        self.inner.present()
    }

    fn draw_pixel(&mut self, point: BackendCoord, color: BackendColor) -> Result<Self::ErrorType> {
        self.inner.draw_pixel(point, color)
    }

    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<Self::ErrorType> {
        self.inner.draw_line(from, to, style)
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<Self::ErrorType> {
        self.inner.draw_rect(upper_left, bottom_right, style, fill)
    }

    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<Self::ErrorType> {
        self.inner.draw_path(path, style)
    }

    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Result<Self::ErrorType> {
        self.inner.draw_circle(center, radius, style, fill)
    }

    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> Result<Self::ErrorType> {
        self.inner.fill_polygon(vert, style)
    }

    fn blit_bitmap(&mut self, pos: BackendCoord, size: (u32, u32), src: &[u8]) -> Result<Self::ErrorType> {
        self.inner.blit_bitmap(pos, size, src)
    }

    fn estimate_text_size<TStyle: BackendTextStyle>(
        &self,
        text: &str,
        style: &TStyle,
    ) -> std::result::Result<(u32, u32), DrawingErrorKind<Self::ErrorType>> {
        Ok(text_size(text, style.size()))
    }

    fn draw_text<TStyle: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &TStyle,
        pos: BackendCoord,
    ) -> Result<Self::ErrorType> {
        let color = style.color();
        if color.alpha == 0.0 || text.is_empty() {
            return Ok(());
        }
        let line = layout(text, style.size());
        let anchor = style.anchor();
        let dx = match anchor.h_pos {
            HPos::Left => 0.0,
            HPos::Center => -line.width / 2.0,
            HPos::Right => -line.width,
        };
        let dy = match anchor.v_pos {
            VPos::Top => 0.0,
            VPos::Center => -line.height / 2.0,
            VPos::Bottom => -line.height,
        };
        let trans = style.transform();
        let (w, h) = self.get_size();
        let mut pixels = Vec::new();
        for mut g in line.glyphs {
            g.position.x += dx;
            g.position.y += dy;
            let Some(outline) = font().outline_glyph(g) else { continue };
            let b = outline.px_bounds();
            outline.draw(|x, y, coverage| {
                if coverage > 0.0 {
                    pixels.push((b.min.x as i32 + x as i32, b.min.y as i32 + y as i32, coverage));
                }
            });
        }
        for (x, y, coverage) in pixels {
            let (x, y) = trans.transform(x, y);
            let (x, y) = (pos.0 + x, pos.1 + y);
            if x >= 0 && y >= 0 && (x as u32) < w && (y as u32) < h {
                let c = BackendColor { alpha: color.alpha * coverage.min(1.0) as f64, rgb: color.rgb };
                self.inner.draw_pixel((x, y), c)?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bearings_and_spaces_take_room() {
        let (w_eq, h) = text_size("t = 0", 20.0);
        let (w_tight, _) = text_size("t=0", 20.0);
        assert!(w_eq > w_tight + 8, "the spaces add width: {w_eq} vs {w_tight}");
        assert!((20..=26).contains(&h), "height {h}");
        // Every character of the figures has a glyph (none maps to .notdef).
        for c in "Taylor–Green t = 2π ν ρ² U₀ ⁻¹²³⁴⁵⁶⁷⁸⁹⁰ · √ ‖ − ≈ …".chars().filter(|c| !c.is_whitespace())
        {
            assert_ne!(font().glyph_id(c).0, 0, "no glyph for {c:?}");
        }
    }
}
