//! The GPU simulation. Each pass family is a Rust file paired with `shaders/<name>.wgsl`:
//! `neighbors` (cell keys: dense grid or compact hash; cell ranges, reordering), `sort`
//! (bitonic, and the choice of sort), `radix` (LSD radix sort), `iisph` (density,
//! prediction, a_ii, s_i, Jacobi, integration), `health` (the per-substep blow-up check:
//! non-finite counts, momentum); `particles` owns the buffers, `mirror` their textures
//! for loads at a neighbour's index, `params` the
//! uniform block, `frame_start` the adaptive Jacobi cap of frames and the snapshots that
//! let a frame be recomputed, and `step` the `Simulation` that encodes substeps.
pub mod counting;
pub mod frame_start;
pub mod health;
pub mod iisph;
pub mod mirror;
pub mod neighbors;
pub mod params;
pub mod particles;
pub mod query;
pub mod radix;
pub mod solids;
pub mod sort;
pub mod step;

pub use step::{Field, FrameStats, ParticleState, Simulation, SubstepStat};

/// Invocations per workgroup of every particle pass (`WG` in common.wgsl).
pub const WORKGROUP: u32 = 256;

/// Workgroups to cover `items` invocations.
pub fn workgroups(items: u32) -> u32 {
    items.div_ceil(WORKGROUP).max(1)
}
