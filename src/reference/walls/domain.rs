//! The simulation domain of the wall reference: per axis either periodic with a period L
//! (minimum image, positions wrapped into [0, L)) or bounded (plain differences, no wrap;
//! solid walls made of boundary particles keep the fluid in).
//!
//! On a periodic axis the arithmetic is exactly that of [`crate::reference::min_image`]
//! and [`crate::reference::iisph::wrap`], so a domain periodic on both axes reproduces the
//! periodic reference bit for bit.

use crate::reference::iisph::wrap;
use crate::reference::min_image;

/// Per-axis extent: `period[a] = Some(L)` makes axis a periodic on [0, L); `None` leaves
/// it bounded.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Domain {
    /// Period of each axis (x, y), or `None` for a bounded axis.
    pub period: [Option<f64>; 2],
}

impl Domain {
    /// The periodic square [0, L)², the domain of the Taylor–Green reference.
    pub fn periodic_square(l: f64) -> Self {
        Domain { period: [Some(l), Some(l)] }
    }

    /// Both axes bounded (a closed or open tank).
    pub fn bounded() -> Self {
        Domain { period: [None, None] }
    }

    /// x_i − x_j with the minimum image on periodic axes only.
    pub fn difference(&self, xi: [f64; 2], xj: [f64; 2]) -> [f64; 2] {
        let d = |a: usize| {
            let d = xi[a] - xj[a];
            match self.period[a] {
                Some(l) => min_image(d, l),
                None => d,
            }
        };
        [d(0), d(1)]
    }

    /// A position wrapped into [0, L) on periodic axes, unchanged on bounded ones.
    pub fn wrap(&self, x: [f64; 2]) -> [f64; 2] {
        let w = |a: usize| match self.period[a] {
            Some(l) => wrap(x[a], l),
            None => x[a],
        };
        [w(0), w(1)]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn minimum_image_only_on_periodic_axes() {
        let d = Domain { period: [Some(10.0), None] };
        assert_eq!(d.difference([0.1, 0.1], [9.9, 9.9]), [min_image(0.1 - 9.9, 10.0), 0.1 - 9.9]);
        assert_eq!(d.wrap([10.5, 10.5]), [wrap(10.5, 10.0), 10.5]);
        assert_eq!(Domain::bounded().wrap([-1.0, 12.0]), [-1.0, 12.0]);
    }
}
