//! Velocity error against the analytic Taylor–Green field (Eq. 34–35), evaluated at each
//! particle's own position.

use crate::scene::taylor_green::velocity;

/// sqrt(mean_i |v_i − v_exact(x_i, t)|²) — the paper's Fig. 4 RMSE.
pub fn velocity_rmse(pos: &[[f32; 2]], vel: &[[f32; 2]], t: f64, nu: f64) -> f64 {
    assert_eq!(pos.len(), vel.len());
    let sum: f64 = pos
        .iter()
        .zip(vel)
        .map(|(x, v)| {
            let e = velocity(x[0] as f64, x[1] as f64, t, nu);
            let (du, dv) = (v[0] as f64 - e[0], v[1] as f64 - e[1]);
            du * du + dv * dv
        })
        .sum();
    (sum / pos.len().max(1) as f64).sqrt()
}

/// max_i |v_i|.
pub fn max_speed(vel: &[[f32; 2]]) -> f64 {
    vel.iter().map(|v| (v[0] as f64).hypot(v[1] as f64)).fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rmse_of_the_exact_field_is_zero_and_of_a_zero_field_is_its_rms() {
        let pos: Vec<[f32; 2]> = (0..100).map(|k| [0.0628 * k as f32, 0.05 * k as f32]).collect();
        let exact: Vec<[f32; 2]> = pos
            .iter()
            .map(|x| {
                let e = velocity(x[0] as f64, x[1] as f64, 0.3, 0.1);
                [e[0] as f32, e[1] as f32]
            })
            .collect();
        assert!(velocity_rmse(&pos, &exact, 0.3, 0.1) < 1e-7);
        let zero = vec![[0.0f32; 2]; 100];
        let rms = (exact.iter().map(|v| (v[0] as f64).powi(2) + (v[1] as f64).powi(2)).sum::<f64>() / 100.0).sqrt();
        assert!((velocity_rmse(&pos, &zero, 0.3, 0.1) - rms).abs() < 1e-6);
    }
}
