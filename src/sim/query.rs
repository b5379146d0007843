//! Neighbour queries outside the solver: lists read back from the GPU, computed with the
//! solver's own query (shaders/neighbor_query.wgsl: query.wgsl's runs and images,
//! r < support), which the tests compare with a brute-force search — on a `Simulation`
//! (`neighbour_lists`) or on any particle set with any search parameters, unbounded
//! included (`search_once`); and `KernelSumPass`, one solver-like query pass for
//! `iisph bench`. Not used by the solver itself.

use crate::dim::Dim;
use crate::gpu::shader::module_with_query_in;
use crate::gpu::util::{bind_group, bind_group_with, compute_pipeline, read_buffer, storage, uniform_init, Resource};
use crate::gpu::Gpu;
use crate::kernel;
use crate::sim::neighbors::{grid_for, open_bits, NeighborMethod, NeighborSearch, SEARCH_HASH};
use crate::sim::params::{padded_len, uniform_vec, SimParams};
use crate::sim::particles::ParticleBuffers;
use crate::sim::sort::SortMethod;
use crate::sim::{workgroups, Simulation};

/// Runs one neighbour search (keys, sort, ranges, reorder) and returns, for every
/// original particle id, the sorted ids of its neighbours (itself included).
pub fn neighbour_lists(gpu: &Gpu, sim: &mut Simulation, capacity: u32) -> Vec<Vec<u32>> {
    sim.encode_search_only(gpu);
    let set = &sim.particles.sets[sim.current_set()];
    let dim = sim.particles.dim;
    query_lists(gpu, dim, sim.params_buffer(), sim.count(), &set.pos, &set.id, &sim.search.cell_range, capacity)
}

/// What one standalone search produced.
pub struct SearchOutcome {
    /// Per original particle index, the sorted indices of its neighbours (itself included).
    pub lists: Vec<Vec<u32>>,
    /// The sorted (key, index) pairs.
    pub pairs: Vec<[u32; 2]>,
}

/// Builds the search that `p` describes (`p.n` = x.len()) over the 2D particles `x`,
/// sorting with `sort`, runs the query and reads back the lists and the sorted pairs.
pub fn search_once(gpu: &Gpu, p: &SimParams, sort: SortMethod, x: &[[f32; 2]], capacity: u32) -> SearchOutcome {
    search_once_in(gpu, Dim::Two, p, sort, x.as_flattened(), capacity)
}

/// `search_once` in dimension `dim`: `x` holds `dim.n()` floats per particle.
pub fn search_once_in(gpu: &Gpu, dim: Dim, p: &SimParams, sort: SortMethod, x: &[f32], capacity: u32) -> SearchOutcome {
    assert_eq!(p.n as usize * dim.n(), x.len());
    let n = p.n as usize;
    let device = &gpu.device;
    let params = uniform_init(device, "params", bytemuck::bytes_of(p));
    let particles = ParticleBuffers::in_dim(device, dim, x, &vec![0.0; x.len()], false);
    let search = NeighborSearch::new(device, p, &params, &particles, sort);
    let mut encoder = device.create_command_encoder(&Default::default());
    {
        let mut pass = encoder.begin_compute_pass(&Default::default());
        search.encode(&mut pass, 0);
    }
    gpu.queue.submit([encoder.finish()]);
    let set = &particles.sets[1];
    let lists = query_lists(gpu, dim, &params, p.n, &set.pos, &set.id, &search.cell_range, capacity);
    let raw = read_buffer(device, &gpu.queue, &search.pairs);
    let pairs: Vec<[u32; 2]> = bytemuck::cast_slice(&raw[..8 * n]).to_vec();
    SearchOutcome { lists, pairs }
}

/// Parameters of a compact-hash search in the unbounded plane: cell size d = the support
/// 2h (paper §7.1.1), a table of `hash_size` slots, no periodic box.
pub fn unbounded_params(n: u32, h: f32, hash_size: u32) -> SimParams {
    unbounded_params_in(Dim::Two, n, h, hash_size)
}

/// `unbounded_params` in dimension `dim` (the unbounded space in 3D).
pub fn unbounded_params_in(dim: Dim, n: u32, h: f32, hash_size: u32) -> SimParams {
    let support = kernel::SUPPORT_OVER_H as f32 * h;
    SimParams {
        n,
        n_padded: padded_len(n),
        cell_size: support,
        h,
        support,
        sigma: kernel::sigma_in(dim.n(), h as f64) as f32,
        search: SEARCH_HASH | open_bits(&vec![false; dim.n()]),
        hash_size,
        ..bytemuck::Zeroable::zeroed()
    }
}

/// Parameters of a search in dimension `dim` over the box [0, size) whose axes `periodic`
/// wrap (the others bounded), for `n` particles of smoothing length `h`, by `method`
/// (hash: `hash_size` slots): the cells of `grid_for`, the kernel normalised in `dim`.
pub fn box_params(
    dim: Dim,
    n: u32,
    h: f64,
    size: &[f64],
    periodic: &[bool],
    method: NeighborMethod,
    hash_size: u32,
) -> SimParams {
    assert!(size.len() == dim.n() && periodic.len() == dim.n(), "a box of {} sides in {dim:?}", size.len());
    let support = kernel::SUPPORT_OVER_H * h;
    let (cell_size, grid) = grid_for(size, periodic, support);
    let size: Vec<f32> = size.iter().map(|&l| l as f32).collect();
    SimParams {
        n,
        n_padded: padded_len(n),
        box_size: uniform_vec(&size),
        grid_n: uniform_vec(&grid),
        cell_size: cell_size as f32,
        h: h as f32,
        support: support as f32,
        sigma: kernel::sigma_in(dim.n(), h) as f32,
        search: method.search_bits() | open_bits(periodic),
        hash_size,
        ..bytemuck::Zeroable::zeroed()
    }
}

#[allow(clippy::too_many_arguments)]
fn query_lists(
    gpu: &Gpu,
    dim: Dim,
    params: &wgpu::Buffer,
    n: u32,
    pos: &wgpu::Buffer,
    id: &wgpu::Buffer,
    cell_range: &wgpu::Buffer,
    capacity: u32,
) -> Vec<Vec<u32>> {
    let device = &gpu.device;
    let module = query_module(device, dim);
    let pipeline = compute_pipeline(device, &module, "neighbour_lists");
    let lists = storage(device, "neighbour lists", 4 * (capacity as u64 + 1) * n as u64);
    let cap = uniform_init(device, "capacity", bytemuck::cast_slice(&[capacity, 0, 0, 0]));
    let bind = bind_group(
        device,
        &pipeline,
        "neighbour_lists",
        &[(0, params), (1, pos), (2, cell_range), (3, id), (4, &lists), (5, &cap)],
    );
    let mut encoder = device.create_command_encoder(&Default::default());
    {
        let mut pass = encoder.begin_compute_pass(&Default::default());
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, &bind, &[]);
        pass.dispatch_workgroups(workgroups(n), 1, 1);
    }
    gpu.queue.submit([encoder.finish()]);
    let raw: Vec<u32> = bytemuck::cast_slice(&read_buffer(device, &gpu.queue, &lists)).to_vec();
    let stride = capacity as usize + 1;
    (0..n as usize)
        .map(|i| {
            let count = raw[i * stride] as usize;
            assert!(
                count <= capacity as usize,
                "particle {i} has {count} neighbours, more than the capacity {capacity}"
            );
            let mut ids = raw[i * stride + 1..i * stride + 1 + count].to_vec();
            ids.sort_unstable();
            ids
        })
        .collect()
}

/// Σ_j W(r_ij) over each particle's neighbours (shaders/neighbor_query.wgsl,
/// `kernel_sum`): a stand-in for one solver pass, for timing the query of each search.
pub struct KernelSumPass {
    pipeline: wgpu::ComputePipeline,
    /// Per particle set.
    bind: [wgpu::BindGroup; 2],
    n: u32,
    /// The per-slot sums.
    pub sums: wgpu::Buffer,
}

impl KernelSumPass {
    pub fn new(
        device: &wgpu::Device,
        params: &wgpu::Buffer,
        n: u32,
        particles: &ParticleBuffers,
        cell_range: &wgpu::Buffer,
    ) -> KernelSumPass {
        let module = query_module(device, particles.dim);
        let pipeline = compute_pipeline(device, &module, "kernel_sum");
        let sums = storage(device, "kernel sums", 4 * n as u64);
        let bind = [0, 1].map(|k| {
            use Resource::{Buffer, Texture};
            let entries = [
                (0, Buffer(params)),
                (1, Buffer(&particles.sets[k].pos)),
                (2, Buffer(cell_range)),
                (6, Buffer(&sums)),
                (7, Texture(&particles.mirrors.xv.view)),
            ];
            bind_group_with(device, &pipeline, "kernel_sum", &entries)
        });
        KernelSumPass { pipeline, bind, n, sums }
    }

    /// Records the pass over particle set `set` (the one the last build sorted into).
    pub fn encode(&self, pass: &mut wgpu::ComputePass<'_>, set: usize) {
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &self.bind[set], &[]);
        pass.dispatch_workgroups(workgroups(self.n), 1, 1);
    }
}

/// neighbor_query.wgsl (after common.wgsl and query.wgsl) in dimension `dim`.
fn query_module(device: &wgpu::Device, dim: Dim) -> wgpu::ShaderModule {
    module_with_query_in(device, dim, "neighbor_query.wgsl", include_str!("../../shaders/neighbor_query.wgsl"), 0)
}
