//! Palette frames to the encoder's picture: 8-bit Y'CbCr 4:2:0 (I420, "yuv420p"), BT.601
//! matrix, limited ("TV") range — Y' in 16…235, Cb and Cr in 16…240 — as the stream's VUI
//! says (`h264`). Each of the 256 palette colours is converted once into a table; a frame
//! is then table lookups: Y' per pixel, Cb and Cr from the mean over each 2×2 block of the
//! exact (unrounded) values, rounded once. A picture may be larger than the frame (4:2:0
//! needs even sides, the encoder whole macroblocks): the frame's last column and row are
//! repeated into the margin.

use crate::render::palette::Palette;

/// Fixed-point scale of the chroma table (values × 2^CHROMA_BITS).
const CHROMA_BITS: u32 = 12;

/// BT.601 luma weights.
const KR: f64 = 0.299;
const KB: f64 = 0.114;

/// One palette colour (sRGB bytes) as exact limited-range BT.601 [Y', Cb, Cr].
pub fn ycbcr(rgb: [u8; 3]) -> [f64; 3] {
    let [r, g, b] = rgb.map(f64::from);
    let y = KR * r + (1.0 - KR - KB) * g + KB * b;
    [
        16.0 + 219.0 / 255.0 * y,
        128.0 + 224.0 / 255.0 * (b - y) / (2.0 * (1.0 - KB)),
        128.0 + 224.0 / 255.0 * (r - y) / (2.0 * (1.0 - KR)),
    ]
}

/// The palette's colours in Y'CbCr: Y' rounded, Cb and Cr in fixed point for averaging.
pub struct YuvTable {
    y: [u8; 256],
    cb: [u32; 256],
    cr: [u32; 256],
}

impl YuvTable {
    pub fn new(palette: &Palette) -> YuvTable {
        let mut t = YuvTable { y: [0; 256], cb: [0; 256], cr: [0; 256] };
        let scale = f64::from(1u32 << CHROMA_BITS);
        for i in 0..256 {
            let [y, cb, cr] = ycbcr(palette.rgb(i as u8));
            t.y[i] = y.round() as u8;
            t.cb[i] = (cb * scale).round() as u32;
            t.cr[i] = (cr * scale).round() as u32;
        }
        t
    }

    /// Converts a `width` × `height` frame of palette indices (top row first) into
    /// `picture`, which may be larger: its columns and rows beyond the frame repeat the
    /// frame's last ones.
    pub fn convert(&self, indices: &[u8], (width, height): (usize, usize), picture: &mut Picture) {
        assert_eq!(indices.len(), width * height, "a video frame of the wrong size");
        assert!(picture.width >= width && picture.height >= height, "a picture smaller than the frame");
        let (pw, cw, ch) = (picture.width, picture.width / 2, picture.height / 2);
        let (y_plane, rest) = picture.data.split_at_mut(pw * picture.height);
        let (u_plane, v_plane) = rest.split_at_mut(cw * ch);
        // The rounding of the mean of four: 2^CHROMA_BITS · 4 / 2.
        let half = 2u32 << CHROMA_BITS;
        for by in 0..ch {
            let rows = [(2 * by).min(height - 1), (2 * by + 1).min(height - 1)];
            for bx in 0..cw {
                let cols = [(2 * bx).min(width - 1), (2 * bx + 1).min(width - 1)];
                let (mut cb, mut cr) = (0, 0);
                for (dy, &row) in rows.iter().enumerate() {
                    for (dx, &col) in cols.iter().enumerate() {
                        let i = indices[row * width + col] as usize;
                        y_plane[(2 * by + dy) * pw + 2 * bx + dx] = self.y[i];
                        cb += self.cb[i];
                        cr += self.cr[i];
                    }
                }
                u_plane[by * cw + bx] = ((cb + half) >> (CHROMA_BITS + 2)) as u8;
                v_plane[by * cw + bx] = ((cr + half) >> (CHROMA_BITS + 2)) as u8;
            }
        }
    }
}

/// `side` rounded up to even.
pub fn even(side: usize) -> usize {
    side + (side & 1)
}

/// An I420 picture of `width` × `height` (both even): the Y' plane, then Cb, then Cr at
/// half resolution, each without padding (stride = width).
pub struct Picture {
    width: usize,
    height: usize,
    data: Vec<u8>,
}

impl Picture {
    pub fn new(width: usize, height: usize) -> Picture {
        assert!(
            width.is_multiple_of(2) && height.is_multiple_of(2) && width > 0 && height > 0,
            "an I420 picture has even sides"
        );
        Picture { width, height, data: vec![0; width * height * 3 / 2] }
    }

    /// Width and height in pixels.
    pub fn size(&self) -> (usize, usize) {
        (self.width, self.height)
    }
}

impl openh264::formats::YUVSource for Picture {
    fn dimensions(&self) -> (usize, usize) {
        (self.width, self.height)
    }

    fn strides(&self) -> (usize, usize, usize) {
        (self.width, self.width / 2, self.width / 2)
    }

    fn y(&self) -> &[u8] {
        &self.data[..self.width * self.height]
    }

    fn u(&self) -> &[u8] {
        let n = self.width * self.height;
        &self.data[n..n + n / 4]
    }

    fn v(&self) -> &[u8] {
        let n = self.width * self.height;
        &self.data[n + n / 4..]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::color::Colormap;
    use openh264::formats::YUVSource;

    #[test]
    fn bt601_limited_range_of_the_primaries_and_greys() {
        let close = |a: [f64; 3], b: [f64; 3]| (0..3).all(|c| (a[c] - b[c]).abs() < 0.01);
        assert!(close(ycbcr([0, 0, 0]), [16.0, 128.0, 128.0]));
        assert!(close(ycbcr([255, 255, 255]), [235.0, 128.0, 128.0]));
        assert!(close(ycbcr([128, 128, 128]), [16.0 + 219.0 * 128.0 / 255.0, 128.0, 128.0]));
        // BT.601's (Y', Cb, Cr) of the primaries, 8-bit studio range.
        assert!(close(ycbcr([255, 0, 0]), [81.481, 90.203, 240.0]));
        assert!(close(ycbcr([0, 255, 0]), [144.553, 53.797, 34.214]));
        assert!(close(ycbcr([0, 0, 255]), [40.966, 240.0, 109.786]));
    }

    #[test]
    fn frames_become_planes_with_2x2_chroma_means_and_the_edge_repeated_into_the_margin() {
        let palette = Palette::new(Colormap::Viridis);
        let table = YuvTable::new(&palette);
        // 3 wide, 5 high: index k at (x, y) = 10 · y + x.
        let (w, h) = (3, 5);
        let indices: Vec<u8> = (0..w * h).map(|k| (10 * (k / w) + k % w) as u8).collect();
        let y = |i: u8| ycbcr(palette.rgb(i))[0].round() as u8;
        let at = |x: usize, yy: usize| indices[yy.min(h - 1) * w + x.min(w - 1)];
        for (pw, ph) in [(even(w), even(h)), (16, 16), (32, 16)] {
            let mut picture = Picture::new(pw, ph);
            table.convert(&indices, (w, h), &mut picture);
            assert_eq!(picture.size(), (pw, ph));
            for row in 0..ph {
                for col in 0..pw {
                    assert_eq!(picture.y()[row * pw + col], y(at(col, row)), "Y' at ({col}, {row}) of {pw}×{ph}");
                }
            }
            let half = pw / 2;
            for (c, plane) in [(1, picture.u()), (2, picture.v())] {
                for by in 0..ph / 2 {
                    for bx in 0..half {
                        let block = [(0, 0), (1, 0), (0, 1), (1, 1)].map(|(dx, dy)| at(2 * bx + dx, 2 * by + dy));
                        let mean = block.iter().map(|&i| ycbcr(palette.rgb(i))[c]).sum::<f64>() / 4.0;
                        let got = plane[by * half + bx];
                        assert!(
                            (f64::from(got) - mean).abs() <= 0.5 + 1e-3,
                            "chroma {c} of ({bx}, {by}): {got} for {mean}"
                        );
                    }
                }
            }
        }
    }
}
