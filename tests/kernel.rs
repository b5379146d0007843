//! Properties of the cubic spline kernel (`iisph::kernel`) on its own and on the
//! Taylor–Green lattice (`iisph::scene::taylor_green`), in 2D, and in 3D on its own and on
//! the cubic lattice.

use iisph::kernel::{dw_dr, dw_dr_in, grad_w, sigma, sigma_in, w, w_in, H_OVER_DX, SUPPORT_OVER_H};
use iisph::reference::min_image;
use iisph::scene::taylor_green::{initial_positions, Lattice, BOX_SIZE};
use std::f64::consts::PI;

/// ∫_0^{2h} shell(r) W(r) dr by the midpoint rule, `shell` the area of the sphere of
/// radius r (2π r in 2D, 4π r² in 3D).
fn radial_integral(dim: usize, h: f64, shell: impl Fn(f64) -> f64) -> f64 {
    let cells = 100_000;
    let dr = SUPPORT_OVER_H * h / cells as f64;
    (0..cells)
        .map(|k| {
            let r = (k as f64 + 0.5) * dr;
            shell(r) * w_in(dim, r, h) * dr
        })
        .sum()
}

#[test]
fn integral_is_one_polar() {
    // ∫ W dA = ∫_0^{2h} 2π r W(r) dr.
    for h in [0.1, 1.0, 3.7] {
        let sum = radial_integral(2, h, |r| 2.0 * PI * r);
        assert!((sum - 1.0).abs() < 1e-4, "h = {h}: ∫W = {sum}");
    }
}

#[test]
fn integral_is_one_cartesian() {
    let h = 0.5;
    let half = SUPPORT_OVER_H * h;
    let cells = 1000;
    let d = 2.0 * half / cells as f64;
    let mut sum = 0.0;
    for a in 0..cells {
        let x = -half + (a as f64 + 0.5) * d;
        for b in 0..cells {
            let y = -half + (b as f64 + 0.5) * d;
            sum += w((x * x + y * y).sqrt(), h) * d * d;
        }
    }
    assert!((sum - 1.0).abs() < 1e-4, "∫W = {sum}");
}

#[test]
fn shepard_sum_on_lattice_is_one() {
    for n in [20, 33, 64] {
        let lat = Lattice::new(n);
        let h = H_OVER_DX * lat.dx;
        let rho0 = 1.0;
        let m = rho0 * lat.dx * lat.dx;
        let x = initial_positions(n);
        for &i in &[0usize, (n as usize) * 3 + 5, x.len() - 1] {
            let sum: f64 = x
                .iter()
                .map(|xj| {
                    let dx = min_image(x[i][0] - xj[0], BOX_SIZE);
                    let dy = min_image(x[i][1] - xj[1], BOX_SIZE);
                    m / rho0 * w((dx * dx + dy * dy).sqrt(), h)
                })
                .sum();
            assert!((sum - 1.0).abs() < 1e-4, "n = {n}, i = {i}: Σ m/ρ W = {sum}");
        }
    }
}

#[test]
fn gradient_is_odd_and_points_inward() {
    let h = 0.8;
    for k in 0..200 {
        let ang = 0.1 + 0.37 * k as f64;
        let r = 2.1 * h * (k as f64 + 0.5) / 200.0;
        let x = [r * ang.cos(), r * ang.sin()];
        let g = grad_w(x, h);
        let gm = grad_w([-x[0], -x[1]], h);
        assert_eq!(g, [-gm[0], -gm[1]], "not odd at {x:?}");
        assert!(x[0] * g[0] + x[1] * g[1] <= 0.0, "points outward at {x:?}");
        let len = (g[0] * g[0] + g[1] * g[1]).sqrt();
        assert!((len - dw_dr(r, h).abs()).abs() < 1e-12 * (1.0 + len));
    }
}

#[test]
fn zero_at_and_beyond_support() {
    let h = 0.3;
    let s = SUPPORT_OVER_H * h;
    for r in [s, s * (1.0 + 1e-12), 1.5 * s, 10.0 * s] {
        assert_eq!(w(r, h), 0.0, "W({r})");
        assert_eq!(dw_dr(r, h), 0.0, "dW/dr({r})");
        assert_eq!(grad_w([r, 0.0], h), [0.0, 0.0]);
        assert_eq!(grad_w([0.6 * r, 0.8 * r], h), [0.0, 0.0]);
    }
    assert!(w(s * (1.0 - 1e-9), h) >= 0.0);
}

/// dW/dr against central differences of W over the support, within 1e-6 σ, given
/// (W, dW/dr, σ) as functions of (r, h).
fn assert_derivative_matches(w: impl Fn(f64, f64) -> f64, dw_dr: impl Fn(f64, f64) -> f64, sigma: f64, h: f64) {
    let e = 1e-6;
    for k in 1..400 {
        let r = 2.0 * h * k as f64 / 400.0;
        let fd = (w(r + e, h) - w(r - e, h)) / (2.0 * e);
        assert!((fd - dw_dr(r, h)).abs() < 1e-6 * sigma, "r = {r}: fd {fd}, dw_dr {}", dw_dr(r, h));
    }
}

#[test]
fn derivative_matches_finite_difference() {
    assert_derivative_matches(w, dw_dr, sigma(1.3), 1.3);
}

#[test]
fn continuous_at_q1_and_q2() {
    let h = 0.9;
    let e = 1e-10;
    let inner = w(h * (1.0 - e), h);
    let outer = w(h * (1.0 + e), h);
    assert!((inner - outer).abs() < 1e-8 * sigma(h));
    assert!((w(h, h) - 0.25 * sigma(h)).abs() < 1e-15 * sigma(h));
    assert!(w(2.0 * h * (1.0 - e), h) < 1e-8 * sigma(h));
    assert!((dw_dr(h * (1.0 - e), h) - dw_dr(h * (1.0 + e), h)).abs() < 1e-8 * sigma(h) / h);
}

#[test]
fn values_are_positive_and_decreasing() {
    let h = 1.0;
    let mut prev = w(0.0, h);
    assert!((prev - 10.0 / (7.0 * PI)).abs() < 1e-15);
    for k in 1..200 {
        let r = 2.0 * h * k as f64 / 200.0;
        let v = w(r, h);
        assert!(v > 0.0 && v < prev, "W({r}) = {v}");
        prev = v;
    }
}

// ---- 3D ----

#[test]
fn integral_is_one_in_3d() {
    // ∫ W dV = ∫_0^{2h} 4π r² W(r) dr.
    for h in [0.1, 1.0, 3.7] {
        let sum = radial_integral(3, h, |r| 4.0 * PI * r * r);
        assert!((sum - 1.0).abs() < 1e-4, "h = {h}: ∫W = {sum}");
    }
    assert_eq!(w_in(3, 0.0, 1.0), 1.0 / PI);
    assert_eq!(sigma_in(3, 2.0), 1.0 / (8.0 * PI));
    // The 2D functions are the dimension-2 ones.
    assert_eq!(
        (w(0.3, 0.7), dw_dr(0.3, 0.7), sigma(0.7)),
        (w_in(2, 0.3, 0.7), dw_dr_in(2, 0.3, 0.7), sigma_in(2, 0.7))
    );
}

/// Σ_j dx³ W(x − x_j) over the cubic lattice of spacing dx = 1 around x.
fn cubic_lattice_sum(x: [f64; 3], h_over_dx: f64) -> f64 {
    let reach = (SUPPORT_OVER_H * h_over_dx).ceil() as i32 + 1;
    let mut sum = 0.0;
    for a in -reach..=reach {
        for b in -reach..=reach {
            for c in -reach..=reach {
                let d = [x[0] - f64::from(a), x[1] - f64::from(b), x[2] - f64::from(c)];
                sum += w_in(3, (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt(), h_over_dx);
            }
        }
    }
    sum
}

#[test]
fn shepard_sum_on_the_cubic_lattice() {
    // At a lattice site and between sites. At h = 1.3 dx, 2D's ratio, the cubic lattice's
    // sum at a site is 0.99726: a rest density 0.27 % low; 1.2 dx and 2 dx come closer.
    let at = [0.0; 3];
    let off = [0.3, 0.1, -0.2];
    let site = cubic_lattice_sum(at, H_OVER_DX);
    assert!((site - 0.997_26).abs() < 1e-5, "h = 1.3 dx: Σ V W = {site}");
    assert!((cubic_lattice_sum(off, H_OVER_DX) - 1.0).abs() < 1e-3);
    for (h, tol) in [(1.2, 1.1e-3), (1.5, 2e-3), (2.0, 1e-4)] {
        for x in [at, off] {
            let s = cubic_lattice_sum(x, h);
            assert!((s - 1.0).abs() < tol, "h = {h} dx at {x:?}: Σ V W = {s}");
        }
    }
}

#[test]
fn gradient_is_odd_and_points_inward_in_3d() {
    let h = 0.8;
    for k in 0..300 {
        let (theta, phi) = (0.1 + 0.37 * k as f64, 0.2 + 0.61 * k as f64);
        let r = 2.1 * h * (k as f64 + 0.5) / 300.0;
        let x = [r * theta.sin() * phi.cos(), r * theta.sin() * phi.sin(), r * theta.cos()];
        let g = grad_w(x, h);
        assert_eq!(g, grad_w(x.map(|c| -c), h).map(|c| -c), "not odd at {x:?}");
        assert!(x[0] * g[0] + x[1] * g[1] + x[2] * g[2] <= 0.0, "points outward at {x:?}");
        let len = (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt();
        assert!((len - dw_dr_in(3, r, h).abs()).abs() < 1e-12 * (1.0 + len));
    }
    assert_eq!(grad_w([0.0; 3], h), [0.0; 3]);
    assert_eq!(grad_w([SUPPORT_OVER_H * h, 0.0, 0.0], h), [0.0; 3]);
}

#[test]
fn derivative_matches_finite_difference_in_3d() {
    assert_derivative_matches(|r, h| w_in(3, r, h), |r, h| dw_dr_in(3, r, h), sigma_in(3, 1.3), 1.3);
}
