//! Counting sort of the neighbour search's (key, index) pairs (`--sort counting`;
//! shaders/counting.wgsl), for keys below a bound of the order of n — cell indices and
//! hash slots: count each key, prefix-sum the counts, scatter every pair into its key's
//! run (atomics: any order within a run), then place each pair at its run's start plus
//! the number of the run's pairs with a smaller index. That is the (key, index) order of
//! the bitonic and radix sorts, deterministically, in six dispatches whatever the key
//! bits, none with a workgroup barrier. Its prefix sums give every key's run [start, end)
//! (an empty key's run empty where it would be), in a table of its own or in the
//! neighbour search's, given to it. Each pair's placement loops over its own run, so a
//! run must stay below llvmpipe's loop limit (65 535 pairs in one cell or slot: beyond
//! it, so do the cell walks of the solver's passes).

use crate::gpu::shader::module_with_common;
use crate::gpu::util::{bind_group, compute_pipeline, storage, uniform_init};
use crate::sim::workgroups;

/// The most blocks of keys of the prefix sum (one invocation scans their sums, within
/// llvmpipe's loop limit); a block has 64 keys, or more where needed.
pub const MAX_BLOCKS: u32 = 32_768;

/// The largest key bound (a block of 1024 keys, summed by one invocation). The search's
/// keys stay far below it (grid cells and hash slots number at most n + 1, and n ≤ 2²³:
/// `frame_loop::max_particles`).
pub const MAX_KEYS: u32 = 1 << 25;

/// Keys per block of the prefix sum for `keys` keys: 64, or the power of two that keeps
/// the blocks within `MAX_BLOCKS`.
pub fn block_len(keys: u32) -> u32 {
    keys.div_ceil(MAX_BLOCKS).next_power_of_two().max(64)
}

/// The passes, in order: entry point and the bindings it uses.
const PASSES: [(&str, &[u32]); 6] = [
    ("count_keys", &[1, 3, 6]),
    ("sum_blocks", &[3, 5, 6]),
    ("scan_blocks", &[5, 6]),
    ("run_starts", &[3, 4, 5, 6, 7]),
    ("scatter", &[1, 4, 6, 8]),
    ("rank_runs", &[2, 6, 7, 8]),
];

pub struct CountingSort {
    pipelines: Vec<wgpu::ComputePipeline>,
    binds: Vec<wgpu::BindGroup>,
    /// Workgroups of each pass.
    groups: [u32; 6],
    /// The unsorted pairs (the sort's input).
    input: wgpu::Buffer,
    _buffers: [wgpu::Buffer; 5],
    /// The runs' table when none was given.
    _own_table: Option<wgpu::Buffer>,
}

impl CountingSort {
    /// A sort of `n` pairs with keys < `key_bound` (≤ `MAX_KEYS`) into `pairs` (at least
    /// n long). Each sort writes every key's run [start, end) into `table` (≥ `key_bound`
    /// entries; without one, into a table of its own), an empty key's run empty where it
    /// would be.
    pub fn new(
        device: &wgpu::Device,
        pairs: &wgpu::Buffer,
        n: u32,
        key_bound: u32,
        table: Option<&wgpu::Buffer>,
    ) -> CountingSort {
        assert!(key_bound <= MAX_KEYS, "a counting sort of keys < {key_bound}: at most {MAX_KEYS} keys");
        let keys = key_bound.max(1);
        let block = block_len(keys);
        let blocks = keys.div_ceil(block);
        let module = module_with_common(device, "counting.wgsl", include_str!("../../shaders/counting.wgsl"));
        let input = storage(device, "counting input", 8 * u64::from(n));
        // Zero at creation (wgpu zero-fills), and reset by each sort's `run_starts`.
        let count = storage(device, "counting counts", 4 * u64::from(keys));
        let cursor = storage(device, "counting cursors", 4 * u64::from(keys));
        let block_sum = storage(device, "counting block sums", 4 * u64::from(blocks));
        let scattered = storage(device, "counting scattered", 8 * u64::from(n));
        let own_table = table.is_none().then(|| storage(device, "counting runs", 8 * u64::from(keys)));
        let table = table.or(own_table.as_ref()).expect("a table");
        let sizes = uniform_init(device, "counting sizes", bytemuck::cast_slice(&[n, keys, blocks, block]));
        let buffer = |b: u32| match b {
            1 => &input,
            2 => pairs,
            3 => &count,
            4 => &cursor,
            5 => &block_sum,
            6 => &sizes,
            7 => table,
            _ => &scattered,
        };
        let pipelines: Vec<wgpu::ComputePipeline> =
            PASSES.iter().map(|(entry, _)| compute_pipeline(device, &module, entry)).collect();
        let binds = pipelines
            .iter()
            .zip(PASSES)
            .map(|(pipeline, (entry, bindings))| {
                let entries: Vec<(u32, &wgpu::Buffer)> = bindings.iter().map(|&b| (b, buffer(b))).collect();
                bind_group(device, pipeline, entry, &entries)
            })
            .collect();
        let (items, block_items) = (workgroups(n), workgroups(blocks));
        CountingSort {
            pipelines,
            binds,
            groups: [items, block_items, 1, block_items, items, items],
            input,
            _buffers: [count, cursor, block_sum, scattered, sizes],
            _own_table: own_table,
        }
    }

    /// Where the unsorted pairs must be written.
    pub fn input(&self) -> &wgpu::Buffer {
        &self.input
    }

    pub fn encode(&self, pass: &mut wgpu::ComputePass<'_>) {
        for ((pipeline, bind), groups) in self.pipelines.iter().zip(&self.binds).zip(self.groups) {
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, bind, &[]);
            pass.dispatch_workgroups(groups, 1, 1);
        }
    }

    /// Dispatches per sort (for reports).
    pub fn dispatches(&self) -> usize {
        PASSES.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blocks_stay_within_the_scan_and_the_loop_limit() {
        assert_eq!(block_len(1), 64);
        assert_eq!(block_len(64 * MAX_BLOCKS), 64);
        assert_eq!(block_len(64 * MAX_BLOCKS + 1), 128);
        assert_eq!(block_len(MAX_KEYS), 1024);
        for keys in [1, 1000, 1 << 21, (1 << 23) + 1, MAX_KEYS] {
            let block = block_len(keys);
            assert!(keys.div_ceil(block) <= MAX_BLOCKS, "{keys} keys");
            assert!(block <= 1024);
        }
    }
}
