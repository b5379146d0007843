//! Brute-force O(N²) periodic neighbour search for the CPU reference, with the kernel
//! values of each pair precomputed.

use crate::kernel::{grad_w, w, SUPPORT_OVER_H};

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

/// One neighbour j of a particle i, with the pair quantities the solver needs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Neighbor {
    /// Index of the neighbour (i itself is included, with r = 0).
    pub j: usize,
    /// x_ij = x_i − x_j, minimum image.
    pub xij: [f64; 2],
    /// |x_ij|.
    pub r: f64,
    /// W(|x_ij|, h).
    pub w: f64,
    /// ∇_i W_ij = grad_w(x_ij, h) (zero for j = i).
    pub grad_w: [f64; 2],
}

/// For every particle i, all j (i included) with minimum-image |x_ij| < 2h, in
/// increasing j. The relation is symmetric.
pub fn brute_force(x: &[[f64; 2]], box_size: f64, h: f64) -> Vec<Vec<Neighbor>> {
    let support = SUPPORT_OVER_H * h;
    x.iter()
        .map(|xi| {
            x.iter()
                .enumerate()
                .filter_map(|(j, xj)| {
                    let xij = [min_image(xi[0] - xj[0], box_size), min_image(xi[1] - xj[1], box_size)];
                    let r = (xij[0] * xij[0] + xij[1] * xij[1]).sqrt();
                    (r < support).then(|| Neighbor { j, xij, r, w: w(r, h), grad_w: grad_w(xij, h) })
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
