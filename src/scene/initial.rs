//! The initial particle state of a run as the GPU takes it (f32), from the Taylor–Green
//! lattice and Eq. 32–33.

use crate::config::SimConfig;
use crate::scene::taylor_green::{initial_positions, velocity};

/// Positions and velocities in particle-id order.
pub fn taylor_green_state(cfg: &SimConfig) -> (Vec<[f32; 2]>, Vec<[f32; 2]>) {
    let x = initial_positions(cfg.n_side);
    let v = x.iter().map(|p| velocity(p[0], p[1], 0.0, cfg.nu)).map(|v| [v[0] as f32, v[1] as f32]).collect();
    (x.into_iter().map(|p| [p[0] as f32, p[1] as f32]).collect(), v)
}
