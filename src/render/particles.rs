//! The particle pipeline: reads the simulation's `pos` storage buffer directly in the
//! vertex shader (`shaders/render.wgsl`), draws one triangle per particle as a hard-edged
//! disc over a dark background, in the per-particle palette indices (src/render/palette.rs)
//! held in a GPU buffer (`bind_field`, fed by `field::ColorField`: any quantity, viridis or
//! turbo; the one way frames are coloured). Solids (`set_solids`: positions uploaded once,
//! they never move) are drawn first, in `palette::SOLID`, whatever the fluid's colours, so
//! the fluid covers them.
//! The frame is `width` × `height` pixels showing the world rectangle `view`
//! (src/render/mapping.rs).
//! No blending and no multisampling, so identical input gives identical pixels.

use bytemuck::{Pod, Zeroable};
use wgpu::util::DeviceExt;

use crate::gpu::{shader, Gpu};
use crate::render::color::Colormap;
use crate::render::mapping::{FrameMapping, ViewRect};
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
    /// Width of the frame in pixels (1 ..= `max_texture_dimension_2d`).
    pub width: u32,
    /// Height of the frame in pixels (1 ..= `max_texture_dimension_2d`).
    pub height: u32,
    /// The world rectangle the frame shows (the whole of it, centred, at one scale).
    pub view: ViewRect,
    /// Disc diameter in world units (drawn at least `MIN_DIAMETER_PX` pixels wide).
    pub disc_diameter: f32,
}

impl RenderSettings {
    /// A `size`² frame of the box [0, `box_size`]², discs of `disc_diameter`.
    pub fn square(size: u32, box_size: f32, disc_diameter: f32) -> RenderSettings {
        RenderSettings { width: size, height: size, view: ViewRect::square(box_size), disc_diameter }
    }
}

impl Default for RenderSettings {
    /// 1024² px, the box [0, 2π]², discs of 2π/256.
    fn default() -> Self {
        let box_size = std::f32::consts::TAU;
        RenderSettings::square(1024, box_size, box_size / 256.0)
    }
}

/// Mode of `Params`: discs in the palette index of `colors[i]`.
const MODE_FIELD: u32 = 0;
/// Mode of `Params`: discs in the palette index `fixed` (the solids).
const MODE_FIXED: u32 = 1;

/// The uniform block `Params` of `render.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct Params {
    ndc_scale: [f32; 2],
    ndc_offset: [f32; 2],
    radius: f32,
    mode: u32,
    fixed: u32,
    _pad: u32,
}

const _: () = assert!(std::mem::size_of::<Params>() == 32);

/// The solids' discs: their positions and the bind group that draws them.
struct SolidDiscs {
    _positions: wgpu::Buffer,
    bind: wgpu::BindGroup,
    count: u32,
}

/// Draws particle buffers into its own off-screen target and reads the frame back.
pub struct ParticleRenderer {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    params: Params,
    /// `params` in mode `MODE_FIELD`: the fluid's bind groups (`bind_field`).
    uniform: wgpu::Buffer,
    /// Bound as `colors` for the solids (the shader does not read it there).
    unused: wgpu::Buffer,
    solids: Option<SolidDiscs>,
    target: RenderTarget,
    clear: wgpu::Color,
}

impl ParticleRenderer {
    /// Builds the pipeline, the uniform buffer, the target texture and the staging buffer.
    /// Panics if `settings.width` or `height` is 0 or above the device's
    /// `max_texture_dimension_2d` (or its readback buffer above `max_buffer_size`), or if
    /// the view is not a rectangle of positive size.
    pub fn new(gpu: &Gpu, settings: RenderSettings) -> Self {
        assert!(settings.view.is_valid(), "the rendered view must have a positive size, got {:?}", settings.view);
        let device = &gpu.device;
        let m = FrameMapping::new(&settings, gpu.limits.max_texture_dimension_2d);
        let target = RenderTarget::new(device, &gpu.limits, settings.width, settings.height, m.margin);
        let params = Params {
            ndc_scale: m.ndc_scale,
            ndc_offset: m.ndc_offset,
            radius: m.radius,
            mode: MODE_FIELD,
            fixed: 0,
            _pad: 0,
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
            entries: &[uniform(0, std::mem::size_of::<Params>()), storage(1), storage(2)],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("render particles"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let module = shader::module(device, "render.wgsl", SHADER);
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
        ParticleRenderer { pipeline, layout, params, uniform: params_buffer, unused, solids: None, target, clear }
    }

    /// Draws discs at `positions` (the solids' boundary particles) in `palette::SOLID`
    /// beneath the fluid of every later frame; none when empty (the frames are then
    /// those of a renderer without solids).
    pub fn set_solids(&mut self, gpu: &Gpu, positions: &[[f32; 2]]) {
        self.solids = (!positions.is_empty()).then(|| {
            let buffer = crate::gpu::util::storage_init(&gpu.device, "render solids", bytemuck::cast_slice(positions));
            let params = Params { mode: MODE_FIXED, fixed: u32::from(palette::SOLID), ..self.params };
            let uniform = uniform_buffer(&gpu.device, bytemuck::bytes_of(&params));
            let bind = self.bind_all(gpu, &uniform, [&buffer, &self.unused]);
            SolidDiscs { _positions: buffer, bind, count: positions.len() as u32 }
        });
    }

    /// The palette of this renderer's frames with the colour map `map`: with the solids'
    /// grey where it draws solids.
    pub fn palette(&self, map: Colormap) -> Palette {
        Palette::of(map, self.solids.is_some())
    }

    /// A bind group that draws particle i of `pos` (`array<vec2<f32>>`, at least as long
    /// as the `count` later drawn) in `colors[i]` (`array<u32>`, palette indices written on
    /// the GPU by `field::ColorField`, or by a test).
    pub fn bind_field(&self, gpu: &Gpu, pos: &wgpu::Buffer, colors: &wgpu::Buffer) -> wgpu::BindGroup {
        self.bind_all(gpu, &self.uniform, [pos, colors])
    }

    fn bind_all(&self, gpu: &Gpu, uniform: &wgpu::Buffer, storage: [&wgpu::Buffer; 2]) -> wgpu::BindGroup {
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

    /// Records the render pass (clear, the solids, then `count` discs) and the copy of the
    /// texture into staging slot 0 (what `read_frame` reads).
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
            pass.set_pipeline(&self.pipeline);
            if let Some(solids) = &self.solids {
                pass.set_bind_group(0, &solids.bind, &[]);
                pass.draw(0..VERTICES_PER_DISC * solids.count, 0..1);
            }
            if count > 0 {
                pass.set_bind_group(0, bind, &[]);
                pass.draw(0..VERTICES_PER_DISC * count, 0..1);
            }
        }
        self.target.encode_copy_to(encoder, slot);
    }

    /// After the encoder was submitted: waits, maps the staging buffer, strips the row
    /// padding and returns the tightly packed palette indices (`width * height` bytes, top
    /// row first; `palette::Palette::to_rgba` gives the colours).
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
    pub fn dimensions(&self) -> (u32, u32) {
        (self.target.width(), self.target.height())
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
