//! Physics of the whole GPU pipeline against the analytic Taylor–Green solution.
//!
//! The paper's plain algorithm (`--remedy none`). Bound: at t = 0.5 the exact amplitude is e^(−2·0.1·0.5) = 0.905. A 40×40 lattice with
//! h = 1.3 dx resolves the single Fourier mode with a few per cent of error; 0.03 is
//! 3.3 % of the amplitude (measured on lavapipe: 0.0173). Up to t ≈ 0.5 the solver still
//! converges in a few iterations; later the particle disorder's mean-density bias grows
//! past the tolerance and the plain algorithm degrades (see README, Validation).
mod common;

use iisph::analysis::error::velocity_rmse;
use iisph::config::{Remedy, SimInput};

#[test]
fn plain_iisph_taylor_green_1600_particles_to_half_a_second() {
    let gpu = &common::gpu();
    let (cfg, mut sim) = common::taylor_green(SimInput { particles: 1600, remedy: Remedy::None, ..Default::default() });
    let steps = (0.5 / cfg.dt).round() as u32;
    let stats = sim.step(gpu, steps);
    let t = steps as f64 * cfg.dt;
    let state = sim.read_state(gpu);
    let rmse = velocity_rmse(&state.pos, &state.vel, t, cfg.nu);
    let worst = stats.iter().map(|s| s.avg_density_error).fold(0.0, f32::max);
    let iters: f64 = stats.iter().map(|s| s.iterations as f64).sum::<f64>() / stats.len() as f64;
    eprintln!("t = {t:.4}: rmse = {rmse:.5}, worst avg density error = {worst:.3e}, mean iterations = {iters:.2}");
    eprintln!("first stats: {:?}", &stats[..5]);
    assert!(rmse < 0.03, "rmse {rmse}");
    assert!(worst < 1e-3, "density error {worst}");
}
