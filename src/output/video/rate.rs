//! A video's frame rate as an exact ratio of integers: `num / den` frames per second in
//! lowest terms (`--fps`, read by `cli::values::frame_rate`). The MP4 stores it as it is:
//! timescale `num` ticks per second, every frame `den` ticks long, so 30000/1001 is
//! NTSC's 29.97 exactly. Invariant: 0 < num/den ≤ `MAX_FPS`, both below 2³².

use std::fmt;

/// The highest frame rate accepted. Displays refresh at a few hundred hertz at most; a
/// rate above 1000 (a frame shorter than a millisecond) is taken for a typo.
pub const MAX_FPS: u32 = 1000;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FrameRate {
    num: u32,
    den: u32,
}

impl FrameRate {
    /// `num / den` frames per second, reduced; refused unless 0 < num/den ≤ `MAX_FPS`.
    pub fn new(num: u64, den: u64) -> Result<FrameRate, String> {
        if den == 0 {
            return Err("the denominator of a frame rate must be ≥ 1".into());
        }
        if num == 0 {
            return Err("the frame rate must be above 0".into());
        }
        let g = gcd(num, den);
        let (num, den) = (num / g, den / g);
        if num > u64::from(MAX_FPS) * den {
            return Err(format!("{num}/{den} is above {MAX_FPS} frames per second"));
        }
        match (u32::try_from(num), u32::try_from(den)) {
            (Ok(num), Ok(den)) => Ok(FrameRate { num, den }),
            _ => Err(format!("{num}/{den}: numerator and denominator must be below 2³²")),
        }
    }

    /// The numerator: the MP4's ticks per second.
    pub fn num(self) -> u32 {
        self.num
    }

    /// The denominator: ticks per frame.
    pub fn den(self) -> u32 {
        self.den
    }

    /// Frames per second, rounded to the nearest f64.
    pub fn as_f64(self) -> f64 {
        f64::from(self.num) / f64::from(self.den)
    }
}

impl Default for FrameRate {
    fn default() -> Self {
        FrameRate { num: 60, den: 1 }
    }
}

/// `60` or `30000/1001`.
impl fmt::Display for FrameRate {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.den {
            1 => write!(f, "{}", self.num),
            den => write!(f, "{}/{den}", self.num),
        }
    }
}

/// In run.json as its text, `"60"` or `"30000/1001"` (exact, unlike a float).
impl serde::Serialize for FrameRate {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

fn gcd(mut a: u64, mut b: u64) -> u64 {
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rates_are_reduced_and_bounded() {
        let r = FrameRate::new(60000, 2002).unwrap();
        assert_eq!((r.num(), r.den()), (30000, 1001));
        assert_eq!(r.to_string(), "30000/1001");
        assert_eq!(FrameRate::new(120, 2).unwrap().to_string(), "60");
        assert_eq!(FrameRate::default(), FrameRate::new(60, 1).unwrap());
        assert!((r.as_f64() - 29.97003).abs() < 1e-5);
        assert!(FrameRate::new(1000, 1).is_ok());
        for (num, den, why) in [
            (0, 1, "above 0"),
            (30, 0, "denominator"),
            (1001, 1, "above 1000"),
            (5_000_000_000, 5_000_000_001, "below 2³²"),
        ] {
            let e = FrameRate::new(num, den).expect_err(why);
            assert!(e.contains(why), "{num}/{den}: {e}");
        }
    }
}
