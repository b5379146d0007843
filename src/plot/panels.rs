//! A grid of square particle frames (the renderer's RGBA8 readbacks) composed into one
//! figure: a title, a caption above each panel, box-coordinate ticks (0, π, 2π) on the
//! outer panels, and a vertical viridis colour bar from `render::colormap`, the table
//! the renderer's shader uses.

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};
use plotters::style::FontTransform;

use super::backend::text_size;
use super::{draw_text, plot_err, text_style, Canvas};
use crate::render::colormap::viridis_rgb8;

/// Figure background and ink.
const BACKGROUND: RGBColor = WHITE;
const INK: RGBColor = RGBColor(20, 20, 20);

/// One panel: its caption and its frame (`panel_px`² RGBA8 pixels, top row first).
pub struct Panel {
    pub caption: String,
    pub rgba: Vec<u8>,
}

/// What the figure says around its panels.
pub struct PanelFigure<'a> {
    pub title: &'a str,
    /// Panels per row.
    pub cols: u32,
    /// Side of each (square) panel in pixels.
    pub panel_px: u32,
    /// Side L of the box the panels show: ticks at 0, L/2, L labelled 0, π, 2π when L = 2π.
    pub box_size: f64,
    /// Colour bar label, e.g. "speed |v|".
    pub colorbar_label: &'a str,
    /// The speeds at the bottom and top of the colour bar (the renderer's speed range).
    pub range: [f32; 2],
}

/// Pixel geometry of a panel figure; a function of the grid shape and the panel size
/// alone, so callers (and tests) know the image size before anything is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PanelLayout {
    pub width: u32,
    pub height: u32,
    pub cols: u32,
    pub rows: u32,
    pub panel_px: u32,
    /// Text size in pixels.
    pub font_px: u32,
    left: u32,
    top: u32,
    caption_h: u32,
    gap_x: u32,
    gap_y: u32,
    bar_x: u32,
    bar_w: u32,
}

impl PanelLayout {
    pub fn new(count: u32, cols: u32, panel_px: u32) -> PanelLayout {
        assert!(count > 0 && cols > 0 && panel_px > 0);
        let cols = cols.min(count);
        let rows = count.div_ceil(cols);
        let f = (panel_px / 18).clamp(11, 22);
        let pad = f / 2;
        let title_h = 2 * f;
        let caption_h = f * 3 / 2;
        let gap_x = f;
        let gap_y = f / 2;
        // y label, tick labels ("2π"), tick marks.
        let left = pad + f + 2 * f;
        // tick marks, tick labels, x label.
        let bottom = f / 3 + 3 * f + pad;
        let grid_w = cols * panel_px + (cols - 1) * gap_x;
        let grid_h = rows * (caption_h + panel_px) + (rows - 1) * gap_y;
        let bar_x = left + grid_w + 3 * f / 2;
        let bar_w = f;
        // tick marks, tick labels ("0.75"), rotated label.
        let width = bar_x + bar_w + f / 3 + 3 * f + 3 * f / 2 + pad;
        let top = pad + title_h;
        PanelLayout {
            width,
            height: top + grid_h + bottom,
            cols,
            rows,
            panel_px,
            font_px: f,
            left,
            top,
            caption_h,
            gap_x,
            gap_y,
            bar_x,
            bar_w,
        }
    }

    /// Top-left pixel of panel `i` (row-major).
    pub fn panel_origin(&self, i: u32) -> (u32, u32) {
        let (c, r) = (i % self.cols, i / self.cols);
        (
            self.left + c * (self.panel_px + self.gap_x),
            self.top + r * (self.caption_h + self.panel_px + self.gap_y) + self.caption_h,
        )
    }

    /// The colour bar's rectangle: x, y, width, height (from the first row's panel top
    /// to the last row's panel bottom).
    pub fn colorbar_rect(&self) -> (u32, u32, u32, u32) {
        let y0 = self.top + self.caption_h;
        let y1 = self.panel_origin((self.rows - 1) * self.cols).1 + self.panel_px;
        (self.bar_x, y0, self.bar_w, y1 - y0)
    }
}

/// Composes `panels` (row-major) into a figure laid out by [`PanelLayout`].
pub fn draw_panels(fig: &PanelFigure, panels: &[Panel]) -> anyhow::Result<Canvas> {
    let lay = PanelLayout::new(panels.len() as u32, fig.cols, fig.panel_px);
    let p = fig.panel_px;
    let mut canvas = Canvas::new(lay.width, lay.height, BACKGROUND);
    for (i, panel) in panels.iter().enumerate() {
        let (x, y) = lay.panel_origin(i as u32);
        canvas.blit_rgba(x, y, p, p, &panel.rgba);
    }
    // The bar: row j (top first) shows t = 1 − j/(h−1), in the renderer's colours.
    let (bx, by, bw, bh) = lay.colorbar_rect();
    for j in 0..bh {
        let t = 1.0 - j as f32 / (bh.max(2) - 1) as f32;
        let c = viridis_rgb8(t);
        for i in 0..bw {
            canvas.put(bx + i, by + j, c);
        }
    }

    let f = lay.font_px as f64;
    let fi = lay.font_px as i32;
    let tick = (lay.font_px / 3).max(2) as i32;
    let area = canvas.area()?;
    let (w, _) = area.dim_in_pixel();
    let title_size = fit(fig.title, 1.2 * f, w as f64 - f);
    draw_text(&area, fig.title, (w as i32 / 2, fi / 2 + fi), title_size, &INK, (HPos::Center, VPos::Center))?;
    // Ticks at 0, L/2, L of the box: 0, π, 2π for the paper's box.
    let two_pi = (fig.box_size - std::f64::consts::TAU).abs() < 1e-9;
    let tick_labels: [String; 3] = if two_pi {
        ["0".into(), "π".into(), "2π".into()]
    } else {
        ["0".into(), format!("{:.3}", fig.box_size / 2.0), format!("{:.3}", fig.box_size)]
    };
    let tick_px = |k: usize| ((k as u32 * p) / 2).min(p - 1) as i32;
    for (i, panel) in panels.iter().enumerate() {
        let (x, y) = lay.panel_origin(i as u32);
        let (x, y, pi) = (x as i32, y as i32, p as i32);
        let size = fit(&panel.caption, f, (p + lay.gap_x) as f64 - 2.0);
        draw_text(&area, &panel.caption, (x + pi / 2, y - fi * 3 / 4), size, &INK, (HPos::Center, VPos::Center))?;
        area.draw(&Rectangle::new([(x - 1, y - 1), (x + pi, y + pi)], INK.stroke_width(1))).map_err(plot_err)?;
        let (c, r) = (i as u32 % lay.cols, i as u32 / lay.cols);
        let last_row = r == lay.rows - 1 || i + lay.cols as usize >= panels.len();
        if last_row {
            for (k, label) in tick_labels.iter().enumerate() {
                let tx = x + tick_px(k);
                area.draw(&PathElement::new(vec![(tx, y + pi), (tx, y + pi + tick)], INK)).map_err(plot_err)?;
                draw_text(&area, label, (tx, y + pi + tick + 2), f, &INK, (HPos::Center, VPos::Top))?;
            }
            draw_text(&area, "x", (x + pi / 2, y + pi + tick + fi * 3 / 2), f, &INK, (HPos::Center, VPos::Top))?;
        }
        if c == 0 {
            for (k, label) in tick_labels.iter().enumerate() {
                let ty = y + pi - 1 - tick_px(k);
                area.draw(&PathElement::new(vec![(x - 1 - tick, ty), (x - 1, ty)], INK)).map_err(plot_err)?;
                draw_text(&area, label, (x - tick - 3, ty), f, &INK, (HPos::Right, VPos::Center))?;
            }
            draw_text(&area, "y", (x - tick - 3 - 2 * fi, y + pi / 2), f, &INK, (HPos::Center, VPos::Center))?;
        }
    }
    // Colour bar frame, ticks and label.
    let (bx, by, bw, bh) = (bx as i32, by as i32, bw as i32, bh as i32);
    area.draw(&Rectangle::new([(bx - 1, by - 1), (bx + bw, by + bh)], INK.stroke_width(1))).map_err(plot_err)?;
    let [lo, hi] = fig.range;
    for k in 0..=4 {
        let t = k as f32 / 4.0;
        let ty = by + bh - 1 - ((bh - 1) as f32 * t).round() as i32;
        area.draw(&PathElement::new(vec![(bx + bw, ty), (bx + bw + tick, ty)], INK)).map_err(plot_err)?;
        let v = lo + t * (hi - lo);
        let label = format!("{v}");
        draw_text(&area, &label, (bx + bw + tick + 3, ty), f, &INK, (HPos::Left, VPos::Center))?;
    }
    let label_x = bx + bw + tick + 3 + 3 * fi + fi / 2;
    let style = text_style(f, &INK, (HPos::Center, VPos::Center)).transform(FontTransform::Rotate270);
    area.draw_text(fig.colorbar_label, &style, (label_x, by + bh / 2)).map_err(plot_err)?;
    area.present().map_err(plot_err)?;
    drop(area);
    Ok(canvas)
}

/// `size`, lowered so that `text` is at most `max_width` pixels wide.
fn fit(text: &str, size: f64, max_width: f64) -> f64 {
    let (w, _) = text_size(text, size);
    if w as f64 > max_width && w > 0 {
        size * max_width / w as f64
    } else {
        size
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_fits_panels_and_bar() {
        for (count, cols, px) in [(6, 3, 360), (3, 3, 128), (5, 3, 100), (1, 1, 64)] {
            let lay = PanelLayout::new(count, cols, px);
            for i in 0..count {
                let (x, y) = lay.panel_origin(i);
                assert!(x + px < lay.bar_x && y + px < lay.height, "{count} {cols} {px}: panel {i}");
            }
            let (bx, by, bw, bh) = lay.colorbar_rect();
            assert!(bx + bw < lay.width && by + bh < lay.height && bh >= px);
        }
    }

    #[test]
    fn panels_and_bar_land_where_the_layout_says() {
        let px = 40;
        let panels: Vec<Panel> = (0..2u8)
            .map(|i| Panel { caption: format!("t = {i}"), rgba: [10 + i, 20, 30, 255].repeat((px * px) as usize) })
            .collect();
        let fig = PanelFigure {
            title: "test",
            cols: 2,
            panel_px: px,
            box_size: std::f64::consts::TAU,
            colorbar_label: "speed",
            range: [0.0, 1.0],
        };
        let canvas = draw_panels(&fig, &panels).unwrap();
        let lay = PanelLayout::new(2, 2, px);
        assert_eq!((canvas.width, canvas.height), (lay.width, lay.height));
        let at = |x: u32, y: u32| {
            let i = ((y * canvas.width + x) * 3) as usize;
            [canvas.rgb()[i], canvas.rgb()[i + 1], canvas.rgb()[i + 2]]
        };
        let (x, y) = lay.panel_origin(1);
        assert_eq!(at(x + px / 2, y + px / 2), [11, 20, 30]);
        let (bx, by, bw, bh) = lay.colorbar_rect();
        assert_eq!(at(bx + bw / 2, by), viridis_rgb8(1.0));
        assert_eq!(at(bx + bw / 2, by + bh - 1), viridis_rgb8(0.0));
    }
}
