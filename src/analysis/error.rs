//! Error metrics of a simulated state against the analytic Taylor–Green field
//! (Eq. 34–35), each evaluated at the particles' own positions.

use crate::scene::taylor_green::velocity;

/// The velocity errors of one sampled state.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct VelocityErrors {
    /// sqrt(mean_i |v_i − v_exact(x_i, t)|²) — the paper's Fig. 4 quantity.
    pub rmse: f64,
    /// rmse / e^(−2νt): the error relative to the decaying amplitude.
    pub rmse_rel: f64,
    /// mean_i |‖v_i‖ − ‖v_exact(x_i)‖| / mean_i ‖v_exact(x_i)‖ — PySPH's L1 metric.
    pub l1: f64,
    /// |max_i ‖v_i‖ − e^(−2νt)| / e^(−2νt).
    pub linf: f64,
    /// max_i ‖v_i‖.
    pub vmax: f64,
    /// The exact peak speed e^(−2νt).
    pub vmax_exact: f64,
}

/// All metrics of `pos`, `vel` at time t for viscosity ν (unit initial amplitude).
pub fn velocity_errors(pos: &[[f32; 2]], vel: &[[f32; 2]], t: f64, nu: f64) -> VelocityErrors {
    assert_eq!(pos.len(), vel.len());
    let n = pos.len().max(1) as f64;
    let (mut sq, mut abs_diff, mut exact_sum, mut vmax) = (0.0, 0.0, 0.0, 0.0f64);
    for (x, v) in pos.iter().zip(vel) {
        let e = velocity(x[0] as f64, x[1] as f64, t, nu);
        let (u, w) = (v[0] as f64, v[1] as f64);
        sq += (u - e[0]).powi(2) + (w - e[1]).powi(2);
        let speed = u.hypot(w);
        let exact = e[0].hypot(e[1]);
        abs_diff += (speed - exact).abs();
        exact_sum += exact;
        vmax = vmax.max(speed);
    }
    let amplitude = (-2.0 * nu * t).exp();
    let rmse = (sq / n).sqrt();
    VelocityErrors {
        rmse,
        rmse_rel: rmse / amplitude,
        l1: if exact_sum > 0.0 { abs_diff / exact_sum } else { 0.0 },
        linf: (vmax - amplitude).abs() / amplitude,
        vmax,
        vmax_exact: amplitude,
    }
}

/// sqrt(mean_i |v_i − v_exact(x_i, t)|²).
pub fn velocity_rmse(pos: &[[f32; 2]], vel: &[[f32; 2]], t: f64, nu: f64) -> f64 {
    velocity_errors(pos, vel, t, nu).rmse
}

/// max_i |v_i|.
pub fn max_speed(vel: &[[f32; 2]]) -> f64 {
    vel.iter().map(|v| (v[0] as f64).hypot(v[1] as f64)).fold(0.0, f64::max)
}

/// Least-squares slope of ln(v) against t (the fitted decay rate; exact: −2ν).
pub fn decay_rate(t: &[f64], v: &[f64]) -> Option<f64> {
    let pts: Vec<(f64, f64)> = t.iter().zip(v).filter(|(_, &v)| v > 0.0).map(|(&t, &v)| (t, v.ln())).collect();
    if pts.len() < 2 {
        return None;
    }
    let n = pts.len() as f64;
    let (st, sy) = pts.iter().fold((0.0, 0.0), |(a, b), p| (a + p.0, b + p.1));
    let (mt, my) = (st / n, sy / n);
    let (num, den) = pts.iter().fold((0.0, 0.0), |(a, b), p| (a + (p.0 - mt) * (p.1 - my), b + (p.0 - mt).powi(2)));
    (den > 0.0).then(|| num / den)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn exact_field(pos: &[[f32; 2]], t: f64, nu: f64, scale: f64) -> Vec<[f32; 2]> {
        pos.iter()
            .map(|x| {
                let e = velocity(x[0] as f64, x[1] as f64, t, nu);
                [(scale * e[0]) as f32, (scale * e[1]) as f32]
            })
            .collect()
    }

    #[test]
    fn the_exact_field_has_no_error() {
        let pos: Vec<[f32; 2]> = (0..400).map(|k| [0.0157 * k as f32, 0.0311 * k as f32 % 6.0]).collect();
        let e = velocity_errors(&pos, &exact_field(&pos, 0.3, 0.1, 1.0), 0.3, 0.1);
        assert!(e.rmse < 1e-7 && e.l1 < 1e-6, "{e:?}");
        assert!((e.vmax_exact - (-0.06f64).exp()).abs() < 1e-15);
    }

    #[test]
    fn a_uniformly_scaled_field_gives_the_hand_computed_errors() {
        // v = 0.9 v_exact: every speed is 10 % low, so l1 = 0.1; rmse = 0.1 · rms(v_exact).
        let pos = [[0.5f32, 0.7], [1.5, 2.5], [3.0, 0.2], [4.4, 5.1]];
        let vel = exact_field(&pos, 1.0, 0.1, 0.9);
        let e = velocity_errors(&pos, &vel, 1.0, 0.1);
        let exact = exact_field(&pos, 1.0, 0.1, 1.0);
        let rms = (exact.iter().map(|v| (v[0] as f64).powi(2) + (v[1] as f64).powi(2)).sum::<f64>() / 4.0).sqrt();
        assert!((e.l1 - 0.1).abs() < 1e-6, "{e:?}");
        assert!((e.rmse - 0.1 * rms).abs() < 1e-6, "{e:?}");
        assert!((e.rmse_rel - e.rmse / (-0.2f64).exp()).abs() < 1e-12);
        let vmax = exact.iter().map(|v| 0.9 * (v[0] as f64).hypot(v[1] as f64)).fold(0.0, f64::max);
        assert!((e.vmax - vmax).abs() < 1e-6);
        assert!((e.linf - ((vmax - (-0.2f64).exp()).abs() / (-0.2f64).exp())).abs() < 1e-6);
    }

    #[test]
    fn zero_field_rmse_is_the_exact_rms_and_l1_is_one() {
        let pos = [[1.0f32, 2.0], [2.0, 1.0], [0.3, 0.9]];
        let e = velocity_errors(&pos, &[[0.0; 2]; 3], 0.0, 0.1);
        let exact = exact_field(&pos, 0.0, 0.1, 1.0);
        let rms = (exact.iter().map(|v| (v[0] as f64).powi(2) + (v[1] as f64).powi(2)).sum::<f64>() / 3.0).sqrt();
        assert!((e.rmse - rms).abs() < 1e-7 && (e.l1 - 1.0).abs() < 1e-12 && (e.linf - 1.0).abs() < 1e-12);
    }

    #[test]
    fn decay_rate_of_an_exponential() {
        let t: Vec<f64> = (0..20).map(|k| k as f64 * 0.25).collect();
        let v: Vec<f64> = t.iter().map(|t| 0.8 * (-0.2 * t).exp()).collect();
        assert!((decay_rate(&t, &v).unwrap() + 0.2).abs() < 1e-12);
    }
}
