//! Neighbour lists read back from the GPU, computed with the solver's own query
//! (shaders/neighbor_query.wgsl) on the current cell-ordered particles: what the tests
//! compare with a brute-force search. Not used by the solver itself.

use crate::gpu::shader::module_with_common;
use crate::gpu::util::{bind_group, compute_pipeline, read_buffer, storage};
use crate::gpu::Gpu;
use crate::sim::{workgroups, Simulation};

/// Runs one neighbour search (keys, sort, ranges, reorder) and returns, for every
/// original particle id, the sorted ids of its neighbours (itself included).
pub fn neighbour_lists(gpu: &Gpu, sim: &mut Simulation, capacity: u32) -> Vec<Vec<u32>> {
    let device = &gpu.device;
    let n = sim.count();
    sim.encode_search_only(gpu);
    let module = module_with_common(device, "neighbor_query.wgsl", include_str!("../../shaders/neighbor_query.wgsl"));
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
    let set = &sim.particles.sets[sim.current_set()];
    let bind = bind_group(
        device,
        &pipeline,
        "neighbour_lists",
        &[(0, sim.params_buffer()), (1, &set.pos), (2, &sim.search.cell_range), (3, &set.id), (4, &lists), (5, &cap)],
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
