//! Neighbour queries outside the solver: lists read back from the GPU, computed with the
//! solver's own query (shaders/neighbor_query.wgsl: query.wgsl's runs and images,
//! r < support), which the tests compare with a brute-force search — on a `Simulation`
//! (`neighbour_lists`) or on any particle set with any search parameters, unbounded
//! included (`search_once`); and `KernelSumPass`, one solver-like query pass for
//! `iisph bench`. Not used by the solver itself.

use crate::gpu::shader::module_with_query;
use crate::gpu::util::{bind_group, bind_group_with, compute_pipeline, read_buffer, storage, Resource};
use crate::gpu::Gpu;
use crate::kernel;
use crate::sim::neighbors::{NeighborSearch, SEARCH_HASH, SEARCH_UNBOUNDED};
use crate::sim::params::{padded_len, SimParams};
use crate::sim::particles::ParticleBuffers;
use crate::sim::sort::SortMethod;
use crate::sim::{workgroups, Simulation};

/// Runs one neighbour search (keys, sort, ranges, reorder) and returns, for every
/// original particle id, the sorted ids of its neighbours (itself included).
pub fn neighbour_lists(gpu: &Gpu, sim: &mut Simulation, capacity: u32) -> Vec<Vec<u32>> {
    sim.encode_search_only(gpu);
    let set = &sim.particles.sets[sim.current_set()];
    query_lists(gpu, sim.params_buffer(), sim.count(), &set.pos, &set.id, &sim.search.cell_range, capacity)
}

/// What one standalone search produced.
pub struct SearchOutcome {
    /// Per original particle index, the sorted indices of its neighbours (itself included).
    pub lists: Vec<Vec<u32>>,
    /// The sorted (key, index) pairs.
    pub pairs: Vec<[u32; 2]>,
}

/// Builds the search that `p` describes (`p.n` = x.len()) over the particles `x`, sorting
/// with `sort`, runs the query and reads back the lists and the sorted pairs.
pub fn search_once(gpu: &Gpu, p: &SimParams, sort: SortMethod, x: &[[f32; 2]], capacity: u32) -> SearchOutcome {
    assert_eq!(p.n as usize, x.len());
    let device = &gpu.device;
    let params = wgpu::util::DeviceExt::create_buffer_init(
        device,
        &wgpu::util::BufferInitDescriptor {
            label: Some("params"),
            contents: bytemuck::bytes_of(p),
            usage: wgpu::BufferUsages::UNIFORM,
        },
    );
    let particles = ParticleBuffers::new(device, x, &vec![[0.0; 2]; x.len()], false);
    let search = NeighborSearch::new(device, p, &params, &particles, sort);
    let mut encoder = device.create_command_encoder(&Default::default());
    {
        let mut pass = encoder.begin_compute_pass(&Default::default());
        search.encode(&mut pass, 0);
    }
    gpu.queue.submit([encoder.finish()]);
    let set = &particles.sets[1];
    let lists = query_lists(gpu, &params, p.n, &set.pos, &set.id, &search.cell_range, capacity);
    let raw = read_buffer(device, &gpu.queue, &search.pairs);
    let pairs: Vec<[u32; 2]> = bytemuck::cast_slice(&raw[..8 * x.len()]).to_vec();
    SearchOutcome { lists, pairs }
}

/// Parameters of a compact-hash search in the unbounded plane: cell size d = the support
/// 2h (paper §7.1.1), a table of `hash_size` slots, no periodic box.
pub fn unbounded_params(n: u32, h: f32, hash_size: u32) -> SimParams {
    let support = kernel::SUPPORT_OVER_H as f32 * h;
    SimParams {
        n,
        n_padded: padded_len(n),
        cell_size: support,
        h,
        support,
        sigma: kernel::sigma(h as f64) as f32,
        search: SEARCH_HASH | SEARCH_UNBOUNDED,
        hash_size,
        ..bytemuck::Zeroable::zeroed()
    }
}

fn query_lists(
    gpu: &Gpu,
    params: &wgpu::Buffer,
    n: u32,
    pos: &wgpu::Buffer,
    id: &wgpu::Buffer,
    cell_range: &wgpu::Buffer,
    capacity: u32,
) -> Vec<Vec<u32>> {
    let device = &gpu.device;
    let module = query_module(device);
    let pipeline = compute_pipeline(device, &module, "neighbour_lists");
    let lists = storage(device, "neighbour lists", 4 * (capacity as u64 + 1) * n as u64);
    let cap = wgpu::util::DeviceExt::create_buffer_init(
        device,
        &wgpu::util::BufferInitDescriptor {
            label: Some("capacity"),
            contents: bytemuck::cast_slice(&[capacity, 0, 0, 0]),
            usage: wgpu::BufferUsages::UNIFORM,
        },
    );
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
        let module = query_module(device);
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

/// neighbor_query.wgsl (after common.wgsl and query.wgsl).
fn query_module(device: &wgpu::Device) -> wgpu::ShaderModule {
    module_with_query(device, "neighbor_query.wgsl", include_str!("../../shaders/neighbor_query.wgsl"), 0)
}
