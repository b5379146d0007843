//! GPU time of a compute pass from timestamp queries, where the adapter has
//! TIMESTAMP_QUERY: written at the pass's start and end, resolved and copied into a
//! staging buffer (one of two, by frame parity, so a frame's time can be read while the
//! next frame runs) in the same submission, read with the frame's other readbacks.

use crate::gpu::Gpu;

pub struct PassTimer {
    queries: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    staging: [wgpu::Buffer; 2],
    period_ns: f64,
}

impl PassTimer {
    /// `None` when the device was opened without TIMESTAMP_QUERY.
    pub fn new(gpu: &Gpu) -> Option<PassTimer> {
        if !gpu.device.features().contains(wgpu::Features::TIMESTAMP_QUERY) {
            return None;
        }
        let queries = gpu.device.create_query_set(&wgpu::QuerySetDescriptor {
            label: Some("pass timer"),
            ty: wgpu::QueryType::Timestamp,
            count: 2,
        });
        let resolve = gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("timestamps"),
            size: 16,
            usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let staging = [0, 1].map(|_| {
            gpu.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("timestamps staging"),
                size: 16,
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        });
        Some(PassTimer { queries, resolve, staging, period_ns: gpu.queue.get_timestamp_period() as f64 })
    }

    /// The timestamp writes for the pass to be timed.
    pub fn writes(&self) -> wgpu::ComputePassTimestampWrites<'_> {
        wgpu::ComputePassTimestampWrites {
            query_set: &self.queries,
            beginning_of_pass_write_index: Some(0),
            end_of_pass_write_index: Some(1),
        }
    }

    /// After the timed pass: resolve and copy to staging buffer `slot` (0 or 1).
    pub fn resolve(&self, encoder: &mut wgpu::CommandEncoder, slot: usize) {
        encoder.resolve_query_set(&self.queries, 0..2, &self.resolve, 0);
        encoder.copy_buffer_to_buffer(&self.resolve, 0, &self.staging[slot], 0, 16);
    }

    /// Milliseconds of the timed pass resolved into `slot`, once `submission` (which
    /// did; `None`: the latest) has completed. A failed map (lost device) is an error.
    pub fn try_read_ms(
        &self,
        gpu: &Gpu,
        slot: usize,
        submission: Option<wgpu::SubmissionIndex>,
    ) -> anyhow::Result<f64> {
        let bytes = crate::gpu::util::try_map_and_read_after(&gpu.device, &self.staging[slot], submission)?;
        let t: &[u64] = bytemuck::cast_slice(&bytes);
        Ok(t[1].saturating_sub(t[0]) as f64 * self.period_ns * 1e-6)
    }
}
