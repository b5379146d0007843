//! The initial particle state of a run as the GPU takes it (f32): the Taylor–Green
//! scene's fluid lattice at the run's spacing and the velocity of Eq. 32–33.

use crate::config::SimConfig;
use crate::scene::spec::Scene;
use crate::scene::taylor_green::velocity;

/// Positions and velocities in particle-id order.
pub fn taylor_green_state(cfg: &SimConfig) -> (Vec<[f32; 2]>, Vec<[f32; 2]>) {
    let resolved = Scene::taylor_green().resolve(cfg.dx).expect("SimConfig holds a valid spacing");
    debug_assert_eq!(resolved.block_sides, [[cfg.n_side, cfg.n_side]]);
    let x = resolved.fluid;
    let v = x.iter().map(|p| velocity(p[0], p[1], 0.0, cfg.nu)).map(|v| [v[0] as f32, v[1] as f32]).collect();
    (x.into_iter().map(|p| [p[0] as f32, p[1] as f32]).collect(), v)
}
