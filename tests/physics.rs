//! Physics of the whole GPU pipeline against the analytic Taylor–Green solution.
mod common;

use iisph::analysis::error::velocity_rmse;
use iisph::config::SimInput;

#[test]
fn taylor_green_1600_particles_to_half_a_second() {
    let (cfg, mut sim) = common::taylor_green(SimInput { particles: 1600, ..Default::default() });
    let steps = (0.5 / cfg.dt).round() as u32;
    let stats = sim.step(common::gpu(), steps);
    let t = steps as f64 * cfg.dt;
    let state = sim.read_state(common::gpu());
    let rmse = velocity_rmse(&state.pos, &state.vel, t, cfg.nu);
    let worst = stats.iter().map(|s| s.avg_density_error).fold(0.0, f32::max);
    let iters: f64 = stats.iter().map(|s| s.iterations as f64).sum::<f64>() / stats.len() as f64;
    eprintln!("t = {t:.4}: rmse = {rmse:.5}, worst avg density error = {worst:.3e}, mean iterations = {iters:.2}");
    eprintln!("first stats: {:?}", &stats[..5]);
    assert!(rmse < 0.05, "rmse {rmse}");
    assert!(worst < 1e-3, "density error {worst}");
}
