//! The initial particle state of a run as the GPU takes it (f32): the scene's fluid
//! lattice at the run's spacing and its initial velocity field (at rest, or the
//! Taylor–Green vortex of Eq. 32–33).

use crate::config::SimConfig;
use crate::scene::spec::InitialVelocity;
use crate::scene::taylor_green::velocity;

/// Positions and velocities in particle-id order.
pub fn initial_state(cfg: &SimConfig) -> (Vec<[f32; 2]>, Vec<[f32; 2]>) {
    let resolved = cfg.scene.resolve(cfg.dx).expect("SimConfig holds a valid spacing");
    debug_assert_eq!(resolved.fluid.len(), cfg.count as usize);
    let x = resolved.fluid;
    let v = x
        .iter()
        .map(|p| match cfg.scene.initial_velocity {
            InitialVelocity::Rest => [0.0, 0.0],
            InitialVelocity::TaylorGreen => velocity(p[0], p[1], 0.0, cfg.nu),
        })
        .map(|v| [v[0] as f32, v[1] as f32])
        .collect();
    (x.into_iter().map(|p| [p[0] as f32, p[1] as f32]).collect(), v)
}
