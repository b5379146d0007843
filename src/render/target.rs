//! The render target: an `R8Unorm` texture holding palette indices (src/render/palette.rs;
//! index k stored as k / 255: a quarter of the bytes of RGBA8 to clear, write, copy, read
//! back and encode), with
//! a margin of pixels around the frame that is drawn into but never read (so that no disc's
//! triangle reaches outside the clip volume: lavapipe sends a draw with clipped vertices
//! down a much slower path), two staging buffers whose rows are padded to
//! `COPY_BYTES_PER_ROW_ALIGNMENT` (double-buffered, so frame k can be read back while
//! frame k+1 is drawn and copied into the other), the copy of the frame (the texture less
//! its margin) into them, and the readback that strips the padding (top row first).
//! Everything is allocated once.

/// The texture format frames are rendered in (bytes are palette indices).
pub const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R8Unorm;

const BYTES_PER_PIXEL: u32 = 1;

/// Staging buffers of a target: frame k is copied into slot k mod 2.
pub const STAGING_SLOTS: usize = 2;

/// An off-screen frame of `width` × `height` pixels inside a texture of (`width` + 2
/// `margin`) × (`height` + 2 `margin`), and its readback buffers.
pub struct RenderTarget {
    width: u32,
    height: u32,
    margin: u32,
    padded_row: u32,
    texture: wgpu::Texture,
    view: wgpu::TextureView,
    staging: [wgpu::Buffer; STAGING_SLOTS],
}

impl RenderTarget {
    /// Allocates the texture (the frame and `margin` pixels on each side) and the padded
    /// staging buffers. Panics if `width` or `height` is 0, if the texture is larger than
    /// the device's `max_texture_dimension_2d`, or if the staging buffer would exceed its
    /// `max_buffer_size`.
    pub fn new(device: &wgpu::Device, limits: &wgpu::Limits, width: u32, height: u32, margin: u32) -> Self {
        let max = limits.max_texture_dimension_2d;
        for side in [width, height] {
            assert!(
                side >= 1 && side <= max,
                "frame size {width}×{height} px is outside 1..={max} (the device's max_texture_dimension_2d)"
            );
        }
        let (tex_w, tex_h) = (width + 2 * margin, height + 2 * margin);
        assert!(
            tex_w <= max && tex_h <= max,
            "a {width}×{height} frame with a margin of {margin} px needs a {tex_w}×{tex_h} texture, above {max}"
        );
        let padded_row = padded_bytes_per_row(width);
        let staging_bytes = u64::from(padded_row) * u64::from(height);
        assert!(
            staging_bytes <= limits.max_buffer_size,
            "a {width}×{height} frame needs a {staging_bytes}-byte readback buffer, above the device's \
             max_buffer_size ({})",
            limits.max_buffer_size
        );
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("render target"),
            size: wgpu::Extent3d { width: tex_w, height: tex_h, depth_or_array_layers: 1 },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        let staging = [0, 1].map(|k| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(if k == 0 { "render readback 0" } else { "render readback 1" }),
                size: staging_bytes,
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        });
        RenderTarget { width, height, margin, padded_row, texture, view, staging }
    }

    /// Width of the frame in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height of the frame in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// The view render passes draw into.
    pub fn view(&self) -> &wgpu::TextureView {
        &self.view
    }

    /// Records the copy of the frame into staging slot 0.
    pub fn encode_copy(&self, encoder: &mut wgpu::CommandEncoder) {
        self.encode_copy_to(encoder, 0);
    }

    /// Records the copy of the frame (the texture less its margin) into staging slot `slot`
    /// (0 or 1).
    pub fn encode_copy_to(&self, encoder: &mut wgpu::CommandEncoder, slot: usize) {
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &self.texture,
                mip_level: 0,
                origin: wgpu::Origin3d { x: self.margin, y: self.margin, z: 0 },
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &self.staging[slot],
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(self.padded_row),
                    rows_per_image: Some(self.height),
                },
            },
            wgpu::Extent3d { width: self.width, height: self.height, depth_or_array_layers: 1 },
        );
    }

    /// After the copy into slot 0 was submitted: waits for it, maps the staging buffer and
    /// returns the pixels tightly packed (`width * height` palette indices, top row first). Panics
    /// if the device was lost.
    pub fn read(&self, device: &wgpu::Device) -> Vec<u8> {
        self.try_read(device).unwrap_or_else(|e| panic!("render readback: {e:#}"))
    }

    /// `read` that reports a lost device (a failed map) as an error.
    pub fn try_read(&self, device: &wgpu::Device) -> anyhow::Result<Vec<u8>> {
        self.try_read_slot(device, 0, None)
    }

    /// The pixels copied into `slot` by `submission`: waits for that submission only (not
    /// for later ones, which may still be computing the next frame), maps, strips the
    /// padding. `None` waits for the latest submission.
    pub fn try_read_slot(
        &self,
        device: &wgpu::Device,
        slot: usize,
        submission: Option<wgpu::SubmissionIndex>,
    ) -> anyhow::Result<Vec<u8>> {
        let row = (self.width * BYTES_PER_PIXEL) as usize;
        let padded_row = self.padded_row as usize;
        let rows = self.height as usize;
        // Straight from the mapped staging buffer into the frame: one copy.
        crate::gpu::util::try_map_and_with(device, &self.staging[slot], submission, |mapped| {
            let mut pixels = Vec::with_capacity(row * rows);
            for padded in mapped.chunks_exact(padded_row).take(rows) {
                pixels.extend_from_slice(&padded[..row]);
            }
            pixels
        })
    }
}

/// A row's bytes (`width`: one per pixel) rounded up to `COPY_BYTES_PER_ROW_ALIGNMENT` (256).
pub fn padded_bytes_per_row(width: u32) -> u32 {
    (width * BYTES_PER_PIXEL).next_multiple_of(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT)
}
