//! A frame's size in pixels as the command line gives it (`render --size`, `validate
//! --png-size`): `N`, the long side, with the short side following the domain's aspect
//! ratio, or `WxH` exactly (`cli::values::frame_size` parses both). `resolve` turns it
//! into the frame's width and height for a domain.
//!
//! Invariants: a resolved side is at least 1 (2 for a video's rounded short side); `N` on
//! a square domain is N × N; `WxH` is never changed (the mapping centres a domain of
//! another aspect ratio between background bars, src/render/mapping.rs).

use std::fmt;

/// `--size N` or `--size WxH`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrameSize {
    /// The long side in pixels.
    Long(u32),
    /// Width and height in pixels.
    Exact { width: u32, height: u32 },
}

impl FrameSize {
    /// Whether every side given is at least 1 pixel.
    pub fn is_valid(self) -> bool {
        match self {
            FrameSize::Long(n) => n >= 1,
            FrameSize::Exact { width, height } => width >= 1 && height >= 1,
        }
    }

    /// (width, height) of frames of a domain `domain` (its extent per axis, both > 0).
    /// `Long(n)`: n along the domain's longer axis; the short side n · short / long
    /// rounded to the nearest whole number ≥ 1, or with `even` (a video: 4:2:0 needs even
    /// sides) to the nearest even number ≥ 2; on a square domain n × n. `Exact`: as given.
    pub fn resolve(self, domain: [f64; 2], even: bool) -> (u32, u32) {
        let n = match self {
            FrameSize::Exact { width, height } => return (width, height),
            FrameSize::Long(n) => n,
        };
        let [lx, ly] = domain;
        if lx == ly {
            return (n, n);
        }
        let short = f64::from(n) * lx.min(ly) / lx.max(ly);
        let short = if even { ((short / 2.0).round() * 2.0).max(2.0) } else { short.round().max(1.0) };
        let short = short.min(f64::from(u32::MAX)) as u32;
        if lx > ly {
            (n, short)
        } else {
            (short, n)
        }
    }
}

impl fmt::Display for FrameSize {
    /// `N` or `WxH`, as parsed.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FrameSize::Long(n) => write!(f, "{n}"),
            FrameSize::Exact { width, height } => write!(f, "{width}x{height}"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_long_side_follows_the_domain_and_wxh_is_kept() {
        let dam = [4.0, 3.0];
        let tank = [1.0, 1.25];
        assert_eq!(FrameSize::Long(400).resolve(dam, false), (400, 300));
        assert_eq!(FrameSize::Long(1024).resolve(dam, false), (1024, 768));
        assert_eq!(FrameSize::Long(1024).resolve(tank, false), (819, 1024));
        assert_eq!(FrameSize::Long(1024).resolve(tank, true), (820, 1024), "819.2 to the nearest even");
        assert_eq!(FrameSize::Long(101).resolve(dam, true), (101, 76), "75.75: the long side as given");
        assert_eq!(FrameSize::Long(65).resolve([5.0, 5.0], true), (65, 65), "a square stays square");
        assert_eq!(FrameSize::Long(1).resolve([100.0, 1.0], false), (1, 1));
        assert_eq!(FrameSize::Long(1).resolve([100.0, 1.0], true), (1, 2));
        let exact = FrameSize::Exact { width: 300, height: 200 };
        assert_eq!(exact.resolve(dam, true), (300, 200));
        assert_eq!(exact.to_string(), "300x200");
        assert_eq!(FrameSize::Long(1024).to_string(), "1024");
        assert!(!FrameSize::Long(0).is_valid() && !FrameSize::Exact { width: 3, height: 0 }.is_valid());
    }
}
