//! The CPU f64 reference of one IISPH substep: the oracle that the GPU passes are tested
//! against, pass by pass. Not a user-facing backend.
//!
//! Periodic box [0, L)^D, D = 2 or 3 (the passes are generic over D; the kernel is
//! normalised in D). Neighbours of i are all j (j = i included) with
//! minimum-image |x_ij| < 2h, found by brute force once per substep. [`substep`] runs,
//! with every particle of mass m:
//!
//! a. density ρ_i = Σ_j m W_ij;
//! b. Morris et al. 1997 viscosity and v*_i = v_i + Δt a_i^visc;
//! c. source term s_i (Eq. 23, 27);
//! d. diagonal a_ii (Eq. 29 as corrected in DESIGN.md);
//! e. relaxed Jacobi (Algorithm 1, Eq. 24, 26, 28, 30–31);
//! f. symplectic Euler and the periodic wrap.
//!
//! The passes themselves are public in [`iisph`], the neighbour search in [`neighbors`].
//! [`walls`] (2D) is the same substep with solid and moving walls (Akinci et al. 2012 boundary
//! particles), gravity and a free surface; with no boundary particles in this periodic
//! box it gives these numbers bit for bit.

pub mod iisph;
pub mod neighbors;
pub mod walls;

pub use neighbors::min_image;

/// Physical and numerical parameters of one reference substep.
#[derive(Clone, Debug)]
pub struct RefParams {
    /// Side L of the periodic box [0, L)².
    pub box_size: f64,
    /// Smoothing length h (support 2h).
    pub h: f64,
    /// Particle mass m (the same for all particles).
    pub mass: f64,
    /// Rest density ρ0.
    pub rho0: f64,
    /// Kinematic viscosity ν (μ = ρν).
    pub nu: f64,
    /// β h² of the viscous term's correction (`iisph::viscous_term`; 0: Morris's term).
    pub viscous_correction: f64,
    /// Time step Δt.
    pub dt: f64,
    /// The source term's ρ*_i by summation at the drifted positions (`iisph::source_term`;
    /// false: Eq. 27's linear prediction).
    pub summation_prediction: bool,
    /// Jacobi relaxation ω (Eq. 28).
    pub omega: f64,
    /// Stop when the average density error (Eq. 31) falls below this.
    pub tolerance: f64,
    /// And only once the residual's relative measure is below this fraction of the
    /// source's (`iisph::relative_measure`; 1 or more: no such bound).
    pub relative_tolerance: f64,
    /// Run at least this many Jacobi iterations.
    pub min_iterations: u32,
    /// Run at most this many Jacobi iterations.
    pub max_iterations: u32,
    /// f of the warm start p⁰ = f·p(t − Δt) (used by [`substep_from`]).
    pub warm_start: f64,
}

impl RefParams {
    /// The Taylor–Green box with an n × n lattice (m = ρ0 dx², ρ0 = 1, ν = 0.1), Δt = 0.01
    /// and the solver's defaults but a warm start of 0.5: the tests' usual setting.
    pub fn taylor_green_lattice(n: u32) -> RefParams {
        let lat = crate::scene::taylor_green::Lattice::new(n);
        RefParams {
            box_size: crate::scene::taylor_green::BOX_SIZE,
            h: crate::kernel::H_OVER_DX * lat.dx,
            mass: lat.dx * lat.dx,
            rho0: 1.0,
            nu: 0.1,
            viscous_correction: 0.0,
            dt: 0.01,
            summation_prediction: false,
            omega: 0.5,
            tolerance: 1e-3,
            relative_tolerance: 1.0,
            min_iterations: 2,
            max_iterations: 100,
            warm_start: 0.5,
        }
    }
}

/// Everything one substep computes, in the order of the passes, in D dimensions (2 unless
/// named).
#[derive(Clone, Debug)]
pub struct RefStep<const D: usize = 2> {
    /// Density ρ_i at the start positions.
    pub rho: Vec<f64>,
    /// Predicted velocity v*_i = v_i + Δt a_i^visc.
    pub v_star: Vec<[f64; D]>,
    /// Source term s_i = ρ0 − ρ*_i (Eq. 27).
    pub s: Vec<f64>,
    /// Diagonal element a_ii (Eq. 29, corrected).
    pub a_ii: Vec<f64>,
    /// Final pressure p_i.
    pub p: Vec<f64>,
    /// Jacobi iterations run.
    pub iterations: u32,
    /// Average density error (Eq. 31) of the last iteration, before its update.
    pub avg_density_error: f64,
    /// New positions, wrapped into [0, L)^D.
    pub x: Vec<[f64; D]>,
    /// New velocities.
    pub v: Vec<[f64; D]>,
}

/// One IISPH substep from positions `x` and velocities `v` (steps a–f above), the
/// Jacobi loop starting from p⁰ = 0 (Algorithm 1).
pub fn substep<const D: usize>(params: &RefParams, x: &[[f64; D]], v: &[[f64; D]]) -> RefStep<D> {
    substep_from(params, x, v, &vec![0.0; x.len()])
}

/// [`substep`] with the warm start p⁰ = f·p_prev, f = `params.warm_start`.
pub fn substep_from<const D: usize>(params: &RefParams, x: &[[f64; D]], v: &[[f64; D]], p_prev: &[f64]) -> RefStep<D> {
    assert_eq!(x.len(), v.len(), "positions and velocities differ in length");
    assert_eq!(x.len(), p_prev.len(), "positions and previous pressures differ in length");
    let nb = neighbors::brute_force(x, params.box_size, params.h);
    let rho = iisph::density(params, &nb);
    let a_visc = iisph::viscous_term(params, &nb, &rho, v);
    let v_star = iisph::predict_velocity(params, v, &a_visc);
    let s = iisph::source_term(params, &nb, &rho, &v_star);
    let a_ii = iisph::diagonal(params, &nb, &rho);
    let p0 = p_prev.iter().map(|p| params.warm_start * p).collect();
    let solve = iisph::solve_pressure(params, &nb, &rho, &s, &a_ii, p0);
    let a_p = iisph::pressure_acceleration(params, &nb, &rho, &solve.p);
    let (x_new, v_new) = iisph::integrate(params, x, &v_star, &a_p);
    RefStep {
        rho,
        v_star,
        s,
        a_ii,
        p: solve.p,
        iterations: solve.iterations,
        avg_density_error: solve.avg_density_error,
        x: x_new,
        v: v_new,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::taylor_green::{initial_positions, Lattice, BOX_SIZE};
    use rand::rngs::SmallRng;
    use rand::{Rng, SeedableRng};
    use std::f64::consts::PI;

    fn lattice_params(n: u32) -> RefParams {
        RefParams::taylor_green_lattice(n)
    }

    fn perturbed(n: u32, amount: f64, seed: u64) -> Vec<[f64; 2]> {
        let dx = Lattice::new(n).dx;
        let mut rng = SmallRng::seed_from_u64(seed);
        initial_positions(n)
            .into_iter()
            .map(|p| {
                [
                    iisph::wrap(p[0] + rng.random_range(-amount..amount) * dx, BOX_SIZE),
                    iisph::wrap(p[1] + rng.random_range(-amount..amount) * dx, BOX_SIZE),
                ]
            })
            .collect()
    }

    /// A random smooth periodic field: a few Fourier modes with random amplitudes and phases.
    fn smooth_field(x: &[[f64; 2]], seed: u64) -> Vec<[f64; 2]> {
        let mut rng = SmallRng::seed_from_u64(seed);
        let modes: Vec<(f64, f64, f64, f64, f64)> = (0..6)
            .map(|_| {
                (
                    rng.random_range(1..4) as f64,
                    rng.random_range(-3..4) as f64,
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                    rng.random_range(0.0..2.0 * PI),
                )
            })
            .collect();
        x.iter()
            .map(|p| {
                let mut v = [0.0, 0.0];
                for &(kx, ky, ax, ay, ph) in &modes {
                    let s = (kx * p[0] + ky * p[1] + ph).sin();
                    v[0] += ax * s;
                    v[1] += ay * s;
                }
                v
            })
            .collect()
    }

    #[test]
    fn lattice_density_is_rest_density_and_gradient_sum_vanishes() {
        let params = lattice_params(20);
        let x = initial_positions(20);
        let nb = neighbors::brute_force(&x, params.box_size, params.h);
        let rho = iisph::density(&params, &nb);
        for r in &rho {
            assert!((r - 1.0).abs() < 1e-4, "lattice density {r}");
        }
        let (d, g) = iisph::gradient_sums(&params, &nb);
        // Scale: one neighbour's m |∇W| is of order m / h³ · h = dx²/h².
        let scale = params.mass * crate::kernel::dw_dr(params.h, params.h).abs();
        for (d, g) in d.iter().zip(&g) {
            assert!(d[0].abs() < 1e-12 * scale && d[1].abs() < 1e-12 * scale, "D_i = {d:?}");
            assert!(*g > 0.0);
        }
        // Every lattice particle sees the same 21 neighbours (itself included) at h = 1.3 dx.
        assert!(nb.iter().all(|ni| ni.len() == nb[0].len()));
        assert_eq!(nb[0].len(), 21);
    }

    /// a_ii is (A e_i)_i, the operator of Eq. 26 applied to a unit pressure at particle i
    /// alone, for the particles `picks` of `x`.
    fn assert_diagonal_is_the_unit_response<const D: usize>(params: &RefParams, x: &[[f64; D]], picks: &[usize]) {
        let nb = neighbors::brute_force(x, params.box_size, params.h);
        let rho = iisph::density(params, &nb);
        let a_ii = iisph::diagonal(params, &nb, &rho);
        for &i in picks {
            let mut p = vec![0.0; x.len()];
            p[i] = 1.0;
            let a_p = iisph::pressure_acceleration(params, &nb, &rho, &p);
            let ap = iisph::pressure_laplacian(params, &nb, &a_p);
            assert!(a_ii[i] < 0.0);
            let rel = (ap[i] - a_ii[i]).abs() / a_ii[i].abs();
            assert!(rel < 1e-12, "{D}D, i = {i}: (A e_i)_i = {}, a_ii = {}, rel {rel}", ap[i], a_ii[i]);
        }
    }

    #[test]
    fn diagonal_is_the_operator_applied_to_a_unit_pressure() {
        let n = 12;
        assert_diagonal_is_the_unit_response(&lattice_params(n), &perturbed(n, 0.2, 7), &[0, 5, 37, 77, 143]);
        // 3D: the 8³ lattice of the cube at h = dx, jittered by 0.2 dx.
        let side = 8;
        let dx = BOX_SIZE / f64::from(side);
        let h_over_dx = crate::kernel::H_OVER_DX_3D;
        let mass = dx.powi(3) / crate::kernel::lattice_density_factor(3, h_over_dx);
        let params = RefParams { h: h_over_dx * dx, mass, ..lattice_params(side) };
        let mut rng = SmallRng::seed_from_u64(7);
        let x: Vec<[f64; 3]> = crate::scene::taylor_green_3d::cube_positions(side)
            .into_iter()
            .map(|q| q.map(|c| iisph::wrap(c + rng.random_range(-0.2..0.2) * dx, BOX_SIZE)))
            .collect();
        assert_diagonal_is_the_unit_response(&params, &x, &[0, 9, 100, 321, 511]);
    }

    #[test]
    fn substep_conserves_momentum() {
        let n = 16;
        let mut params = lattice_params(n);
        params.dt = 0.005;
        params.nu = 0.5;
        let x = perturbed(n, 0.1, 11);
        let v = smooth_field(&x, 3);
        let step = substep(&params, &x, &v);
        assert!(step.p.iter().any(|p| *p != 0.0));
        let sum = |v: &[[f64; 2]]| v.iter().fold([0.0, 0.0], |a, v| [a[0] + v[0], a[1] + v[1]]);
        let (before, after) = (sum(&v), sum(&step.v));
        assert!((before[0] - after[0]).abs() < 1e-12, "{before:?} -> {after:?}");
        assert!((before[1] - after[1]).abs() < 1e-12, "{before:?} -> {after:?}");
        let star = sum(&step.v_star);
        assert!((before[0] - star[0]).abs() < 1e-12 && (before[1] - star[1]).abs() < 1e-12);
        for p in &step.x {
            assert!((0.0..BOX_SIZE).contains(&p[0]) && (0.0..BOX_SIZE).contains(&p[1]));
        }
    }

    #[test]
    fn solver_reduces_density_error() {
        let n = 20;
        let params = lattice_params(n);
        let x = perturbed(n, 0.05, 5);
        // A compressive/expansive field: div v = 2 (cos 2x + cos 2y).
        let v: Vec<[f64; 2]> = x.iter().map(|p| [(2.0 * p[0]).sin(), (2.0 * p[1]).sin()]).collect();
        let first = substep(&RefParams { max_iterations: 1, min_iterations: 1, ..params.clone() }, &x, &v);
        assert_eq!(first.iterations, 1);
        // With p = 0 the first error is the mean source term.
        let mean_s = first.s.iter().map(|s| s.abs()).sum::<f64>() / (n * n) as f64;
        assert!((first.avg_density_error - mean_s).abs() < 1e-15);
        let step = substep(&params, &x, &v);
        assert!(step.iterations < params.max_iterations, "no convergence: {step:?}");
        assert!(step.iterations >= params.min_iterations);
        assert!(step.avg_density_error < params.tolerance);
        assert!(step.avg_density_error < first.avg_density_error);
        assert!(first.avg_density_error > params.tolerance, "{}", first.avg_density_error);
        // Compressed particles (ρ* > ρ0, so s < 0, where div v < 0) get positive pressure
        // on the whole (A acts as a negative semi-definite Laplacian): Σ_i s_i p_i < 0.
        let corr: f64 = step.s.iter().zip(&step.p).map(|(s, p)| s * p).sum();
        assert!(corr < 0.0);
    }

    #[test]
    fn isolated_particle_keeps_zero_pressure() {
        let params = lattice_params(20);
        let x = [[1.0, 1.0], [4.0, 4.0]];
        let v = [[0.3, -0.2], [0.0, 0.1]];
        let step = substep(&params, &x, &v);
        assert_eq!(step.p, vec![0.0, 0.0]);
        assert_eq!(step.iterations, params.max_iterations);
        assert!((step.x[0][0] - (1.0 + params.dt * 0.3)).abs() < 1e-15);
    }

    #[test]
    fn the_relative_measure_takes_the_mean_out_only_where_asked() {
        use crate::reference::iisph::relative_measure;
        let r = [3.0, 1.0, 2.0, 2.0];
        assert!((relative_measure(2.0, &r, false) - 1.0).abs() < 1e-15);
        assert!((relative_measure(2.0, &r, true) - 0.25).abs() < 1e-15);
        assert_eq!(relative_measure(1.0, &[5.0; 3], true), 0.0);
        assert_eq!(relative_measure(1.0, &[], true), 0.0);
    }

    #[test]
    fn the_relative_bound_takes_more_iterations_and_a_smaller_residual() {
        let n = 16;
        let params = RefParams { tolerance: 1.0, ..RefParams::taylor_green_lattice(n) };
        let mut rng = SmallRng::seed_from_u64(3);
        let lat = Lattice::new(n);
        let x: Vec<[f64; 2]> = initial_positions(n)
            .iter()
            .map(|p| {
                [p[0] + 0.1 * lat.dx * rng.random_range(-1.0..1.0), p[1] + 0.1 * lat.dx * rng.random_range(-1.0..1.0)]
            })
            .collect();
        let v: Vec<[f64; 2]> = x.iter().map(|p| [p[1].sin(), p[0].cos()]).collect();
        let loose = substep(&params, &x, &v);
        let tight = substep(&RefParams { relative_tolerance: 0.1, ..params.clone() }, &x, &v);
        assert_eq!(loose.iterations, params.min_iterations);
        assert!(tight.iterations > loose.iterations, "{} iterations", tight.iterations);
        assert!(tight.avg_density_error < loose.avg_density_error);
    }
}
