//! Value parsers of the command line's numbers. Scene files run every value through the
//! same parser (src/scene/file.rs), so a range is refused with the flag's name on the
//! command line and with the file, line and key in a scene. Numeric flags allow a leading
//! `-`, so a negative value reaches its parser instead of reading as an unknown flag.

use crate::config::MIN_SIDE;

/// The smallest particle count: an `MIN_SIDE` × `MIN_SIDE` lattice.
pub const MIN_PARTICLES: u32 = MIN_SIDE * MIN_SIDE;

fn whole(s: &str, min: u32, what: &str) -> Result<u32, String> {
    let bad = || format!("expected a whole number from {min} to {}{what}", u32::MAX);
    let v: u64 = s.trim().parse().map_err(|_| bad())?;
    u32::try_from(v).ok().filter(|v| *v >= min).ok_or_else(bad)
}

fn number(s: &str) -> Result<f64, String> {
    s.trim().parse::<f64>().map_err(|_| "expected a number".to_string())
}

/// A particle count: at least `MIN_PARTICLES`.
pub fn particles(s: &str) -> Result<u32, String> {
    whole(s, MIN_PARTICLES, &format!(" (at least an {MIN_SIDE}×{MIN_SIDE} lattice)"))
}

/// A count of at least 1 (frames, substeps, pixels, repeats, an interval).
pub fn at_least_one(s: &str) -> Result<u32, String> {
    whole(s, 1, "")
}

/// A count of at least 2 (the Jacobi cap: two iterations are always done).
pub fn at_least_two(s: &str) -> Result<u32, String> {
    whole(s, crate::config::MIN_ITERATIONS, "")
}

/// A finite number ≥ 0 (a viscosity, a coefficient).
pub fn non_negative(s: &str) -> Result<f64, String> {
    let v = number(s)?;
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err("expected a finite number ≥ 0".into())
    }
}

/// A finite number > 0 (a time step, a duration, a tolerance).
pub fn positive(s: &str) -> Result<f64, String> {
    let v = number(s)?;
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err("expected a finite number > 0".into())
    }
}

/// A number in [0, 1].
pub fn fraction(s: &str) -> Result<f64, String> {
    let v = number(s)?;
    if (0.0..=1.0).contains(&v) {
        Ok(v)
    } else {
        Err("expected a number from 0 to 1".into())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_are_refused_with_what_is_allowed() {
        assert_eq!(particles("64"), Ok(64));
        assert!(particles("63").unwrap_err().contains("from 64 to 4294967295"));
        assert!(particles("-5").unwrap_err().starts_with("expected a whole number"));
        assert_eq!(at_least_one("4294967295"), Ok(u32::MAX));
        assert!(at_least_one("4294967296").unwrap_err().contains("from 1 to 4294967295"));
        assert!(at_least_one("0").is_err());
        assert!(at_least_one("1.5").is_err());
        assert!(at_least_two("1").is_err());
        assert_eq!(non_negative("0"), Ok(0.0));
        for bad in ["inf", "-inf", "NaN", "-0.1", "x"] {
            assert!(non_negative(bad).is_err(), "{bad}");
        }
        assert_eq!(positive("1e-3"), Ok(1e-3));
        for bad in ["0", "-1", "inf", "nan"] {
            assert!(positive(bad).is_err(), "{bad}");
        }
        assert_eq!(fraction("1"), Ok(1.0));
        assert!(fraction("1.01").is_err() && fraction("nan").is_err());
    }
}
