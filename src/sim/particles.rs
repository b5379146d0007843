//! The particle buffers (structure of arrays). Position, velocity, original id and
//! pressure exist twice: each substep gathers one set into the other in cell order, so
//! `set[b]` is the source and `set[1 − b]` the current state in a substep of parity b (the
//! pressure travels with its particle, for the warm start p⁰ = f·p(t − Δt)). The other
//! per-particle solver fields exist once. Under DFSPH a set's pressure buffer also holds
//! the divergence solve's pressure, from float `p_div_offset(n)` on (a 256-byte
//! boundary, so that a binding can start there). The vector buffers (x, v, v*, a^p) hold
//! one vector per particle at the dimension's stride (`Dim::vector_bytes`: 8 bytes in 2D,
//! 16 in 3D).

use crate::dim::Dim;
use crate::gpu::util::{storage, storage_init};
use crate::sim::mirror::Mirrors;

/// x, v and id of every particle, in one order.
pub struct ParticleSet {
    pub pos: wgpu::Buffer,
    pub vel: wgpu::Buffer,
    pub id: wgpu::Buffer,
    /// p_i: the Jacobi iterate during a substep, then the final pressure; under DFSPH
    /// followed by the divergence solve's p_i at `p_div_offset`.
    pub p: wgpu::Buffer,
}

/// All per-particle storage of the simulation.
pub struct ParticleBuffers {
    pub sets: [ParticleSet; 2],
    /// ρ_i, density by summation.
    pub rho: wgpu::Buffer,
    /// v*_i = v_i + Δt a_i^nonp.
    pub v_star: wgpu::Buffer,
    /// (s_i, a_ii, ρ_i², 0): s_i = ρ0 − ρ*_i (Eq. 27), a_ii (Eq. 29), and ρ_i² for q_i.
    pub sd: wgpu::Buffer,
    /// q_i = p_i/ρ_i², kept with p_i during the solve (what a^p, Eq. 24, reads).
    pub q: wgpu::Buffer,
    /// a^p_i (Eq. 24).
    pub a_p: wgpu::Buffer,
    /// Texture copies of x, v, ρ, v*, q and a^p for the neighbour loops (src/sim/mirror.rs).
    pub mirrors: Mirrors,
    /// The dimension the buffers are laid out for: a vector buffer holds one
    /// `dim.vector_bytes()` vector per particle.
    pub dim: Dim,
}

impl ParticleBuffers {
    /// Uploads the initial 2D state into set 0 (set 1 is filled by the first reorder);
    /// `divergence`: room for the divergence solve's pressure (DFSPH).
    pub fn new(device: &wgpu::Device, x: &[[f32; 2]], v: &[[f32; 2]], divergence: bool) -> ParticleBuffers {
        ParticleBuffers::in_dim(device, Dim::Two, x.as_flattened(), v.as_flattened(), divergence)
    }

    /// `new` in dimension `dim`: `x` and `v` hold `dim.n()` floats per particle, laid
    /// out at the buffers' stride here (`Dim::pack`).
    pub fn in_dim(device: &wgpu::Device, dim: Dim, x: &[f32], v: &[f32], divergence: bool) -> ParticleBuffers {
        assert_eq!(x.len(), v.len(), "positions and velocities of different counts");
        let count = (x.len() / dim.n()) as u32;
        let n = u64::from(count);
        let vector = dim.vector_bytes();
        let p_len = if divergence { p_div_offset(count) + n } else { n };
        let ids: Vec<u32> = (0..count).collect();
        let set0 = ParticleSet {
            pos: storage_init(device, "pos0", bytemuck::cast_slice(&dim.pack(x))),
            vel: storage_init(device, "vel0", bytemuck::cast_slice(&dim.pack(v))),
            id: storage_init(device, "id0", bytemuck::cast_slice(&ids)),
            p: storage(device, "p0", 4 * p_len),
        };
        let set1 = ParticleSet {
            pos: storage(device, "pos1", vector * n),
            vel: storage(device, "vel1", vector * n),
            id: storage(device, "id1", 4 * n),
            p: storage(device, "p1", 4 * p_len),
        };
        ParticleBuffers {
            sets: [set0, set1],
            rho: storage(device, "rho", 4 * n),
            v_star: storage(device, "v_star", vector * n),
            sd: storage(device, "s, a_ii, rho^2", 16 * n),
            q: storage(device, "p/rho^2", 4 * n),
            a_p: storage(device, "a_p", vector * n),
            mirrors: Mirrors::new(device, count, dim),
            dim,
        }
    }
}

/// The float index in a set's pressure buffer where DFSPH's divergence pressures start:
/// n rounded up to 64 floats (256 bytes, the storage-binding offset alignment). Twin of
/// `p_div_offset` in common.wgsl.
pub fn p_div_offset(n: u32) -> u64 {
    u64::from(n).div_ceil(64) * 64
}
