//! The sorts of the neighbour search's (key, index) pairs, chosen by `SortMethod`:
//! the bitonic sort of paper §7.3 (here), the LSD radix sort (src/sim/radix.rs) and the
//! counting sort (src/sim/counting.rs), behind one `PairSort`; all give the (key, index)
//! order, so runs are deterministic and the same whichever sorts.
//!
//! Bitonic sort (Algorithm 2, Batcher 1968), for any N padded to a power of two with
//! (u32::MAX, u32::MAX) pairs that sort last: one pass sorts 512-pair blocks in workgroup
//! memory, then each merge stage k runs its long strides (j ≥ 512) as global passes and its
//! short strides as one block pass. Every stage's (k, j) lives at its own 256-byte offset
//! of one uniform buffer, so the whole sort is recorded once per substep with bind groups
//! made at start-up.

use crate::gpu::shader::module_with_common;
use crate::gpu::util::{compute_pipeline, read_buffer, storage_init, uniform_init};
use crate::gpu::Gpu;
use crate::sim::counting::CountingSort;
use crate::sim::params::{padded_len, SimParams};
use crate::sim::radix::RadixSort;
use crate::sim::workgroups;

/// Which sort orders the (key, index) pairs (`--sort`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SortMethod {
    /// Bitonic sort (paper §7.3), n padded to a power of two.
    Bitonic,
    /// LSD radix sort, 6-bit digits (4 on GL), stable: ⌈key bits / 6⌉ passes over exactly n pairs.
    Radix,
    /// Counting sort by key (keys < a bound of the order of n), each pair then placed by
    /// its index among its key's run (src/sim/counting.rs).
    Counting,
}

impl SortMethod {
    /// The default of `--sort`: the fastest of the three in `iisph bench --neighbors`
    /// (docs/performance.md).
    pub const DEFAULT: SortMethod = SortMethod::Counting;
    pub const ALL: [SortMethod; 3] = [SortMethod::Bitonic, SortMethod::Radix, SortMethod::Counting];

    pub fn name(self) -> &'static str {
        match self {
            SortMethod::Bitonic => "bitonic",
            SortMethod::Radix => "radix",
            SortMethod::Counting => "counting",
        }
    }

    /// Pairs the caller's buffer must hold for a sort of n pairs.
    pub fn buffer_len(self, n: u32) -> u32 {
        match self {
            SortMethod::Bitonic => padded_len(n),
            SortMethod::Radix | SortMethod::Counting => n.max(1),
        }
    }
}

/// One of the sorts, recorded into the neighbour search's compute pass.
pub enum PairSort {
    Bitonic(BitonicSort),
    Radix(RadixSort),
    Counting(CountingSort),
}

impl PairSort {
    /// A sort of the first `p.n` pairs of `pairs` (at least `method.buffer_len(p.n)` long,
    /// initialised to `u32::MAX` bytes so the bitonic padding is in place), keys < `key_bound`.
    /// `table`: the neighbour search's [start, end) per key, which the counting sort fills
    /// as it sorts (`writes_table`); the other sorts leave it to the search.
    pub fn new(
        device: &wgpu::Device,
        method: SortMethod,
        params: &wgpu::Buffer,
        pairs: &wgpu::Buffer,
        p: &SimParams,
        key_bound: u32,
        table: Option<&wgpu::Buffer>,
    ) -> PairSort {
        match method {
            SortMethod::Bitonic => PairSort::Bitonic(BitonicSort::new(device, params, pairs, p.n_padded)),
            SortMethod::Radix => PairSort::Radix(RadixSort::new(device, params, pairs, p.n, key_bound)),
            SortMethod::Counting => PairSort::Counting(CountingSort::new(device, pairs, p.n, key_bound, table)),
        }
    }

    /// Whether each sort also writes the `table` it was given (every key's [start, end)).
    pub fn writes_table(&self) -> bool {
        matches!(self, PairSort::Counting(_))
    }

    /// Where the unsorted pairs (the first n) must be written; the sorted ones end in `pairs`.
    pub fn input<'a>(&'a self, pairs: &'a wgpu::Buffer) -> &'a wgpu::Buffer {
        match self {
            PairSort::Bitonic(_) => pairs,
            PairSort::Radix(r) => r.input(pairs),
            PairSort::Counting(c) => c.input(),
        }
    }

    pub fn encode(&self, pass: &mut wgpu::ComputePass<'_>) {
        match self {
            PairSort::Bitonic(s) => s.encode(pass),
            PairSort::Radix(s) => s.encode(pass),
            PairSort::Counting(s) => s.encode(pass),
        }
    }

    /// Dispatches per sort (for reports).
    pub fn dispatches(&self) -> usize {
        match self {
            PairSort::Bitonic(s) => s.dispatches(),
            PairSort::Radix(s) => s.dispatches(),
            PairSort::Counting(s) => s.dispatches(),
        }
    }
}

/// Sorts `pairs` (keys < `key_bound`; for the bitonic sort keys < u32::MAX) on the GPU with
/// `method` and reads them back (tests, tools). The radix sort is stable: it orders by
/// (key, index) when the indices increase with the position, as the search writes them.
pub fn sort_pairs(gpu: &Gpu, method: SortMethod, pairs: &[[u32; 2]], key_bound: u32) -> Vec<[u32; 2]> {
    let device = &gpu.device;
    let n = pairs.len() as u32;
    assert!(n >= 1);
    let p = SimParams { n, n_padded: padded_len(n), ..bytemuck::Zeroable::zeroed() };
    let params = uniform_init(device, "sort params", bytemuck::bytes_of(&p));
    let len = method.buffer_len(n) as usize;
    let buffer = storage_init(device, "pairs", &vec![0xff; 8 * len]);
    let sort = PairSort::new(device, method, &params, &buffer, &p, key_bound, None);
    gpu.queue.write_buffer(sort.input(&buffer), 0, bytemuck::cast_slice(pairs));
    let mut encoder = device.create_command_encoder(&Default::default());
    {
        let mut pass = encoder.begin_compute_pass(&Default::default());
        sort.encode(&mut pass);
    }
    gpu.queue.submit([encoder.finish()]);
    let out: Vec<[u32; 2]> = bytemuck::cast_slice(&read_buffer(device, &gpu.queue, &buffer)).to_vec();
    out[..n as usize].to_vec()
}

/// Pairs per workgroup block (`BLOCK` in sort.wgsl).
pub const BLOCK: u32 = 512;
const STAGE_STRIDE: u64 = 256;

#[derive(Clone, Copy, Debug, PartialEq)]
enum Step {
    Block,
    Global { k: u32, j: u32 },
    MergeBlock { k: u32 },
}

/// The dispatch schedule of a bitonic sort of `len` (a power of two ≥ BLOCK) pairs.
fn schedule(len: u32) -> Vec<Step> {
    let mut steps = vec![Step::Block];
    let mut k = BLOCK * 2;
    while k <= len {
        let mut j = k / 2;
        while j >= BLOCK {
            steps.push(Step::Global { k, j });
            j /= 2;
        }
        steps.push(Step::MergeBlock { k });
        k *= 2;
    }
    steps
}

pub struct BitonicSort {
    len: u32,
    block: wgpu::ComputePipeline,
    global: wgpu::ComputePipeline,
    merge_block: wgpu::ComputePipeline,
    block_bind: wgpu::BindGroup,
    /// One bind group per step after the first, in schedule order.
    stage_binds: Vec<(Step, wgpu::BindGroup)>,
    _stages: wgpu::Buffer,
}

impl BitonicSort {
    /// A sort of `pairs` (len = params.n_padded pairs of `vec2<u32>`).
    pub fn new(device: &wgpu::Device, params: &wgpu::Buffer, pairs: &wgpu::Buffer, len: u32) -> BitonicSort {
        assert!(len.is_power_of_two() && len >= BLOCK);
        let module = module_with_common(device, "sort.wgsl", include_str!("../../shaders/sort.wgsl"));
        let block = compute_pipeline(device, &module, "sort_block");
        let global = compute_pipeline(device, &module, "merge_global");
        let merge_block = compute_pipeline(device, &module, "merge_block");
        let steps = schedule(len);
        let mut data = vec![0u8; (STAGE_STRIDE as usize) * steps.len()];
        for (i, step) in steps.iter().enumerate() {
            let (k, j) = match *step {
                Step::Block => (0, 0),
                Step::Global { k, j } => (k, j),
                Step::MergeBlock { k } => (k, 0),
            };
            let at = i * STAGE_STRIDE as usize;
            data[at..at + 8].copy_from_slice(bytemuck::cast_slice(&[k, j]));
        }
        let stages = uniform_init(device, "sort stages", &data);
        let block_bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("sort_block"),
            layout: &block.get_bind_group_layout(0),
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: params.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 1, resource: pairs.as_entire_binding() },
            ],
        });
        let stage_binds = steps
            .iter()
            .enumerate()
            .skip(1)
            .map(|(i, step)| {
                let pipeline = if matches!(step, Step::Global { .. }) { &global } else { &merge_block };
                let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("sort stage"),
                    layout: &pipeline.get_bind_group_layout(0),
                    entries: &[
                        wgpu::BindGroupEntry { binding: 0, resource: params.as_entire_binding() },
                        wgpu::BindGroupEntry { binding: 1, resource: pairs.as_entire_binding() },
                        wgpu::BindGroupEntry {
                            binding: 2,
                            resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                                buffer: &stages,
                                offset: i as u64 * STAGE_STRIDE,
                                size: wgpu::BufferSize::new(16),
                            }),
                        },
                    ],
                });
                (*step, bind)
            })
            .collect();
        BitonicSort { len, block, global, merge_block, block_bind, stage_binds, _stages: stages }
    }

    /// Records the whole sort into a compute pass.
    pub fn encode(&self, pass: &mut wgpu::ComputePass<'_>) {
        let blocks = self.len / BLOCK;
        pass.set_pipeline(&self.block);
        pass.set_bind_group(0, &self.block_bind, &[]);
        pass.dispatch_workgroups(blocks, 1, 1);
        for (step, bind) in &self.stage_binds {
            match step {
                Step::Global { .. } => {
                    pass.set_pipeline(&self.global);
                    pass.set_bind_group(0, bind, &[]);
                    pass.dispatch_workgroups(workgroups(self.len / 2), 1, 1);
                }
                _ => {
                    pass.set_pipeline(&self.merge_block);
                    pass.set_bind_group(0, bind, &[]);
                    pass.dispatch_workgroups(blocks, 1, 1);
                }
            }
        }
    }

    /// Dispatches per sort (for reports).
    pub fn dispatches(&self) -> usize {
        1 + self.stage_binds.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn schedule_covers_every_stage_once() {
        assert_eq!(schedule(512), vec![Step::Block]);
        let s = schedule(2048);
        assert_eq!(
            s,
            vec![
                Step::Block,
                Step::Global { k: 1024, j: 512 },
                Step::MergeBlock { k: 1024 },
                Step::Global { k: 2048, j: 1024 },
                Step::Global { k: 2048, j: 512 },
                Step::MergeBlock { k: 2048 },
            ]
        );
    }
}
