//! The passes of one IISPH substep (paper §5–6, Algorithm 1) on the CPU in f64, one
//! function per GPU pass so that tests can compare them one by one.
//!
//! All particles have the same mass m = `params.mass`. Every sum runs over the
//! neighbour lists of [`super::neighbors::brute_force`], which include j = i (with
//! W_ii = σ and ∇W_ii = 0). Each pass is written for vectors of D = 2 or 3 components
//! (the kernel normalised in D dimensions); in 2D the sums run in the order they always
//! have.

use super::neighbors::Neighbor;
use super::RefParams;

fn dot<const D: usize>(a: [f64; D], b: [f64; D]) -> f64 {
    (0..D).map(|k| a[k] * b[k]).fold(0.0, |s, t| s + t)
}

/// a − b.
fn sub<const D: usize>(a: [f64; D], b: [f64; D]) -> [f64; D] {
    std::array::from_fn(|k| a[k] - b[k])
}

/// a + f b.
fn add_scaled<const D: usize>(a: [f64; D], f: f64, b: [f64; D]) -> [f64; D] {
    std::array::from_fn(|k| a[k] + f * b[k])
}

/// |x| by `hypot` (in 2D x₀.hypot(x₁) exactly, as hypot(0, a) = |a|).
fn norm<const D: usize>(x: [f64; D]) -> f64 {
    x.iter().fold(0.0, |r: f64, &c| r.hypot(c))
}

/// Density by summation: ρ_i = Σ_j m W_ij (j = i included).
pub fn density<const D: usize>(params: &RefParams, nb: &[Vec<Neighbor<D>>]) -> Vec<f64> {
    nb.iter().map(|ni| params.mass * ni.iter().map(|n| n.w).sum::<f64>()).collect()
}

/// Laminar viscosity of Morris et al. 1997 with μ = ρν:
/// a_i = Σ_{j≠i} m (μ_i+μ_j)/(ρ_i ρ_j) · (x_ij·∇W_ij)/(|x_ij|² + 0.01h²) · v_ij.
pub fn viscous_acceleration<const D: usize>(
    params: &RefParams,
    nb: &[Vec<Neighbor<D>>],
    rho: &[f64],
    v: &[[f64; D]],
) -> Vec<[f64; D]> {
    let eta2 = 0.01 * params.h * params.h;
    nb.iter()
        .enumerate()
        .map(|(i, ni)| {
            let mu_i = rho[i] * params.nu;
            let mut a = [0.0; D];
            for n in ni.iter().filter(|n| n.j != i) {
                let j = n.j;
                let mu_j = rho[j] * params.nu;
                let f = params.mass * (mu_i + mu_j) / (rho[i] * rho[j]) * dot(n.xij, n.grad_w) / (n.r * n.r + eta2);
                a = add_scaled(a, f, sub(v[i], v[j]));
            }
            a
        })
        .collect()
}

/// The viscous term of the substep: [`viscous_acceleration`], less its smoothing error
/// and with the explicit step's second-order term where `params.viscous_correction` =
/// β h² > 0 (`--viscous-operator corrected`, `crate::kernel::laplacian_smoothing_coefficient`):
/// a_i − c L(a)_i with c = [`correction_coefficient`], L Morris's operator with μ = ρ (the
/// viscous acceleration at ν = 1) applied to a itself.
pub fn viscous_term<const D: usize>(
    params: &RefParams,
    nb: &[Vec<Neighbor<D>>],
    rho: &[f64],
    v: &[[f64; D]],
) -> Vec<[f64; D]> {
    let a = viscous_acceleration(params, nb, rho, v);
    if params.viscous_correction == 0.0 {
        return a;
    }
    let lap = viscous_acceleration(&RefParams { nu: 1.0, ..params.clone() }, nb, rho, &a);
    let c = correction_coefficient(params.viscous_correction, params.nu, params.dt);
    a.iter().zip(&lap).map(|(&a, &l)| add_scaled(a, -c, l)).collect()
}

/// c = β h² − ν Δt/2 of the corrected viscous step v* = v + Δt (a − c L(a)), a = ν L v:
/// β h² removes the operator's smoothing error (L v = ∇²v + β h² ∇⁴v + O(h⁴)), −ν Δt/2 adds
/// the exact step's second-order term (Δt²/2) ν² ∇⁴v, so the viscous part of the step is
/// second order in Δt. Positive below the viscous limit Δt ≤ 0.125 h²/ν (β ≥ 1/16).
pub fn correction_coefficient(beta_h2: f64, nu: f64, dt: f64) -> f64 {
    beta_h2 - 0.5 * nu * dt
}

/// Advection prediction v*_i = v_i + Δt a_i^nonp.
pub fn predict_velocity<const D: usize>(params: &RefParams, v: &[[f64; D]], a_nonp: &[[f64; D]]) -> Vec<[f64; D]> {
    v.iter().zip(a_nonp).map(|(&v, &a)| add_scaled(v, params.dt, a)).collect()
}

/// Source term (Eq. 23, 27): s_i = ρ0 − ρ*_i = ρ0 − ρ_i − Δt Σ_j m (v*_i − v*_j)·∇W_ij, or
/// with `params.summation_prediction` ρ*_i = ρ_i + Σ_j m [W(x_ij + Δt (v*_i − v*_j)) − W_ij],
/// which is Σ_j m W(x_ij + Δt (v*_i − v*_j)), the summation density at the drifted
/// positions (over the same neighbours).
pub fn source_term<const D: usize>(
    params: &RefParams,
    nb: &[Vec<Neighbor<D>>],
    rho: &[f64],
    v_star: &[[f64; D]],
) -> Vec<f64> {
    nb.iter()
        .enumerate()
        .map(|(i, ni)| {
            let vij = |n: &Neighbor<D>| sub(v_star[i], v_star[n.j]);
            if params.summation_prediction {
                let change: f64 = ni.iter().map(|n| drifted_w(n.xij, vij(n), params.dt, params.h) - n.w).sum();
                return params.rho0 - rho[i] - params.mass * change;
            }
            let div: f64 = ni.iter().map(|n| params.mass * dot(vij(n), n.grad_w)).sum();
            params.rho0 - rho[i] - params.dt * div
        })
        .collect()
}

/// W(x_ij + Δt v_ij): the kernel between two particles once Δt v_ij has moved them apart.
pub fn drifted_w<const D: usize>(xij: [f64; D], vij: [f64; D], dt: f64, h: f64) -> f64 {
    crate::kernel::w_in(D, norm(add_scaled(xij, dt, vij)), h)
}

/// Per-particle gradient sums of the diagonal: D_i = Σ_j m ∇W_ij and G_i = Σ_j m |∇W_ij|².
pub fn gradient_sums<const D: usize>(params: &RefParams, nb: &[Vec<Neighbor<D>>]) -> (Vec<[f64; D]>, Vec<f64>) {
    nb.iter()
        .map(|ni| {
            let mut d = [0.0; D];
            let mut g = 0.0;
            for n in ni {
                d = add_scaled(d, params.mass, n.grad_w);
                g += params.mass * dot(n.grad_w, n.grad_w);
            }
            (d, g)
        })
        .unzip()
}

/// Diagonal element (Eq. 29, corrected as in DESIGN.md): the coefficient of p_i in (Ap)_i,
/// a_ii = −Δt² (D_i·D_i + m G_i) / ρ_i² (< 0 for any particle with neighbours).
pub fn diagonal<const D: usize>(params: &RefParams, nb: &[Vec<Neighbor<D>>], rho: &[f64]) -> Vec<f64> {
    let (d, g) = gradient_sums(params, nb);
    let dt2 = params.dt * params.dt;
    (0..nb.len()).map(|i| -dt2 * (dot(d[i], d[i]) + params.mass * g[i]) / (rho[i] * rho[i])).collect()
}

/// Pressure acceleration (Eq. 24): a^p_i = −Σ_j m (p_i/ρ_i² + p_j/ρ_j²) ∇W_ij.
pub fn pressure_acceleration<const D: usize>(
    params: &RefParams,
    nb: &[Vec<Neighbor<D>>],
    rho: &[f64],
    p: &[f64],
) -> Vec<[f64; D]> {
    nb.iter()
        .enumerate()
        .map(|(i, ni)| {
            let pi = p[i] / (rho[i] * rho[i]);
            let mut a = [0.0; D];
            for n in ni {
                let f = -params.mass * (pi + p[n.j] / (rho[n.j] * rho[n.j]));
                a = add_scaled(a, f, n.grad_w);
            }
            a
        })
        .collect()
}

/// Pressure Laplacian (Eq. 26): (Ap)_i = Δt² Σ_j m (a^p_i − a^p_j)·∇W_ij.
pub fn pressure_laplacian<const D: usize>(params: &RefParams, nb: &[Vec<Neighbor<D>>], a_p: &[[f64; D]]) -> Vec<f64> {
    let dt2 = params.dt * params.dt;
    nb.iter()
        .enumerate()
        .map(|(i, ni)| {
            let sum: f64 = ni.iter().map(|n| params.mass * dot(sub(a_p[i], a_p[n.j]), n.grad_w)).sum();
            dt2 * sum
        })
        .collect()
}

/// Average relative density error (Eq. 30–31): (1/n) Σ_i |(Ap)_i − s_i| / ρ0.
pub fn average_density_error(params: &RefParams, ap: &[f64], s: &[f64]) -> f64 {
    if ap.is_empty() {
        return 0.0;
    }
    let sum: f64 = ap.iter().zip(s).map(|(ap, s)| (ap - s).abs()).sum();
    sum / (params.rho0 * ap.len() as f64)
}

/// The relative bound's measure of a residual r (or of the source, r = s at p = 0), as the
/// GPU's `reduce_errors` and `source_scale` take it: mean |r_i − r̄|/ρ0 with `mean_free`
/// (a closed periodic box, where the mean is outside the operator's range), else
/// mean |r_i|/ρ0.
pub fn relative_measure(rho0: f64, r: &[f64], mean_free: bool) -> f64 {
    if r.is_empty() {
        return 0.0;
    }
    let n = r.len() as f64;
    let mean = if mean_free { r.iter().sum::<f64>() / n } else { 0.0 };
    r.iter().map(|r| (r - mean).abs()).sum::<f64>() / (rho0 * n)
}

/// Relaxed Jacobi update (Eq. 28): p_i ← p_i + ω (s_i − (Ap)_i) / a_ii, leaving p_i as
/// it is where |a_ii| < 1e-30 (a particle without neighbours).
pub fn jacobi_update(params: &RefParams, p: &mut [f64], ap: &[f64], s: &[f64], a_ii: &[f64]) {
    for i in 0..p.len() {
        if a_ii[i].abs() >= 1e-30 {
            p[i] += params.omega * (s[i] - ap[i]) / a_ii[i];
        }
    }
}

/// Result of the pressure solve.
#[derive(Clone, Debug)]
pub struct PressureSolve {
    /// Final pressure p_i.
    pub p: Vec<f64>,
    /// Iterations run, l.
    pub iterations: u32,
    /// Average density error of the last iteration, measured before its update.
    pub avg_density_error: f64,
}

/// Algorithm 1 from the initial iterate `p0` (Algorithm 1 itself: zeros; the warm start:
/// f·p(t − Δt)), then repeat {a^p, (Ap), error, Jacobi update; l += 1} until
/// (l ≥ min_iterations and error < tolerance and the residual's [`relative_measure`] <
/// relative_tolerance · the source's, unless relative_tolerance ≥ 1) or l ≥ max_iterations,
/// in the periodic box (the mean taken out). The error of an iteration is computed from
/// that iteration's pressure, before its update.
pub fn solve_pressure<const D: usize>(
    params: &RefParams,
    nb: &[Vec<Neighbor<D>>],
    rho: &[f64],
    s: &[f64],
    a_ii: &[f64],
    p0: Vec<f64>,
) -> PressureSolve {
    assert_eq!(p0.len(), nb.len());
    let mut p = p0;
    let mut l = 0u32;
    let mut err;
    let bound = params.relative_tolerance * relative_measure(params.rho0, s, true);
    loop {
        let a_p = pressure_acceleration(params, nb, rho, &p);
        let ap = pressure_laplacian(params, nb, &a_p);
        err = average_density_error(params, &ap, s);
        let r: Vec<f64> = ap.iter().zip(s).map(|(ap, s)| ap - s).collect();
        let met = err < params.tolerance
            && (params.relative_tolerance >= 1.0 || relative_measure(params.rho0, &r, true) < bound);
        jacobi_update(params, &mut p, &ap, s, a_ii);
        l += 1;
        if (l >= params.min_iterations && met) || l >= params.max_iterations {
            break;
        }
    }
    PressureSolve { p, iterations: l, avg_density_error: err }
}

/// Wrap a coordinate into [0, L).
pub fn wrap(x: f64, l: f64) -> f64 {
    let r = x.rem_euclid(l);
    if r >= l {
        0.0
    } else {
        r
    }
}

/// Symplectic Euler: v_i = v*_i + Δt a^p_i, then x_i ← x_i + Δt v_i wrapped into [0, L)^D.
pub fn integrate<const D: usize>(
    params: &RefParams,
    x: &[[f64; D]],
    v_star: &[[f64; D]],
    a_p: &[[f64; D]],
) -> (Vec<[f64; D]>, Vec<[f64; D]>) {
    let l = params.box_size;
    let v: Vec<[f64; D]> = v_star.iter().zip(a_p).map(|(&vs, &a)| add_scaled(vs, params.dt, a)).collect();
    let x = x.iter().zip(&v).map(|(&x, &v)| add_scaled(x, params.dt, v).map(|c| wrap(c, l))).collect();
    (x, v)
}
