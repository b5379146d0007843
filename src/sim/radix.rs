//! LSD radix sort of (key, index) pairs on the GPU (shaders/radix.wgsl), the faster
//! deterministic alternative to the bitonic sort: 6-bit digits (4 on GL), as many passes as
//! the largest key needs (⌈bits / 6⌉), each pass a per-tile histogram, one exclusive scan
//! and a stable scatter. Stability makes it equal to a sort by (key, index) when the pairs are
//! (key, i) at position i, which is how the neighbour search writes them. It sorts exactly
//! n pairs (no padding) and ping-pongs between the caller's buffer and one of its own;
//! `input` says where the unsorted pairs must go so that the sorted ones end in `pairs`.

use crate::gpu::shader::module_with_common;
use crate::gpu::util::{compute_pipeline, storage, uniform_init};

/// Key bits per pass (`RADIX_BITS` in radix.wgsl) on `backend`: 6 (two passes instead of
/// three for up to 4096 cells); 4 on GL, whose Mesa shader compiler is several times
/// slower on the 6-bit shaders with an empty shader cache. The sorted order is the same
/// either way.
pub fn digit_bits(backend: wgpu::Backend) -> u32 {
    if backend == wgpu::Backend::Gl {
        4
    } else {
        6
    }
}

/// Pairs per tile (`TILE` in radix.wgsl).
pub const TILE: u32 = 1024;
const STAGE_STRIDE: u64 = 256;

/// Key bits needed for keys in [0, key_bound).
pub fn key_bits(key_bound: u32) -> u32 {
    32 - key_bound.saturating_sub(1).leading_zeros()
}

/// radix.wgsl with `bits`-bit digits (before common.wgsl is prepended).
pub fn source(bits: u32) -> String {
    format!("const RADIX_BITS: u32 = {bits}u;\n{}", include_str!("../../shaders/radix.wgsl"))
}

/// Passes for keys in [0, key_bound) with `bits`-bit digits.
pub fn passes(key_bound: u32, bits: u32) -> u32 {
    key_bits(key_bound).div_ceil(bits)
}

struct Pass {
    histogram: wgpu::BindGroup,
    scan: wgpu::BindGroup,
    scatter: wgpu::BindGroup,
}

pub struct RadixSort {
    tiles: u32,
    histogram: wgpu::ComputePipeline,
    scan: wgpu::ComputePipeline,
    scatter: wgpu::ComputePipeline,
    passes: Vec<Pass>,
    /// The second ping-pong buffer (n pairs).
    tmp: wgpu::Buffer,
    /// Whether the unsorted pairs go into `tmp` (an odd pass count) instead of `pairs`.
    input_is_tmp: bool,
    _hist: wgpu::Buffer,
    _stages: wgpu::Buffer,
}

impl RadixSort {
    /// A sort of the first `n` pairs of `pairs` (`n` = params.n), keys < `key_bound`.
    pub fn new(
        device: &wgpu::Device,
        params: &wgpu::Buffer,
        pairs: &wgpu::Buffer,
        n: u32,
        key_bound: u32,
    ) -> RadixSort {
        let bits = digit_bits(device.adapter_info().backend);
        let module = module_with_common(device, "radix.wgsl", &source(bits));
        let histogram = compute_pipeline(device, &module, "radix_histogram");
        let scan = compute_pipeline(device, &module, "radix_scan");
        let scatter = compute_pipeline(device, &module, "radix_scatter");
        let tiles = n.div_ceil(TILE).max(1);
        let count = passes(key_bound, bits);
        let tmp = storage(device, "radix tmp", 8 * n as u64);
        let hist = storage(device, "radix histogram", 4 * ((1 << bits) * tiles) as u64);
        let mut data = vec![0u8; STAGE_STRIDE as usize * count.max(1) as usize];
        for p in 0..count as usize {
            let at = p * STAGE_STRIDE as usize;
            data[at..at + 8].copy_from_slice(bytemuck::cast_slice(&[p as u32 * bits, tiles]));
        }
        let stages = uniform_init(device, "radix stages", &data);
        let input_is_tmp = count % 2 == 1;
        let passes = (0..count as u64)
            .map(|p| {
                // Pass p reads the input when p is even; the last pass writes `pairs`.
                let reads_input = p.is_multiple_of(2);
                let (src, dst) = if reads_input == input_is_tmp { (&tmp, pairs) } else { (pairs, &tmp) };
                let stage = wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                    buffer: &stages,
                    offset: p * STAGE_STRIDE,
                    size: wgpu::BufferSize::new(16),
                });
                let make = |pipeline: &wgpu::ComputePipeline, label: &str, entries: &[(u32, &wgpu::Buffer)]| {
                    let mut list: Vec<wgpu::BindGroupEntry> = entries
                        .iter()
                        .map(|(b, buf)| wgpu::BindGroupEntry { binding: *b, resource: buf.as_entire_binding() })
                        .collect();
                    list.push(wgpu::BindGroupEntry { binding: 4, resource: stage.clone() });
                    device.create_bind_group(&wgpu::BindGroupDescriptor {
                        label: Some(label),
                        layout: &pipeline.get_bind_group_layout(0),
                        entries: &list,
                    })
                };
                Pass {
                    histogram: make(&histogram, "radix_histogram", &[(0, params), (1, src), (3, &hist)]),
                    scan: make(&scan, "radix_scan", &[(3, &hist)]),
                    scatter: make(&scatter, "radix_scatter", &[(0, params), (1, src), (2, dst), (3, &hist)]),
                }
            })
            .collect();
        RadixSort { tiles, histogram, scan, scatter, passes, tmp, input_is_tmp, _hist: hist, _stages: stages }
    }

    /// Where the unsorted pairs must be written (`pairs` itself, or the sort's own buffer
    /// when the pass count is odd); the sorted pairs always end in `pairs`.
    pub fn input<'a>(&'a self, pairs: &'a wgpu::Buffer) -> &'a wgpu::Buffer {
        if self.input_is_tmp {
            &self.tmp
        } else {
            pairs
        }
    }

    /// Records the whole sort into a compute pass.
    pub fn encode(&self, pass: &mut wgpu::ComputePass<'_>) {
        for p in &self.passes {
            pass.set_pipeline(&self.histogram);
            pass.set_bind_group(0, &p.histogram, &[]);
            pass.dispatch_workgroups(self.tiles, 1, 1);
            pass.set_pipeline(&self.scan);
            pass.set_bind_group(0, &p.scan, &[]);
            pass.dispatch_workgroups(1, 1, 1);
            pass.set_pipeline(&self.scatter);
            pass.set_bind_group(0, &p.scatter, &[]);
            pass.dispatch_workgroups(self.tiles, 1, 1);
        }
    }

    /// Dispatches per sort (for reports).
    pub fn dispatches(&self) -> usize {
        3 * self.passes.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pass_counts() {
        assert_eq!(key_bits(1), 0);
        assert_eq!(passes(1, 4), 0);
        assert_eq!(key_bits(2), 1);
        assert_eq!(key_bits(16), 4);
        assert_eq!(passes(16, 4), 1);
        assert_eq!(key_bits(17), 5);
        assert_eq!(passes(17, 4), 2);
        assert_eq!(passes(1_000_001, 4), 5);
        assert_eq!(key_bits(u32::MAX), 32);
        assert_eq!(passes(u32::MAX, 4), 8);
        assert_eq!(passes(64, 6), 1);
        assert_eq!(passes(65, 6), 2);
        // 5929 particles (77², support 2.6 dx): a 29 × 29 grid, 10 bits; 10⁶: 384², 18 bits.
        assert_eq!(passes(29 * 29, 6), 2);
        assert_eq!(passes(29 * 29, 4), 3);
        assert_eq!(passes(384 * 384, 6), 3);
        assert_eq!(passes(u32::MAX, 6), 6);
        assert_eq!(digit_bits(wgpu::Backend::Vulkan), 6);
        assert_eq!(digit_bits(wgpu::Backend::Gl), 4);
    }
}
