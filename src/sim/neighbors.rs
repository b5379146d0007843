//! Uniform-grid neighbour search on the GPU: a cell key per particle, a deterministic
//! sort of (cell, index) pairs, the cell start/end table, and the gather of particle data
//! into cell order. The grid's cell is ≥ the support radius and divides the periodic box,
//! so the 3×3 cells around a particle hold all its neighbours (shaders/neighbors.wgsl,
//! query in common.wgsl). The sort is a separate object so another sort, and the compact
//! hash of paper §7 as another key/range scheme, can replace these passes.

use crate::gpu::shader::module_with_common;
use crate::gpu::util::{bind_group, compute_pipeline, storage};
use crate::sim::params::SimParams;
use crate::sim::particles::ParticleBuffers;
use crate::sim::sort::BitonicSort;
use crate::sim::workgroups;

pub struct GridSearch {
    /// (cell, particle index) per sort slot, n_padded long.
    pub pairs: wgpu::Buffer,
    /// [start, end) of each cell in sorted order, grid_n² entries.
    pub cell_range: wgpu::Buffer,
    sort: BitonicSort,
    keys: wgpu::ComputePipeline,
    clear: wgpu::ComputePipeline,
    ranges: wgpu::ComputePipeline,
    reorder: wgpu::ComputePipeline,
    /// Per parity b: keys (reads set b), reorder (set b → set 1 − b).
    keys_bind: [wgpu::BindGroup; 2],
    reorder_bind: [wgpu::BindGroup; 2],
    clear_bind: wgpu::BindGroup,
    ranges_bind: wgpu::BindGroup,
    n: u32,
    n_padded: u32,
    cells: u32,
}

impl GridSearch {
    pub fn new(device: &wgpu::Device, p: &SimParams, params: &wgpu::Buffer, particles: &ParticleBuffers) -> GridSearch {
        let module = module_with_common(device, "neighbors.wgsl", include_str!("../../shaders/neighbors.wgsl"));
        let cells = p.grid_n * p.grid_n;
        let pairs = storage(device, "pairs", 8 * p.n_padded as u64);
        let cell_range = storage(device, "cell_range", 8 * cells as u64);
        let keys = compute_pipeline(device, &module, "cell_keys");
        let clear = compute_pipeline(device, &module, "clear_ranges");
        let ranges = compute_pipeline(device, &module, "cell_ranges");
        let reorder = compute_pipeline(device, &module, "reorder");
        let sets = &particles.sets;
        let keys_bind =
            [0, 1].map(|b| bind_group(device, &keys, "cell_keys", &[(0, params), (1, &pairs), (3, &sets[b].pos)]));
        let reorder_bind = [0, 1].map(|b| {
            let (src, dst) = (&sets[b], &sets[1 - b]);
            bind_group(
                device,
                &reorder,
                "reorder",
                &[
                    (0, params),
                    (1, &pairs),
                    (3, &src.pos),
                    (4, &src.vel),
                    (5, &src.id),
                    (6, &dst.pos),
                    (7, &dst.vel),
                    (8, &dst.id),
                ],
            )
        });
        let clear_bind = bind_group(device, &clear, "clear_ranges", &[(0, params), (2, &cell_range)]);
        let ranges_bind = bind_group(device, &ranges, "cell_ranges", &[(0, params), (1, &pairs), (2, &cell_range)]);
        let sort = BitonicSort::new(device, params, &pairs, p.n_padded);
        GridSearch {
            pairs,
            cell_range,
            sort,
            keys,
            clear,
            ranges,
            reorder,
            keys_bind,
            reorder_bind,
            clear_bind,
            ranges_bind,
            n: p.n,
            n_padded: p.n_padded,
            cells,
        }
    }

    /// Records keys → sort → cell ranges → reorder for a substep of parity `b`; afterwards
    /// set 1 − b holds the particles in cell order and `cell_range` indexes it.
    pub fn encode(&self, pass: &mut wgpu::ComputePass<'_>, b: usize) {
        pass.set_pipeline(&self.keys);
        pass.set_bind_group(0, &self.keys_bind[b], &[]);
        pass.dispatch_workgroups(workgroups(self.n_padded), 1, 1);
        self.sort.encode(pass);
        pass.set_pipeline(&self.clear);
        pass.set_bind_group(0, &self.clear_bind, &[]);
        pass.dispatch_workgroups(workgroups(self.cells), 1, 1);
        pass.set_pipeline(&self.ranges);
        pass.set_bind_group(0, &self.ranges_bind, &[]);
        pass.dispatch_workgroups(workgroups(self.n), 1, 1);
        pass.set_pipeline(&self.reorder);
        pass.set_bind_group(0, &self.reorder_bind[b], &[]);
        pass.dispatch_workgroups(workgroups(self.n), 1, 1);
    }

    /// Dispatches per build (for reports).
    pub fn dispatches(&self) -> usize {
        4 + self.sort.dispatches()
    }
}
