//! Bitonic sort of (key, index) pairs on the GPU (paper §7.3, Algorithm 2): one pass sorts
//! 512-pair blocks in workgroup memory, then each merge stage k runs its long strides
//! (j ≥ 512) as global passes and its short strides as one block pass. Every stage's
//! (k, j) lives at its own 256-byte offset of one uniform buffer, so the whole sort is
//! recorded once per substep with bind groups made at start-up.

use crate::gpu::shader::module_with_common;
use crate::gpu::util::compute_pipeline;
use crate::sim::workgroups;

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
        let stages = wgpu::util::DeviceExt::create_buffer_init(
            device,
            &wgpu::util::BufferInitDescriptor {
                label: Some("sort stages"),
                contents: &data,
                usage: wgpu::BufferUsages::UNIFORM,
            },
        );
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
