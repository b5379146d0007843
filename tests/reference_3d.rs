//! The CPU f64 reference in 3D (its passes are generic over the dimension), at 3D's
//! h = dx (`H_OVER_DX_3D`): on the periodic cubic lattice of [0, 2π)³ the summation
//! density is the 3D kernel's lattice sum (0.99997, 27 neighbours; the particles' mass
//! makes it ρ0) and the gradient sums cancel (a_ii as the operator applied to a unit
//! pressure is src/reference's unit test, in 2D and 3D); the relaxed Jacobi's iteration matrix has D⁻¹A's largest eigenvalue below
//! 2/ω = 4 at h = dx and above it at 2D's 1.3 dx, where the loop diverges; the viscous
//! term of the ABC flow converges to ν∇²u = −νu at second order in h, and the β h²
//! correction (3/40 in 3D) takes its h² term out; one substep of the ABC flow conserves
//! momentum, keeps the particles in the cube and solves its pressure to the tolerance.
use iisph::analysis::abc::Abc;
use iisph::kernel::{laplacian_smoothing_coefficient, lattice_density_factor, H_OVER_DX, H_OVER_DX_3D};
use iisph::reference::{iisph as r, neighbors, substep, RefParams};
use iisph::scene::taylor_green_3d::cube_positions;
use rand::{Rng, SeedableRng};
use std::f64::consts::TAU;

/// The reference's parameters on the n³ lattice of the cube at h = `h_over_dx`·dx: the 2D
/// tests' solver settings, and m = ρ0 dx³ / `lattice_density_factor`, the mass at which
/// the lattice is at rest density (else a uniform source, which no pressure in a closed
/// periodic box removes: 0.27 % at 1.3 dx).
fn params_at(n: u32, h_over_dx: f64) -> RefParams {
    let dx = TAU / f64::from(n);
    let mass = dx * dx * dx / lattice_density_factor(3, h_over_dx);
    RefParams { box_size: TAU, h: h_over_dx * dx, mass, ..RefParams::taylor_green_lattice(n) }
}

/// `params_at` 3D's h = dx.
fn cube_params(n: u32) -> RefParams {
    params_at(n, H_OVER_DX_3D)
}

/// The n³ lattice sites (cell centres, x fastest), each moved by up to `jitter` dx per
/// axis.
fn lattice(n: u32, jitter: f64, seed: u64) -> Vec<[f64; 3]> {
    let dx = TAU / f64::from(n);
    let mut rng = rand::rngs::SmallRng::seed_from_u64(seed);
    cube_positions(n)
        .into_iter()
        .map(|site| {
            site.map(|c| {
                let d = if jitter > 0.0 { rng.random_range(-jitter..jitter) } else { 0.0 };
                r::wrap(c + d * dx, TAU)
            })
        })
        .collect()
}

#[test]
fn the_cubic_lattice_density_is_the_kernel_sum_and_its_gradients_cancel() {
    let p = cube_params(10);
    let x = lattice(10, 0.0, 0);
    let nb = neighbors::brute_force(&x, p.box_size, p.h);
    // The sites within 2 dx: |k|² ≤ 3 over integer k, the 3 × 3 × 3 block.
    assert!(nb.iter().all(|ni| ni.len() == 27), "{} neighbours", nb[0].len());
    let rho = r::density(&p, &nb);
    let factor = lattice_density_factor(3, H_OVER_DX_3D);
    assert!((factor - 0.99997).abs() < 1e-5, "{factor}");
    assert!((lattice_density_factor(3, 1.3) - 0.99726).abs() < 1e-5);
    assert!((lattice_density_factor(2, H_OVER_DX) - 0.99995).abs() < 1e-5);
    for rho in &rho {
        assert!((rho - 1.0).abs() < 1e-12, "ρ = {rho}");
    }
    let (d, g) = r::gradient_sums(&p, &nb);
    let scale = p.mass * iisph::kernel::dw_dr_in(3, p.h, p.h).abs();
    for (d, g) in d.iter().zip(&g) {
        assert!(d.iter().all(|c| c.abs() < 1e-12 * scale), "D_i = {d:?}");
        assert!(*g > 0.0);
    }
}

/// The largest eigenvalue of D⁻¹A (A the operator of Eq. 26, D its diagonal a_ii) over
/// the particles `x`, by power iteration: the relaxed Jacobi p ← p + ω D⁻¹(s − Ap)
/// converges for ω < 2 / this.
fn jacobi_eigenvalue<const D: usize>(p: &RefParams, x: &[[f64; D]]) -> f64 {
    let nb = neighbors::brute_force(x, p.box_size, p.h);
    let rho = r::density(p, &nb);
    let a_ii = r::diagonal(p, &nb, &rho);
    let mut rng = rand::rngs::SmallRng::seed_from_u64(1);
    let mut q: Vec<f64> = (0..x.len()).map(|_| rng.random_range(-1.0..1.0)).collect();
    let norm = |v: &[f64]| v.iter().map(|c| c * c).sum::<f64>().sqrt();
    let mut lambda = 0.0;
    for _ in 0..300 {
        let ap = r::pressure_laplacian(p, &nb, &r::pressure_acceleration(p, &nb, &rho, &q));
        let z: Vec<f64> = ap.iter().zip(&a_ii).map(|(a, d)| a / d).collect();
        lambda = norm(&z) / norm(&q);
        q = z.iter().map(|c| c / norm(&z)).collect();
    }
    lambda
}

#[test]
fn the_relaxed_jacobi_converges_at_3d_h_and_not_at_2d_h() {
    let x = lattice(10, 0.05, 11);
    let at = |h_over_dx: f64| jacobi_eigenvalue(&params_at(10, h_over_dx), &x);
    let (h1, h13) = (at(H_OVER_DX_3D), at(H_OVER_DX));
    let n = 24u32;
    let dx = TAU / f64::from(n);
    let mut rng = rand::rngs::SmallRng::seed_from_u64(3);
    let x2: Vec<[f64; 2]> =
        (0..n * n).map(|k| [k % n, k / n].map(|c| (f64::from(c) + 0.5 + rng.random_range(-0.05..0.05)) * dx)).collect();
    let plane = jacobi_eigenvalue(&RefParams::taylor_green_lattice(n), &x2);
    eprintln!("λ_max(D⁻¹A): 3D at h = dx {h1:.3}, at 1.3 dx {h13:.3}; 2D at 1.3 dx {plane:.3}");
    let limit = 2.0 / RefParams::taylor_green_lattice(n).omega;
    assert!(h1 < 0.8 * limit && plane < 0.8 * limit, "{h1}, {plane}");
    assert!(h13 > limit, "{h13}");
}

/// 1 − (a · u)/(−ν u · u) over the n³ lattice for the ABC flow (A = B = C = 1), whose
/// Laplacian is −u: the relative deficit of the viscous term `p` sets.
fn abc_deficit(p: &RefParams, n: u32) -> f64 {
    let x = lattice(n, 0.0, 0);
    let u: Vec<[f64; 3]> = x.iter().map(|&q| Abc::UNIT.velocity(q, 0.0, p.nu)).collect();
    let nb = neighbors::brute_force(&x, p.box_size, p.h);
    let rho = r::density(p, &nb);
    let a = r::viscous_term(p, &nb, &rho, &u);
    let dot = |a: &[f64; 3], b: &[f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let work: f64 = a.iter().zip(&u).map(|(a, u)| dot(a, u)).sum();
    let energy: f64 = u.iter().map(|u| dot(u, u)).sum();
    1.0 - work / energy / -p.nu
}

#[test]
fn the_3d_viscous_term_of_the_abc_flow_converges_at_second_order() {
    let sides = [12, 18];
    let morris = sides.map(|n| abc_deficit(&cube_params(n), n));
    let corrected = sides.map(|n| {
        let p = cube_params(n);
        let beta_h2 = laplacian_smoothing_coefficient(3) * p.h * p.h;
        // dt = 0: the correction's smoothing term alone (no Δt term).
        abc_deficit(&RefParams { viscous_correction: beta_h2, dt: 0.0, ..p }, n)
    });
    eprintln!(
        "ABC decay deficit at 12³, 18³: Morris {:.3} %, {:.3} %; corrected {:.4} %, {:.4} %",
        100.0 * morris[0],
        100.0 * morris[1],
        100.0 * corrected[0],
        100.0 * corrected[1]
    );
    // Morris's deficit is c0 + β h² (|k| = 1): the smoothing error, which falls as h², on
    // an offset c0 of the cubic lattice's sums at fixed h/dx that does not. Its fall
    // between the lattices is β h²'s.
    let beta = laplacian_smoothing_coefficient(3);
    let h2 = sides.map(|n| (H_OVER_DX_3D * TAU / f64::from(n)).powi(2));
    let fall = morris[0] - morris[1];
    let predicted = beta * (h2[0] - h2[1]);
    assert!(morris[0].abs() < 0.02 && morris[1].abs() < morris[0].abs(), "{morris:?}");
    assert!((fall / predicted - 1.0).abs() < 0.2, "the deficit falls by {fall}, β h² by {predicted}");
    // The corrected term takes the h² part out: what is left is the offset, alike on both.
    assert!((corrected[0] - corrected[1]).abs() < 0.2 * fall, "{corrected:?}");
    assert!(corrected.iter().all(|&c| c.abs() < 0.02), "{corrected:?}");
}

#[test]
fn a_3d_substep_of_the_abc_flow_conserves_momentum_and_solves_its_pressure() {
    let n = 10;
    let p = RefParams { dt: 0.02, ..cube_params(n) };
    let x = lattice(n, 0.1, 11);
    let v: Vec<[f64; 3]> = x.iter().map(|&q| Abc::UNIT.velocity(q, 0.0, p.nu)).collect();
    let step = substep(&p, &x, &v);
    assert!(step.p.iter().any(|&q| q != 0.0));
    assert!(step.iterations >= p.min_iterations && step.iterations < p.max_iterations, "{}", step.iterations);
    assert!(step.avg_density_error < p.tolerance, "{}", step.avg_density_error);
    let sum = |v: &[[f64; 3]]| v.iter().fold([0.0; 3], |s, v| [s[0] + v[0], s[1] + v[1], s[2] + v[2]]);
    let (before, star, after) = (sum(&v), sum(&step.v_star), sum(&step.v));
    for k in 0..3 {
        assert!((before[k] - star[k]).abs() < 1e-11 && (before[k] - after[k]).abs() < 1e-11, "{before:?} → {after:?}");
    }
    assert!(step.x.iter().flatten().all(|c| (0.0..TAU).contains(c)));
}
