//! Plane Poiseuille flow started from rest (Morris, Fox & Zhu 1997, J. Comput. Phys. 136,
//! Eq. 21): fluid between walls at y = 0 and y = L, periodic in x, driven by a body force
//! F along x. The transient series solution
//!
//! u(y, t) = F/(2ν) y (L − y) − Σ_{n≥0} 4 F L² / (ν π³ (2n+1)³) sin(π y (2n+1)/L)
//!           · exp(−(2n+1)² π² ν t / L²),
//!
//! and the run's profile: the mean u of the particles in each row of the lattice.

use std::f64::consts::PI;

/// Terms of the series: the 100th term's amplitude is 10⁻⁷ of the first's.
const TERMS: usize = 100;

/// u(y, t) of the channel of width `l` with viscosity `nu` and body force `f`.
pub fn exact(y: f64, t: f64, f: f64, nu: f64, l: f64) -> f64 {
    let steady = f / (2.0 * nu) * y * (l - y);
    let transient: f64 = (0..TERMS)
        .map(|n| {
            let k = (2 * n + 1) as f64;
            4.0 * f * l * l / (nu * PI.powi(3) * k.powi(3))
                * (PI * y * k / l).sin()
                * (-(k * k) * PI * PI * nu * t / (l * l)).exp()
        })
        .sum();
    steady - transient
}

/// (y of the row's centre, mean u) of every row of height `dx` from y = 0 to `l` that
/// holds a particle, from the bottom up.
pub fn profile(pos: &[[f32; 2]], vel: &[[f32; 2]], dx: f64, l: f64) -> Vec<(f64, f64)> {
    let rows = (l / dx).round().max(1.0) as usize;
    let mut sum = vec![(0.0, 0u32); rows];
    for (x, v) in pos.iter().zip(vel) {
        let r = (f64::from(x[1]) / dx).floor();
        if r >= 0.0 && (r as usize) < rows {
            let s = &mut sum[r as usize];
            s.0 += f64::from(v[0]);
            s.1 += 1;
        }
    }
    sum.iter()
        .enumerate()
        .filter(|(_, s)| s.1 > 0)
        .map(|(r, s)| ((r as f64 + 0.5) * dx, s.0 / f64::from(s.1)))
        .collect()
}

/// max_y |u − u_exact| / max_y |u_exact| of a profile at time t (`None` where the exact
/// profile is zero: t = 0).
pub fn linf_rel(profile: &[(f64, f64)], t: f64, f: f64, nu: f64, l: f64) -> Option<f64> {
    let peak = profile.iter().map(|(y, _)| exact(*y, t, f, nu, l).abs()).fold(0.0, f64::max);
    (peak > 0.0).then(|| profile.iter().map(|(y, u)| (u - exact(*y, t, f, nu, l)).abs()).fold(0.0, f64::max) / peak)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_series_starts_at_rest_and_ends_at_the_parabola() {
        let (f, nu, l) = (2e-4, 1e-6, 1e-3);
        for y in [0.1e-3, 0.5e-3, 0.9e-3] {
            assert!(exact(y, 0.0, f, nu, l).abs() < 1e-4 * f * l * l / nu, "u(y, 0) = {}", exact(y, 0.0, f, nu, l));
            let steady = f / (2.0 * nu) * y * (l - y);
            assert!((exact(y, 10.0, f, nu, l) - steady).abs() < 1e-9 * steady);
        }
        // Morris et al. 1997: the peak 2.5·10⁻⁵ m/s at steady state.
        assert!((exact(0.5e-3, 10.0, f, nu, l) - 2.5e-5).abs() < 1e-12);
    }

    #[test]
    fn the_profile_averages_each_row() {
        let pos = [[0.0f32, 0.05], [0.3, 0.07], [0.1, 0.25]];
        let vel = [[1.0f32, 0.0], [3.0, 0.0], [5.0, 0.0]];
        assert_eq!(profile(&pos, &vel, 0.1, 0.3), vec![(0.05, 2.0), (0.25, 5.0)]);
    }
}
