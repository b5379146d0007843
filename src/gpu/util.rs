//! Small wgpu helpers: storage buffers, compute pipelines with derived layouts, bind
//! groups from (binding, buffer) lists, and a blocking buffer readback.

use wgpu::util::DeviceExt;

/// A storage buffer of `bytes` bytes (at least 16), usable as copy source and destination.
pub fn storage(device: &wgpu::Device, label: &str, bytes: u64) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: bytes.max(16),
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

/// A storage buffer initialised with `data`.
pub fn storage_init(device: &wgpu::Device, label: &str, data: &[u8]) -> wgpu::Buffer {
    device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some(label),
        contents: data,
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST,
    })
}

/// A uniform buffer initialised with `data`.
pub fn uniform_init(device: &wgpu::Device, label: &str, data: &[u8]) -> wgpu::Buffer {
    device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some(label),
        contents: data,
        usage: wgpu::BufferUsages::UNIFORM,
    })
}

/// A compute pipeline whose layout is derived from the entry point's bindings.
pub fn compute_pipeline(device: &wgpu::Device, module: &wgpu::ShaderModule, entry: &str) -> wgpu::ComputePipeline {
    device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some(entry),
        layout: None,
        module,
        entry_point: Some(entry),
        compilation_options: Default::default(),
        cache: None,
    })
}

/// A bind group for group 0 of `pipeline`, binding each buffer whole.
pub fn bind_group(
    device: &wgpu::Device,
    pipeline: &wgpu::ComputePipeline,
    label: &str,
    entries: &[(u32, &wgpu::Buffer)],
) -> wgpu::BindGroup {
    let entries: Vec<(u32, Resource)> = entries.iter().map(|&(k, b)| (k, Resource::Buffer(b))).collect();
    bind_group_with(device, pipeline, label, &entries)
}

/// A bind group for group 0 of `pipeline` from (binding, resource) pairs: buffers bound
/// whole and texture views.
pub fn bind_group_with(
    device: &wgpu::Device,
    pipeline: &wgpu::ComputePipeline,
    label: &str,
    entries: &[(u32, Resource<'_>)],
) -> wgpu::BindGroup {
    let entries: Vec<wgpu::BindGroupEntry> = entries
        .iter()
        .map(|(binding, r)| wgpu::BindGroupEntry {
            binding: *binding,
            resource: match r {
                Resource::Buffer(b) => b.as_entire_binding(),
                Resource::BufferFrom(b, offset) => {
                    wgpu::BindingResource::Buffer(wgpu::BufferBinding { buffer: b, offset: *offset, size: None })
                }
                Resource::Texture(v) => wgpu::BindingResource::TextureView(v),
            },
        })
        .collect();
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some(label),
        layout: &pipeline.get_bind_group_layout(0),
        entries: &entries,
    })
}

/// What `bind_group_with` binds.
#[derive(Clone, Copy)]
pub enum Resource<'a> {
    Buffer(&'a wgpu::Buffer),
    /// The buffer from a byte offset (a multiple of the device's storage-offset alignment) on.
    BufferFrom(&'a wgpu::Buffer, u64),
    Texture(&'a wgpu::TextureView),
}

/// Copies `buffer` to a staging buffer, waits, and returns its bytes (tests, once-per-frame
/// statistics; never inside a substep).
pub fn read_buffer(device: &wgpu::Device, queue: &wgpu::Queue, buffer: &wgpu::Buffer) -> Vec<u8> {
    let size = buffer.size();
    let staging = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("readback"),
        size,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut encoder = device.create_command_encoder(&Default::default());
    encoder.copy_buffer_to_buffer(buffer, 0, &staging, 0, size);
    queue.submit([encoder.finish()]);
    map_and_read(device, &staging)
}

/// Copies several buffers to one staging buffer in one submission and returns each one's
/// bytes (one wait instead of one per buffer).
pub fn read_buffers(device: &wgpu::Device, queue: &wgpu::Queue, buffers: &[&wgpu::Buffer]) -> Vec<Vec<u8>> {
    let total: u64 = buffers.iter().map(|b| b.size()).sum();
    let staging = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("readback"),
        size: total,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut encoder = device.create_command_encoder(&Default::default());
    let mut at = 0;
    for b in buffers {
        encoder.copy_buffer_to_buffer(b, 0, &staging, at, b.size());
        at += b.size();
    }
    queue.submit([encoder.finish()]);
    let bytes = map_and_read(device, &staging);
    let mut at = 0usize;
    buffers
        .iter()
        .map(|b| {
            let part = bytes[at..at + b.size() as usize].to_vec();
            at += b.size() as usize;
            part
        })
        .collect()
}

/// Maps a MAP_READ buffer (whose copy was already submitted), returns its bytes, unmaps.
/// Panics where `try_map_and_read` fails.
pub fn map_and_read(device: &wgpu::Device, staging: &wgpu::Buffer) -> Vec<u8> {
    try_map_and_read(device, staging).unwrap_or_else(|e| panic!("{e:#}"))
}

/// `map_and_read` that reports a failed wait or map (a lost device) as an error.
pub fn try_map_and_read(device: &wgpu::Device, staging: &wgpu::Buffer) -> anyhow::Result<Vec<u8>> {
    try_map_and_read_after(device, staging, None)
}

/// `try_map_and_read` that waits only for `submission` (the last one that wrote
/// `staging`), so later submissions keep the GPU busy meanwhile; `None` waits for the
/// latest submission.
pub fn try_map_and_read_after(
    device: &wgpu::Device,
    staging: &wgpu::Buffer,
    submission: Option<wgpu::SubmissionIndex>,
) -> anyhow::Result<Vec<u8>> {
    try_map_and_with(device, staging, submission, <[u8]>::to_vec)
}

/// `try_map_and_read_after` that hands the mapped bytes to `read` instead of copying them
/// out first (e.g. to strip row padding in the one copy), then unmaps.
pub fn try_map_and_with<T>(
    device: &wgpu::Device,
    staging: &wgpu::Buffer,
    submission: Option<wgpu::SubmissionIndex>,
    read: impl FnOnce(&[u8]) -> T,
) -> anyhow::Result<T> {
    let slice = staging.slice(..);
    let (tx, rx) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    let label = || staging_label(staging);
    let polled = device.poll(wgpu::PollType::Wait { submission_index: submission, timeout: None });
    let mapped = match rx.try_recv() {
        Ok(r) => r,
        Err(_) => {
            polled.map_err(|e| anyhow::anyhow!("the GPU device stopped while reading {} back: {e}", label()))?;
            rx.recv().map_err(|_| anyhow::anyhow!("reading {} back: the map callback was dropped", label()))?
        }
    };
    mapped.map_err(|e| anyhow::anyhow!("cannot read {} back from the GPU (device lost?): {e}", label()))?;
    let value = {
        let view =
            slice.get_mapped_range().map_err(|e| anyhow::anyhow!("cannot read {} back from the GPU: {e}", label()))?;
        read(&view)
    };
    staging.unmap();
    Ok(value)
}

fn staging_label(buffer: &wgpu::Buffer) -> String {
    format!("a {}-byte buffer", buffer.size())
}
