//! The 2D Taylor–Green vortex on the periodic box [0, 2π]² (paper §8.1): the initial
//! particle lattice and the analytic velocity and pressure fields.
//!
//! Velocity (Eq. 32–35): u = sin x cos y e^(−2νt), v = −cos x sin y e^(−2νt).
//! Pressure: p = (ρ0/4)(cos 2x + cos 2y) e^(−4νt), up to an additive constant; compare
//! against it after removing the mean.

use std::f64::consts::PI;

/// Side of the periodic box, L = 2π.
pub const BOX_SIZE: f64 = 2.0 * PI;

/// Particles per side for a requested particle count: round(√requested), at least 1.
///
/// The lattice holds n² particles, the square nearest to `requested` (e.g. 6000 → n = 77,
/// 5929 particles), so the actual count can differ from the requested one.
pub fn lattice_side(requested: u32) -> u32 {
    ((requested as f64).sqrt().round() as u32).max(1)
}

/// A square lattice of n × n particles filling the box, spacing dx = L / n.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lattice {
    /// Particles per side.
    pub n: u32,
    /// Particle spacing, L / n.
    pub dx: f64,
}

impl Lattice {
    /// The n × n lattice on [0, 2π]².
    pub fn new(n: u32) -> Self {
        Self { n, dx: BOX_SIZE / n as f64 }
    }

    /// Number of particles, n².
    pub fn count(&self) -> u32 {
        self.n * self.n
    }

    /// Smoothing length h = H_OVER_DX · dx.
    pub fn h(&self) -> f64 {
        crate::kernel::H_OVER_DX * self.dx
    }

    /// Particle mass for rest density ρ0: m = ρ0 dx² (each particle fills one cell).
    pub fn particle_mass(&self, rho0: f64) -> f64 {
        rho0 * self.dx * self.dx
    }
}

/// Cell-centred lattice positions ((i + 0.5) dx, (j + 0.5) dx), index = j·n + i
/// (row-major, y outer), all strictly inside [0, L)².
pub fn initial_positions(n: u32) -> Vec<[f64; 2]> {
    let dx = Lattice::new(n).dx;
    (0..n).flat_map(|j| (0..n).map(move |i| [(i as f64 + 0.5) * dx, (j as f64 + 0.5) * dx])).collect()
}

/// Analytic velocity (Eq. 34–35) at (x, y) and time t for kinematic viscosity ν;
/// t = 0 gives the initial field (Eq. 32–33).
pub fn velocity(x: f64, y: f64, t: f64, nu: f64) -> [f64; 2] {
    let decay = (-2.0 * nu * t).exp();
    [x.sin() * y.cos() * decay, -x.cos() * y.sin() * decay]
}

/// Analytic pressure p = (ρ0/4)(cos 2x + cos 2y) e^(−4νt) (zero mean over the box).
pub fn pressure(x: f64, y: f64, t: f64, nu: f64, rho0: f64) -> f64 {
    0.25 * rho0 * ((2.0 * x).cos() + (2.0 * y).cos()) * (-4.0 * nu * t).exp()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn velocity_is_divergence_free() {
        let e = 1e-5;
        let (t, nu) = (0.7, 0.1);
        for k in 0..50 {
            let x = 0.37 + 0.123 * k as f64;
            let y = 1.9 - 0.091 * k as f64;
            let du_dx = (velocity(x + e, y, t, nu)[0] - velocity(x - e, y, t, nu)[0]) / (2.0 * e);
            let dv_dy = (velocity(x, y + e, t, nu)[1] - velocity(x, y - e, t, nu)[1]) / (2.0 * e);
            assert!((du_dx + dv_dy).abs() < 1e-9, "div = {}", du_dx + dv_dy);
        }
    }

    #[test]
    fn velocity_decays_and_matches_initial_field() {
        let (x, y) = (0.8, 2.1);
        let v0 = velocity(x, y, 0.0, 0.1);
        assert_eq!(v0, [x.sin() * y.cos(), -x.cos() * y.sin()]);
        let v1 = velocity(x, y, 2.0, 0.1);
        let f = (-0.4f64).exp();
        assert!((v1[0] - f * v0[0]).abs() < 1e-15 && (v1[1] - f * v0[1]).abs() < 1e-15);
    }

    #[test]
    fn pressure_balances_convective_acceleration() {
        // Steady Euler part: ∇p = −ρ0 (u·∇)u at t = 0, checked by finite differences.
        let (e, rho0) = (1e-5, 1.0);
        let (x, y) = (1.1, 0.4);
        let u = velocity(x, y, 0.0, 0.0);
        let dudx = |c: usize| (velocity(x + e, y, 0.0, 0.0)[c] - velocity(x - e, y, 0.0, 0.0)[c]) / (2.0 * e);
        let dudy = |c: usize| (velocity(x, y + e, 0.0, 0.0)[c] - velocity(x, y - e, 0.0, 0.0)[c]) / (2.0 * e);
        let dpdx = (pressure(x + e, y, 0.0, 0.0, rho0) - pressure(x - e, y, 0.0, 0.0, rho0)) / (2.0 * e);
        let dpdy = (pressure(x, y + e, 0.0, 0.0, rho0) - pressure(x, y - e, 0.0, 0.0, rho0)) / (2.0 * e);
        assert!((dpdx + rho0 * (u[0] * dudx(0) + u[1] * dudy(0))).abs() < 1e-8);
        assert!((dpdy + rho0 * (u[0] * dudx(1) + u[1] * dudy(1))).abs() < 1e-8);
    }

    #[test]
    fn positions_inside_box_row_major() {
        for n in [1, 7, 20] {
            let x = initial_positions(n);
            assert_eq!(x.len() as u32, Lattice::new(n).count());
            for p in &x {
                assert!(p[0] > 0.0 && p[0] < BOX_SIZE && p[1] > 0.0 && p[1] < BOX_SIZE);
            }
        }
        let n = 5;
        let dx = Lattice::new(n).dx;
        let x = initial_positions(n);
        let (i, j) = (3usize, 2usize);
        let p = x[j * n as usize + i];
        assert!((p[0] - 3.5 * dx).abs() < 1e-15 && (p[1] - 2.5 * dx).abs() < 1e-15);
    }

    #[test]
    fn lattice_side_is_nearest_square() {
        assert_eq!(lattice_side(6000), 77);
        assert_eq!(lattice_side(400), 20);
        assert_eq!(lattice_side(0), 1);
        for req in 1..2000u32 {
            let n = lattice_side(req) as i64;
            let d = (n * n - req as i64).abs();
            assert!(d <= ((n + 1) * (n + 1) - req as i64).abs());
            assert!(n == 1 || d <= ((n - 1) * (n - 1) - req as i64).abs());
        }
    }
}
