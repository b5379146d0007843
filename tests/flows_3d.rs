//! The 3D reference flows (`iisph::analysis::abc`, `iisph::scene::taylor_green_3d`) against
//! the equations they claim to solve, by central differences at scattered points of the
//! cube: the ABC flow is divergence-free, a Beltrami field and a solution of the
//! Navier–Stokes equations with its pressure, and its energy decays at −2ν; the 3D
//! Taylor–Green field is divergence-free and its pressure the one incompressibility asks.

use iisph::analysis::abc::Abc;
use iisph::scene::taylor_green_3d;
use std::f64::consts::TAU;

/// Scattered points of [0, 2π)³ (a fixed low-discrepancy sequence).
fn points() -> Vec<[f64; 3]> {
    (0..200).map(|k| [0.618_034, 0.754_878, 0.569_840].map(|g| TAU * ((k as f64 + 0.5) * g).fract())).collect()
}

/// ∂f/∂x_axis at x by a central difference of step `e`.
fn partial<F: Fn([f64; 3]) -> f64>(f: &F, x: [f64; 3], axis: usize, e: f64) -> f64 {
    let (mut a, mut b) = (x, x);
    a[axis] += e;
    b[axis] -= e;
    (f(a) - f(b)) / (2.0 * e)
}

/// ∇²f at x by central differences of step `e`.
fn laplacian<F: Fn([f64; 3]) -> f64>(f: &F, x: [f64; 3], e: f64) -> f64 {
    (0..3)
        .map(|axis| {
            let (mut a, mut b) = (x, x);
            a[axis] += e;
            b[axis] -= e;
            (f(a) - 2.0 * f(x) + f(b)) / (e * e)
        })
        .sum()
}

#[test]
fn the_abc_flow_is_a_divergence_free_beltrami_field() {
    let abc = Abc { a: 1.0, b: 0.7, c: 0.4 };
    let (t, nu, e) = (0.3, 0.1, 1e-5);
    for x in points() {
        let comp = |i: usize| move |p: [f64; 3]| abc.velocity(p, t, nu)[i];
        let d = |i: usize, axis: usize| partial(&comp(i), x, axis, e);
        let div = d(0, 0) + d(1, 1) + d(2, 2);
        assert!(div.abs() < 1e-8, "∇·u = {div} at {x:?}");
        let curl = [d(2, 1) - d(1, 2), d(0, 2) - d(2, 0), d(1, 0) - d(0, 1)];
        let u = abc.velocity(x, t, nu);
        for i in 0..3 {
            assert!((curl[i] - u[i]).abs() < 1e-8, "(∇×u − u)_{i} = {} at {x:?}", curl[i] - u[i]);
        }
    }
}

#[test]
fn the_abc_flow_solves_the_navier_stokes_equations() {
    // ∂u/∂t + (u·∇)u = −∇p/ρ0 + ν∇²u, each term by central differences.
    let abc = Abc { a: 1.0, b: 0.7, c: 0.4 };
    let (t, nu, rho0) = (0.8, 0.1, 1000.0);
    let (e, et) = (1e-4, 1e-5);
    for x in points() {
        let u = abc.velocity(x, t, nu);
        let p = |q: [f64; 3]| abc.pressure(q, t, nu, rho0);
        for i in 0..3 {
            let ui = |q: [f64; 3]| abc.velocity(q, t, nu)[i];
            let dudt = (abc.velocity(x, t + et, nu)[i] - abc.velocity(x, t - et, nu)[i]) / (2.0 * et);
            let advection: f64 = (0..3).map(|j| u[j] * partial(&ui, x, j, e)).sum();
            let residual = dudt + advection + partial(&p, x, i, e) / rho0 - nu * laplacian(&ui, x, e);
            assert!(residual.abs() < 1e-6, "momentum {i}: residual {residual} at {x:?}");
        }
    }
}

#[test]
fn the_abc_flows_energy_decays_at_minus_two_nu() {
    let abc = Abc { a: 1.0, b: 0.7, c: 0.4 };
    let nu = 0.1;
    // The mean of |u|²/2 over a uniform 16³ grid of the cube is exact for these
    // trigonometric fields.
    let n = 16;
    let mean = |t: f64| {
        let mut sum = 0.0;
        for k in 0..n * n * n {
            let x = [k % n, (k / n) % n, k / (n * n)].map(|c| TAU * c as f64 / n as f64);
            let u = abc.velocity(x, t, nu);
            sum += 0.5 * (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
        }
        sum / (n * n * n) as f64
    };
    for t in [0.0, 1.0, 5.0] {
        let want = abc.mean_kinetic_energy(t, nu);
        assert!((mean(t) - want).abs() < 1e-12 * want, "t = {t}: {} against {want}", mean(t));
    }
    assert_eq!(abc.mean_kinetic_energy(0.0, nu), 0.5 * (1.0 + 0.49 + 0.16));
    let rate = (abc.mean_kinetic_energy(5.0, nu) / abc.mean_kinetic_energy(0.0, nu)).ln() / 5.0;
    assert!((rate + 2.0 * nu).abs() < 1e-12, "d ln E/dt = {rate}");
    assert_eq!(Abc::UNIT.mean_kinetic_energy(0.0, nu), 1.5);
}

#[test]
fn the_3d_taylor_green_field_is_divergence_free_with_the_pressure_incompressibility_asks() {
    let (v0, rho0, e) = (1.0, 1.0, 1e-4);
    for x in points() {
        let comp = |i: usize| move |p: [f64; 3]| taylor_green_3d::velocity(p, v0)[i];
        let d = |i: usize, axis: usize| partial(&comp(i), x, axis, e);
        let div = d(0, 0) + d(1, 1) + d(2, 2);
        assert!(div.abs() < 1e-8, "∇·u = {div} at {x:?}");
        // ∇²p = −ρ0 ∂_i u_j ∂_j u_i.
        let source: f64 = (0..3).flat_map(|i| (0..3).map(move |j| (i, j))).map(|(i, j)| d(j, i) * d(i, j)).sum();
        let p = |q: [f64; 3]| taylor_green_3d::pressure(q, v0, rho0);
        let lap = laplacian(&p, x, e);
        assert!((lap + rho0 * source).abs() < 1e-5, "∇²p = {lap}, −ρ0 ∂_i u_j ∂_j u_i = {} at {x:?}", -rho0 * source);
    }
    // The mean kinetic energy, exact on a uniform 16³ grid.
    let n = 16;
    let v0 = 2.0;
    let sum: f64 = (0..n * n * n)
        .map(|k| {
            let x = [k % n, (k / n) % n, k / (n * n)].map(|c| TAU * c as f64 / n as f64);
            let u = taylor_green_3d::velocity(x, v0);
            0.5 * (u[0] * u[0] + u[1] * u[1] + u[2] * u[2])
        })
        .sum();
    let mean = sum / (n * n * n) as f64;
    assert!((mean - taylor_green_3d::mean_kinetic_energy(v0)).abs() < 1e-12, "⟨|u|²/2⟩ = {mean}");
}
