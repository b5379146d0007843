//! Where the world lands in a frame: `ViewRect` is the world rectangle a frame shows,
//! `FrameMapping` the map from world units to the render target's NDC and to the frame's
//! pixels, with the disc radius and the target's margin.
//!
//! Invariants: one scale for both axes (pixels per world unit), so discs stay round; the
//! view is as large as the frame allows and centred on the axis it does not fill, which
//! leaves background bars of equal width on either side; on the axis it fills (both, when
//! the view and the frame have the same aspect ratio) the view's edges are the frame's
//! edges exactly. The frame lies `margin` pixels in from each side of the target texture.

use crate::render::particles::{RenderSettings, MIN_DIAMETER_PX};

/// An axis-aligned world rectangle [min, max] (per axis, min < max).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ViewRect {
    pub min: [f32; 2],
    pub max: [f32; 2],
}

impl ViewRect {
    /// The square [0, side]².
    pub fn square(side: f32) -> ViewRect {
        ViewRect { min: [0.0, 0.0], max: [side, side] }
    }

    /// [0, size[0]] × [0, size[1]].
    pub fn from_size(size: [f32; 2]) -> ViewRect {
        ViewRect { min: [0.0, 0.0], max: size }
    }

    /// The smallest rectangle holding `self` and every disc of `radius` around `points`.
    pub fn covering(self, points: impl IntoIterator<Item = [f32; 2]>, radius: f32) -> ViewRect {
        let mut r = self;
        for p in points {
            r.min = [0, 1].map(|a| r.min[a].min(p[a] - radius));
            r.max = [0, 1].map(|a| r.max[a].max(p[a] + radius));
        }
        r
    }

    /// Width and height in world units.
    pub fn size(&self) -> [f32; 2] {
        [self.max[0] - self.min[0], self.max[1] - self.min[1]]
    }

    /// Whether both sides are finite and positive.
    pub fn is_valid(&self) -> bool {
        self.size().iter().all(|s| s.is_finite() && *s > 0.0)
    }
}

/// World → NDC of a target texture whose frame lies `margin` pixels in from each side,
/// and the discs' radius in world units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameMapping {
    /// Disc radius in world units (at least `MIN_DIAMETER_PX` / 2 pixels).
    pub radius: f32,
    /// Pixels of the target texture around the frame on each side.
    pub margin: u32,
    /// Frame pixels per world unit, on both axes.
    pub px_per_unit: f32,
    /// ndc = world · ndc_scale + ndc_offset, per axis (y up).
    pub ndc_scale: [f32; 2],
    pub ndc_offset: [f32; 2],
    width: u32,
    height: u32,
}

impl FrameMapping {
    /// The margin is what keeps every vertex inside the clip volume: a disc's triangle
    /// reaches 2 radii from its centre, which lies in the view, so 2 radii in pixels and
    /// one for rounding; less where a texture of `max_side` leaves no room (then the discs
    /// at the edges are clipped: the same pixels, drawn more slowly on lavapipe).
    pub fn new(settings: &RenderSettings, max_side: u32) -> Self {
        let (width, height) = (settings.width, settings.height);
        let view = settings.view;
        let span = view.size();
        let fit = [width as f32 / span[0], height as f32 / span[1]];
        let px_per_unit = fit[0].min(fit[1]);
        let radius = 0.5 * settings.disc_diameter.max(MIN_DIAMETER_PX / px_per_unit);
        let reach = (2.0 * radius * px_per_unit).ceil() as u32 + 1;
        let margin = reach.min(max_side.saturating_sub(width.max(height)) / 2);
        let frame = [width as f32, height as f32];
        let mut ndc_scale = [0.0; 2];
        let mut ndc_offset = [0.0; 2];
        for a in 0..2 {
            // The axis the view fills has no bar (exactly: not a rounding residue).
            let bar = if fit[a] == px_per_unit { 0.0 } else { 0.5 * (frame[a] - span[a] * px_per_unit) };
            let side = frame[a] + (2 * margin) as f32;
            // Window coordinate (from the left or the bottom) of a world coordinate:
            // (ndc + 1) · side / 2 = world · px_per_unit + origin.
            let origin = margin as f32 + bar - view.min[a] * px_per_unit;
            ndc_scale[a] = 2.0 * px_per_unit / side;
            ndc_offset[a] = (2.0 * origin) / side - 1.0;
        }
        FrameMapping { radius, margin, px_per_unit, ndc_scale, ndc_offset, width, height }
    }

    /// The NDC of a world point, as the vertex shader computes it.
    pub fn ndc(&self, world: [f32; 2]) -> [f32; 2] {
        [0, 1].map(|a| world[a] * self.ndc_scale[a] + self.ndc_offset[a])
    }

    /// Where a world point lands in the frame, in pixels from its top-left corner (x right,
    /// y down; pixel (col, row) is [col, col + 1) × [row, row + 1)).
    pub fn pixel(&self, world: [f32; 2]) -> [f32; 2] {
        let [nx, ny] = self.ndc(world);
        let m = self.margin as f32;
        let (side_w, side_h) = (self.width as f32 + 2.0 * m, self.height as f32 + 2.0 * m);
        [(nx + 1.0) * 0.5 * side_w - m, (1.0 - ny) * 0.5 * side_h - m]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const L: f32 = std::f32::consts::TAU;

    fn settings(width: u32, height: u32, view: ViewRect, disc_diameter: f32) -> RenderSettings {
        RenderSettings { width, height, view, disc_diameter }
    }

    fn square(size: u32, disc_diameter: f32) -> RenderSettings {
        settings(size, size, ViewRect::square(L), disc_diameter)
    }

    /// The NDC of the three corners of a disc centred at `c` (as `vs_main` places them).
    fn corners(m: &FrameMapping, c: [f32; 2]) -> [[f32; 2]; 3] {
        let s3 = 1.7320509f32;
        [[0.0, 2.0], [-s3, -1.0], [s3, -1.0]].map(|k| m.ndc([c[0] + k[0] * m.radius, c[1] + k[1] * m.radius]))
    }

    #[test]
    fn every_corner_of_a_disc_in_the_view_is_inside_the_clip_volume() {
        let views = [ViewRect::square(L), ViewRect { min: [-0.2, -0.2], max: [4.2, 3.0] }];
        let frames = [(1024, 1024), (1024, 1024), (64, 64), (256, 256), (7, 7), (400, 300), (300, 200), (90, 400)];
        let diameters = [L / 77.0, L / 1000.0, L / 110.0, L / 39.0, L / 3.0, 0.05, 0.1, 0.3];
        for view in views {
            for (&(w, h), &diameter) in frames.iter().zip(&diameters) {
                let m = FrameMapping::new(&settings(w, h, view, diameter), 16384);
                let [x0, y0] = view.min;
                let [x1, y1] = view.max;
                let ends = [[x0, y0], [x1, y1], [x0, y1], [x1, y0], [0.5 * (x0 + x1), y1], [x1 * (1.0 - 1e-7), y0]];
                for c in ends {
                    for k in corners(&m, c) {
                        assert!(
                            k.iter().all(|v| v.abs() < 1.0),
                            "{w}×{h} px, diameter {diameter}, centre {c:?}: {k:?}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn the_box_maps_onto_the_frame_inside_its_margin() {
        let m = FrameMapping::new(&square(1024, L / 77.0), 16384);
        // Disc radius 6.65 px: corners 13.3 px out, so a margin of 15 px.
        assert_eq!(m.margin, 15);
        let side = 1024.0 + 2.0 * 15.0;
        let window = |world: f32| (m.ndc([world, world])[0] + 1.0) * side / 2.0;
        assert!((window(0.0) - 15.0).abs() < 1e-3 && (window(L) - 1039.0).abs() < 1e-3);
        assert_eq!(m.ndc_scale[0], m.ndc_scale[1]);
        assert_eq!(m.ndc_offset[0], m.ndc_offset[1]);
    }

    #[test]
    fn the_margin_shrinks_to_fit_the_largest_texture() {
        assert_eq!(FrameMapping::new(&square(16384, L / 100.0), 16384).margin, 0);
        assert_eq!(FrameMapping::new(&square(16380, L / 100.0), 16384).margin, 2);
        let m = FrameMapping::new(&square(16384, L / 100.0), 16384);
        assert!((m.ndc([0.0, 0.0])[0] + 1.0).abs() < 1e-6 && (m.ndc([L, L])[0] - 1.0).abs() < 1e-6);
        let wide = settings(16380, 100, ViewRect::from_size([163.8, 1.0]), 0.01);
        assert_eq!(FrameMapping::new(&wide, 16384).margin, 2, "the long side decides");
    }

    #[test]
    fn a_view_of_the_frames_ratio_fills_it_and_another_is_centred_between_bars() {
        // 4 × 3 into 400 × 300: 100 px per unit, corners on the frame's corners.
        let view = ViewRect::from_size([4.0, 3.0]);
        let m = FrameMapping::new(&settings(400, 300, view, 0.05), 16384);
        assert_eq!(m.px_per_unit, 100.0);
        let near = |a: [f32; 2], b: [f32; 2]| (0..2).all(|k| (a[k] - b[k]).abs() < 1e-3);
        assert!(near(m.pixel([0.0, 0.0]), [0.0, 300.0]), "{:?}", m.pixel([0.0, 0.0]));
        assert!(near(m.pixel([4.0, 3.0]), [400.0, 0.0]));
        assert!(near(m.pixel([1.0, 2.0]), [100.0, 100.0]));
        // Into 300 × 200: 66.7 px per unit by the height, 33.3 px bars left and right.
        let m = FrameMapping::new(&settings(300, 200, view, 0.05), 16384);
        assert!((m.px_per_unit - 200.0 / 3.0).abs() < 1e-4);
        assert!(near(m.pixel([0.0, 0.0]), [50.0 / 3.0, 200.0]), "{:?}", m.pixel([0.0, 0.0]));
        assert!(near(m.pixel([4.0, 3.0]), [300.0 - 50.0 / 3.0, 0.0]));
        // A tall frame: bars above and below; a view not at the origin.
        let view = ViewRect { min: [-1.0, 2.0], max: [1.0, 3.0] };
        let m = FrameMapping::new(&settings(100, 100, view, 0.05), 16384);
        assert!(near(m.pixel([-1.0, 3.0]), [0.0, 25.0]) && near(m.pixel([1.0, 2.0]), [100.0, 75.0]));
    }

    #[test]
    fn covering_grows_the_view_around_discs_outside_it() {
        let v = ViewRect::from_size([4.0, 3.0]).covering([[-0.5, 1.0], [4.25, -0.25], [2.0, 2.0]], 0.25);
        assert_eq!(v, ViewRect { min: [-0.75, -0.5], max: [4.5, 3.0] });
        assert!(v.is_valid() && !ViewRect::from_size([0.0, 1.0]).is_valid());
        assert_eq!(ViewRect::square(2.0).covering([], 1.0), ViewRect::square(2.0));
    }
}
