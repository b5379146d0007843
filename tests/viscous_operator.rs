//! The viscous term (the reference's, which the GPU's `predict` and `viscous_correction`
//! are held to in tests/gpu_reference.rs and gpu_walls.rs) applied to the Taylor–Green
//! field on its lattice: the decay rate the scheme resolves. Morris et al. 1997's term is
//! weaker than ν∇²v = −2νv by its smoothing error, second order in h (measured: 0.44 %,
//! 0.12 % and 0.037 % at 50², 100² and 200² particles; the tests check 50² and 100²,
//! brute force being O(N²)): β h² ∇⁴v of src/kernel.rs `laplacian_smoothing_coefficient`,
//! which predicts 0.42 % at 50². The corrected term (`--viscous-operator corrected`)
//! subtracts it (docs/validation.md, "The stop criterion and resolution").
use iisph::reference::{iisph as r, neighbors, RefParams};

/// 1 − (a^visc · v)/(−2ν v · v) over the n × n lattice: the relative deficit of the decay.
fn deficit(n: u32) -> f64 {
    deficit_of(&RefParams::taylor_green_lattice(n), n)
}

/// `deficit` of the viscous term that `p` sets (`iisph::viscous_term`).
fn deficit_of(p: &RefParams, n: u32) -> f64 {
    let dx = p.box_size / n as f64;
    let x: Vec<[f64; 2]> = (0..n * n).map(|k| [((k % n) as f64 + 0.5) * dx, ((k / n) as f64 + 0.5) * dx]).collect();
    let v: Vec<[f64; 2]> = x.iter().map(|q| [q[0].sin() * q[1].cos(), -q[0].cos() * q[1].sin()]).collect();
    let nb = neighbors::brute_force(&x, p.box_size, p.h);
    let rho = r::density(p, &nb);
    let a = r::viscous_term(p, &nb, &rho, &v);
    let work: f64 = a.iter().zip(&v).map(|(a, v)| a[0] * v[0] + a[1] * v[1]).sum();
    let energy: f64 = v.iter().map(|v| v[0] * v[0] + v[1] * v[1]).sum();
    1.0 - work / energy / (-2.0 * p.nu)
}

#[test]
fn the_viscous_term_of_the_vortex_converges_at_second_order() {
    let d = [50, 100].map(deficit);
    eprintln!("decay deficit at 50², 100²: {:.4} %, {:.4} %", 100.0 * d[0], 100.0 * d[1]);
    assert!(d[0] > 0.0 && d[0] < 0.01, "the operator is {:.3} % off at 50²", 100.0 * d[0]);
    assert!(d[0] / d[1] > 3.0, "not second order: {d:?}");
}

/// The corrected term (`--viscous-operator corrected`: Morris's less β h² L(L v)) on the
/// same lattices: its deficit is what is left of the smoothing error's h² term, the
/// lattice sum's own offset from the continuum.
#[test]
fn the_corrected_viscous_term_removes_the_smoothing_error() {
    let corrected = |n: u32| {
        let p = RefParams::taylor_green_lattice(n);
        let c = iisph::kernel::laplacian_smoothing_coefficient(2) * p.h * p.h;
        // Δt = 0: the operator alone, without the step's second-order term.
        deficit_of(&RefParams { viscous_correction: c, dt: 0.0, ..p }, n)
    };
    let (morris, fixed) = (deficit(50), [50, 100].map(corrected));
    eprintln!(
        "decay deficit, Morris {:.4} % at 50²; corrected {:.4} %, {:.4} % at 50², 100²",
        100.0 * morris,
        100.0 * fixed[0],
        100.0 * fixed[1]
    );
    assert!(
        fixed[0].abs() < morris / 10.0,
        "corrected {:.4} % against Morris's {:.4} %",
        100.0 * fixed[0],
        100.0 * morris
    );
    assert!(fixed[1].abs() < 5e-4, "{:.4} % at 100²", 100.0 * fixed[1]);
}

/// The corrected step's second-order term (c = β h² − ν Δt/2, `iisph::correction_coefficient`):
/// one viscous step v + Δt a of the vortex on the 50² lattice multiplies it by
/// 1 + Δt (a·v)/(v·v); with the term that factor is within O(Δt³) of the exact e^(−2νΔt)
/// (plus the operator's small remainder), without it within O(Δt²), the explicit step's
/// error, which over t = 4π at Δt = 0.04 and ν = 0.0628 leaves the vortex 0.4 % weak.
#[test]
fn the_corrected_step_is_second_order_in_time() {
    let n = 50;
    let lattice = RefParams::taylor_green_lattice(n);
    let beta_h2 = iisph::kernel::laplacian_smoothing_coefficient(2) * lattice.h * lattice.h;
    let dt = 0.04;
    let p = RefParams { nu: 0.0628319, viscous_correction: beta_h2, ..lattice };
    let exact = (-2.0 * p.nu * dt).exp();
    // The factor of one step whose viscous term is computed at `term_dt` (0: no time term).
    let factor = |term_dt: f64| 1.0 - dt * 2.0 * p.nu * (1.0 - deficit_of(&RefParams { dt: term_dt, ..p.clone() }, n));
    let (first, second) = (factor(0.0) - exact, factor(dt) - exact);
    eprintln!("one step's factor minus e^(-2νΔt): {first:.3e} without the Δt term, {second:.3e} with it");
    assert!(first < 0.0, "the explicit step decays too fast: {first:.3e}");
    assert!(second.abs() < first.abs() / 5.0, "{second:.3e} against {first:.3e}");
}
