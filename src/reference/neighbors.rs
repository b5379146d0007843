//! Brute-force O(N²) periodic neighbour search for the CPU reference, with the kernel
//! values of each pair precomputed, in D = 2 or 3 dimensions (the kernel normalised in D).

use crate::kernel::{grad_w, w_in, SUPPORT_OVER_H};

/// Minimum-image wrap of one coordinate difference into [−L/2, L/2).
pub fn min_image(d: f64, l: f64) -> f64 {
    let mut r = d - l * (d / l + 0.5).floor();
    // Guard the half-open interval against rounding at its ends.
    if r >= 0.5 * l {
        r -= l;
    } else if r < -0.5 * l {
        r += l;
    }
    r
}

/// One neighbour j of a particle i, with the pair quantities the solver needs, in D
/// dimensions (2 unless named).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Neighbor<const D: usize = 2> {
    /// Index of the neighbour (i itself is included, with r = 0).
    pub j: usize,
    /// x_ij = x_i − x_j, minimum image.
    pub xij: [f64; D],
    /// |x_ij|.
    pub r: f64,
    /// W(|x_ij|, h).
    pub w: f64,
    /// ∇_i W_ij = grad_w(x_ij, h) (zero for j = i).
    pub grad_w: [f64; D],
}

/// For every particle i, all j (i included) with minimum-image |x_ij| < 2h in the
/// periodic box [0, L)^D, in increasing j. The relation is symmetric.
pub fn brute_force<const D: usize>(x: &[[f64; D]], box_size: f64, h: f64) -> Vec<Vec<Neighbor<D>>> {
    let support = SUPPORT_OVER_H * h;
    x.iter()
        .map(|xi| {
            x.iter()
                .enumerate()
                .filter_map(|(j, xj)| {
                    let xij: [f64; D] = std::array::from_fn(|k| min_image(xi[k] - xj[k], box_size));
                    let r = xij.iter().map(|c| c * c).fold(0.0, |s, t| s + t).sqrt();
                    (r < support).then(|| Neighbor { j, xij, r, w: w_in(D, r, h), grad_w: grad_w(xij, h) })
                })
                .collect()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn min_image_range() {
        let l = 2.0;
        for (d, e) in [(0.3, 0.3), (1.2, -0.8), (-1.2, 0.8), (1.0, -1.0), (-1.0, -1.0), (4.5, 0.5)] {
            let r = min_image(d, l);
            assert!((r - e).abs() < 1e-12, "min_image({d}) = {r}, want {e}");
            assert!((-1.0..1.0).contains(&r));
        }
    }

    #[test]
    fn neighbours_across_the_boundary() {
        let l = 10.0;
        let x = [[0.1, 5.0], [9.9, 5.0], [5.0, 5.0]];
        let nb = brute_force(&x, l, 0.5);
        let js: Vec<usize> = nb[0].iter().map(|n| n.j).collect();
        assert_eq!(js, vec![0, 1]);
        assert!((nb[0][1].xij[0] - 0.2).abs() < 1e-12);
        assert_eq!(nb[2].len(), 1);
    }
}
