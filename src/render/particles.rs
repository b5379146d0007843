//! The particle pipeline: reads the simulation's `pos`/`vel` storage buffers directly in
//! the vertex shader (`shaders/render.wgsl`), draws one triangle per particle as a
//! hard-edged disc over a dark background, as palette indices (src/render/palette.rs): of
//! the speed on a fixed scale (`bind`; the palette of viridis) or per-particle indices held
//! in a GPU buffer (`bind_field`, fed by `field::ColorField`: any quantity, viridis or
//! turbo).
//! No blending and no multisampling, so identical input gives identical pixels.

use bytemuck::{Pod, Zeroable};
use wgpu::util::DeviceExt;

use crate::gpu::{shader, Gpu};
use crate::render::color::Colormap;
use crate::render::palette::{self, Palette};
use crate::render::target::{self, RenderTarget};

/// The background in sRGB (palette index 0: ≈ 13, 13, 18).
pub const BACKGROUND_SRGB: [f64; 3] = [0.05, 0.05, 0.07];

/// Smallest disc diameter drawn, in pixels: a disc at least this wide covers at least one
/// pixel centre wherever it lies, so no particle vanishes between frames.
pub const MIN_DIAMETER_PX: f32 = std::f32::consts::SQRT_2;

/// Vertices drawn per particle: one triangle around each disc (`shaders/render.wgsl`).
const VERTICES_PER_DISC: u32 = 3;

const SHADER: &str = include_str!("../../shaders/render.wgsl");

/// What a frame looks like.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderSettings {
    /// Width and height of the square frame in pixels (1 ..= `max_texture_dimension_2d`).
    pub size: u32,
    /// Side L of the periodic box [0, L]² in world units.
    pub box_size: f32,
    /// Disc diameter in world units (drawn at least `MIN_DIAMETER_PX` pixels wide).
    pub disc_diameter: f32,
    /// Speeds drawn as viridis(0) and viridis(1); speeds outside are clamped.
    pub speed_range: [f32; 2],
}

impl Default for RenderSettings {
    /// 1024² px, L = 2π, discs of L/256, speeds [0, 1].
    fn default() -> Self {
        let box_size = std::f32::consts::TAU;
        RenderSettings { size: 1024, box_size, disc_diameter: box_size / 256.0, speed_range: [0.0, 1.0] }
    }
}

/// The uniform block `Params` of `render.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct Params {
    ndc_scale: f32,
    radius: f32,
    speed_lo: f32,
    speed_hi: f32,
    mode: u32,
    ndc_offset: f32,
    _pad: [u32; 2],
}

/// Where discs land: their radius in world units, and world → NDC of a target texture
/// whose frame (the box) lies `margin` pixels in from each side.
#[derive(Clone, Copy, Debug, PartialEq)]
struct FrameMapping {
    radius: f32,
    margin: u32,
    /// ndc = world · ndc_scale + ndc_offset (both axes; y up).
    ndc_scale: f32,
    ndc_offset: f32,
}

impl FrameMapping {
    /// The margin is what keeps every vertex inside the clip volume: a disc's triangle
    /// reaches 2 radii from its centre, which lies in the box, so 2 radii in pixels and one
    /// for rounding; less where a texture of `max_side` leaves no room (then the discs at
    /// the edges are clipped: the same pixels, drawn more slowly on lavapipe).
    fn new(settings: &RenderSettings, max_side: u32) -> Self {
        let px_per_unit = settings.size as f32 / settings.box_size;
        let radius = 0.5 * settings.disc_diameter.max(MIN_DIAMETER_PX / px_per_unit);
        let reach = (2.0 * radius * px_per_unit).ceil() as u32 + 1;
        let margin = reach.min(max_side.saturating_sub(settings.size) / 2);
        let (frame, side) = (settings.size as f32, (settings.size + 2 * margin) as f32);
        // Window x = (ndc + 1) · side / 2 = world · px_per_unit + margin.
        FrameMapping { radius, margin, ndc_scale: 2.0 * px_per_unit / side, ndc_offset: (side - frame) / side - 1.0 }
    }

    #[cfg(test)]
    fn ndc(&self, world: f32) -> f32 {
        world * self.ndc_scale + self.ndc_offset
    }
}

/// Draws particle buffers into its own off-screen target and reads the frame back.
pub struct ParticleRenderer {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    params: Params,
    uniform: wgpu::Buffer,
    /// Bound as `colors` where the speed is drawn (the shader does not read it).
    unused: wgpu::Buffer,
    target: RenderTarget,
    clear: wgpu::Color,
}

impl ParticleRenderer {
    /// Builds the pipeline, the uniform buffer, the target texture and the staging buffer.
    /// Panics if `settings.size` is 0 or above the device's `max_texture_dimension_2d` (or
    /// its readback buffer above `max_buffer_size`), or if `box_size` is not positive.
    pub fn new(gpu: &Gpu, settings: RenderSettings) -> Self {
        assert!(settings.box_size > 0.0, "render box size must be positive, got {}", settings.box_size);
        let device = &gpu.device;
        let m = FrameMapping::new(&settings, gpu.limits.max_texture_dimension_2d);
        let target = RenderTarget::new(device, &gpu.limits, settings.size, m.margin);
        let params = Params {
            ndc_scale: m.ndc_scale,
            radius: m.radius,
            speed_lo: settings.speed_range[0],
            speed_hi: settings.speed_range[1],
            mode: 0,
            ndc_offset: m.ndc_offset,
            _pad: [0; 2],
        };
        let params_buffer = uniform_buffer(device, bytemuck::bytes_of(&params));
        let unused = crate::gpu::util::storage(device, "render unused", 16);

        let uniform = |binding, bytes: usize| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::VERTEX,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: false,
                min_binding_size: wgpu::BufferSize::new(bytes as u64),
            },
            count: None,
        };
        let storage = |binding| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::VERTEX,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Storage { read_only: true },
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        };
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("render particles"),
            entries: &[uniform(0, std::mem::size_of::<Params>()), storage(1), storage(2), storage(3)],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("render particles"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let module = shader::module(device, "render.wgsl", &format!("{}\n{SHADER}", shader::PALETTE));
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("render particles"),
            layout: Some(&pipeline_layout),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[],
            },
            primitive: wgpu::PrimitiveState {
                topology: wgpu::PrimitiveTopology::TriangleList,
                cull_mode: None,
                ..Default::default()
            },
            depth_stencil: None,
            multisample: wgpu::MultisampleState::default(),
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format: target::FORMAT,
                    blend: None,
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        });

        // The target holds palette indices k as k / 255.
        let clear = wgpu::Color { r: f64::from(palette::BACKGROUND) / 255.0, g: 0.0, b: 0.0, a: 1.0 };
        ParticleRenderer { pipeline, layout, params, uniform: params_buffer, unused, target, clear }
    }

    /// The palette of the frames `bind` draws (speed through viridis).
    pub fn speed_palette() -> Palette {
        Palette::new(Colormap::Viridis)
    }

    /// A bind group for one (pos, vel) buffer pair (`array<vec2<f32>>` each, at least as
    /// long as the `count` later drawn); create it once per pair.
    pub fn bind(&self, gpu: &Gpu, pos: &wgpu::Buffer, vel: &wgpu::Buffer) -> wgpu::BindGroup {
        self.bind_all(gpu, &self.uniform, [pos, vel, &self.unused])
    }

    /// A bind group that draws particle i in `colors[i]` (`array<u32>`, palette indices
    /// written on the GPU by `field::ColorField`); `settings.speed_range` is not used.
    pub fn bind_field(
        &self,
        gpu: &Gpu,
        pos: &wgpu::Buffer,
        vel: &wgpu::Buffer,
        colors: &wgpu::Buffer,
    ) -> wgpu::BindGroup {
        let params = Params { mode: 1, ..self.params };
        let uniform = uniform_buffer(&gpu.device, bytemuck::bytes_of(&params));
        self.bind_all(gpu, &uniform, [pos, vel, colors])
    }

    fn bind_all(&self, gpu: &Gpu, uniform: &wgpu::Buffer, storage: [&wgpu::Buffer; 3]) -> wgpu::BindGroup {
        let mut entries = vec![wgpu::BindGroupEntry { binding: 0, resource: uniform.as_entire_binding() }];
        for (k, b) in storage.into_iter().enumerate() {
            entries.push(wgpu::BindGroupEntry { binding: k as u32 + 1, resource: b.as_entire_binding() });
        }
        gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("render particles"),
            layout: &self.layout,
            entries: &entries,
        })
    }

    /// Records the render pass (clear, then `count` discs) and the copy of the texture
    /// into staging slot 0 (what `read_frame` reads).
    pub fn encode(&self, encoder: &mut wgpu::CommandEncoder, bind: &wgpu::BindGroup, count: u32) {
        self.encode_to(encoder, bind, count, 0);
    }

    /// `encode` into staging slot `slot` (0 or 1; read with `try_read_slot`): frame k+1
    /// can be drawn and copied while frame k's slot is still being read.
    pub fn encode_to(&self, encoder: &mut wgpu::CommandEncoder, bind: &wgpu::BindGroup, count: u32, slot: usize) {
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("render particles"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: self.target.view(),
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations { load: wgpu::LoadOp::Clear(self.clear), store: wgpu::StoreOp::Store },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            if count > 0 {
                pass.set_pipeline(&self.pipeline);
                pass.set_bind_group(0, bind, &[]);
                pass.draw(0..VERTICES_PER_DISC * count, 0..1);
            }
        }
        self.target.encode_copy_to(encoder, slot);
    }

    /// After the encoder was submitted: waits, maps the staging buffer, strips the row
    /// padding and returns the tightly packed palette indices (`size * size` bytes, top row
    /// first; `palette::Palette::to_rgba` gives the colours).
    pub fn read_frame(&self, gpu: &Gpu) -> Vec<u8> {
        self.target.read(&gpu.device)
    }

    /// `read_frame` that reports a lost device (a failed map) as an error.
    pub fn try_read_frame(&self, gpu: &Gpu) -> anyhow::Result<Vec<u8>> {
        self.target.try_read(&gpu.device)
    }

    /// The frame copied into `slot` by `submission` (waits for that submission only).
    pub fn try_read_slot(
        &self,
        gpu: &Gpu,
        slot: usize,
        submission: Option<wgpu::SubmissionIndex>,
    ) -> anyhow::Result<Vec<u8>> {
        self.target.try_read_slot(&gpu.device, slot, submission)
    }

    /// Width and height of the frame in pixels.
    pub fn size(&self) -> u32 {
        self.target.size()
    }
}

/// A uniform buffer holding `contents`.
fn uniform_buffer(device: &wgpu::Device, contents: &[u8]) -> wgpu::Buffer {
    device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("render uniform"),
        contents,
        usage: wgpu::BufferUsages::UNIFORM,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const L: f32 = std::f32::consts::TAU;

    fn settings(size: u32, disc_diameter: f32) -> RenderSettings {
        RenderSettings { size, box_size: L, disc_diameter, speed_range: [0.0, 1.0] }
    }

    /// The NDC of the three corners of a disc centred at `c` (as `vs_main` places them).
    fn corners(m: &FrameMapping, c: [f32; 2]) -> [[f32; 2]; 3] {
        let s3 = 1.7320509f32;
        [[0.0, 2.0], [-s3, -1.0], [s3, -1.0]].map(|k| [m.ndc(c[0] + k[0] * m.radius), m.ndc(c[1] + k[1] * m.radius)])
    }

    #[test]
    fn every_corner_of_a_disc_in_the_box_is_inside_the_clip_volume() {
        for (size, diameter) in [(1024, L / 77.0), (1024, L / 1000.0), (64, L / 110.0), (256, L / 39.0), (7, L / 3.0)] {
            let m = FrameMapping::new(&settings(size, diameter), 16384);
            for c in [[0.0, 0.0], [L, L], [0.0, L], [L, 0.0], [0.5 * L, L], [L * (1.0 - f32::EPSILON), 0.0]] {
                for k in corners(&m, c) {
                    assert!(k.iter().all(|v| v.abs() < 1.0), "{size}² px, diameter {diameter}, centre {c:?}: {k:?}");
                }
            }
        }
    }

    #[test]
    fn the_box_maps_onto_the_frame_inside_its_margin() {
        let m = FrameMapping::new(&settings(1024, L / 77.0), 16384);
        // Disc radius 6.65 px: corners 13.3 px out, so a margin of 15 px.
        assert_eq!(m.margin, 15);
        let side = 1024.0 + 2.0 * 15.0;
        let window = |world: f32| (m.ndc(world) + 1.0) * side / 2.0;
        assert!((window(0.0) - 15.0).abs() < 1e-3 && (window(L) - 1039.0).abs() < 1e-3);
    }

    #[test]
    fn the_margin_shrinks_to_fit_the_largest_texture() {
        assert_eq!(FrameMapping::new(&settings(16384, L / 100.0), 16384).margin, 0);
        assert_eq!(FrameMapping::new(&settings(16380, L / 100.0), 16384).margin, 2);
        let m = FrameMapping::new(&settings(16384, L / 100.0), 16384);
        assert!((m.ndc(0.0) + 1.0).abs() < 1e-6 && (m.ndc(L) - 1.0).abs() < 1e-6);
    }
}
