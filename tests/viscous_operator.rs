//! The Morris et al. 1997 viscous term (the reference's, which the GPU's `predict` is held
//! to in tests/gpu_reference.rs) applied to the Taylor–Green field on its lattice: the
//! decay rate the scheme resolves. It is weaker than ν∇²v = −2νv by the operator's
//! truncation error, second order in h (measured: 0.44 %, 0.12 % and 0.037 % at 50², 100²
//! and 200² particles; the test checks the first two, brute force being O(N²)), so a converged pressure at 2500 particles lets the vortex decay
//! that much too slowly (docs/validation.md, "The stop criterion and resolution").
use iisph::reference::{iisph as r, neighbors, RefParams};

/// 1 − (a^visc · v)/(−2ν v · v) over the n × n lattice: the relative deficit of the decay.
fn deficit(n: u32) -> f64 {
    let p = RefParams::taylor_green_lattice(n);
    let dx = p.box_size / n as f64;
    let x: Vec<[f64; 2]> = (0..n * n).map(|k| [((k % n) as f64 + 0.5) * dx, ((k / n) as f64 + 0.5) * dx]).collect();
    let v: Vec<[f64; 2]> = x.iter().map(|q| [q[0].sin() * q[1].cos(), -q[0].cos() * q[1].sin()]).collect();
    let nb = neighbors::brute_force(&x, p.box_size, p.h);
    let rho = r::density(&p, &nb);
    let a = r::viscous_acceleration(&p, &nb, &rho, &v);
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
