//! `ColorField`: the compute passes (`shaders/color_field.wgsl`) that turn a frame's
//! particle state into the scalar the discs are coloured by — speed, pressure, summation
//! density or SPH vorticity — its range (fixed, or each frame's min/max) and each disc's
//! colour through the colour map, on the GPU in the frame's own submission; the renderer
//! reads the colours (`bind_field`). The
//! range is copied out for the host (overlay, run.json) into one of two staging buffers
//! by frame parity, so frame k's range can still be read after frame k + 1 was
//! submitted; the density of the drawn positions stays available (VTK output).

use bytemuck::{Pod, Zeroable};
use wgpu::util::DeviceExt;

use crate::gpu::shader::{self, module_with_common};
use crate::gpu::util::{bind_group, compute_pipeline, storage, try_map_and_read_after};
use crate::gpu::Gpu;
use crate::render::color::{ColorBy, ColorChoice, ColorRange};
use crate::render::colormap;
use crate::sim::{workgroups, Simulation};

const SHADER: &str = include_str!("../../shaders/color_field.wgsl");

/// The uniform block `FieldParams` of color_field.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct FieldParams {
    mode: u32,
    auto_range: u32,
    lo: f32,
    hi: f32,
}

/// The colour scalar of every particle of a `Simulation`, and its range.
pub struct ColorField {
    choice: ColorChoice,
    with_density: bool,
    n: u32,
    density: wgpu::ComputePipeline,
    scalar: wgpu::ComputePipeline,
    reduce: wgpu::ComputePipeline,
    rgba: wgpu::ComputePipeline,
    /// Per particle set.
    bind_density: [wgpu::BindGroup; 2],
    bind_scalar: [wgpu::BindGroup; 2],
    bind_reduce: wgpu::BindGroup,
    bind_rgba: wgpu::BindGroup,
    /// ρ_i = Σ_j m W_ij of the drawn positions, per slot (when computed).
    pub rho: wgpu::Buffer,
    /// The colour scalar per slot.
    pub field: wgpu::Buffer,
    /// [lo, hi], mapped onto the colour map.
    pub range: wgpu::Buffer,
    /// Linear RGBA per slot: what the renderer draws each disc in.
    pub colors: wgpu::Buffer,
    /// By frame parity.
    staging: [wgpu::Buffer; 2],
}

impl ColorField {
    /// Pipelines and buffers for `sim`'s particles. `with_density`: compute the
    /// summation density even when the colour does not need it (for the VTK files).
    pub fn new(gpu: &Gpu, sim: &Simulation, choice: ColorChoice, with_density: bool) -> ColorField {
        let device = &gpu.device;
        let n = sim.count();
        let module = module_with_common(device, "color_field.wgsl", &format!("{}\n{SHADER}", shader::COLORMAP));
        let density = compute_pipeline(device, &module, "color_density");
        let scalar = compute_pipeline(device, &module, "color_scalar");
        let reduce = compute_pipeline(device, &module, "reduce_range");
        let rgba = compute_pipeline(device, &module, "color_rgba");
        let rho = storage(device, "color rho", 4 * n as u64);
        let field = storage(device, "color field", 4 * n as u64);
        let range = storage(device, "color range", 8);
        let colors = storage(device, "disc colours", 16 * n as u64);
        let staging = [0, 1].map(|_| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("color range staging"),
                size: 8,
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        });
        let (auto_range, lo, hi) = match choice.range {
            ColorRange::Auto => (1, 0.0, 0.0),
            ColorRange::Fixed(lo, hi) => (0, lo, hi),
        };
        let fp = FieldParams { mode: choice.by.code(), auto_range, lo, hi };
        let fp = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("color field params"),
            contents: bytemuck::bytes_of(&fp),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let params = sim.params_buffer();
        let cells = &sim.search.cell_range;
        let bind_density = [0, 1].map(|k| {
            let (pos, _) = sim.set_buffers(k);
            bind_group(device, &density, "color density", &[(0, params), (1, pos), (3, cells), (5, &rho)])
        });
        let bind_scalar = [0, 1].map(|k| {
            let (pos, vel) = sim.set_buffers(k);
            let pressure = sim.pressure_buffer(k);
            bind_group(
                device,
                &scalar,
                "color scalar",
                &[(0, params), (1, pos), (2, vel), (3, cells), (4, pressure), (5, &rho), (6, &field), (8, &fp)],
            )
        });
        let bind_reduce =
            bind_group(device, &reduce, "color range", &[(0, params), (6, &field), (7, &range), (8, &fp)]);
        let table = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("colour map"),
            contents: &colormap::uniform_bytes(choice.map),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let bind_rgba = bind_group(
            device,
            &rgba,
            "disc colours",
            &[(0, params), (6, &field), (7, &range), (9, &table), (10, &colors)],
        );
        let with_density = with_density || matches!(choice.by, ColorBy::Density | ColorBy::Vorticity);
        ColorField {
            choice,
            with_density,
            n,
            density,
            scalar,
            reduce,
            rgba,
            bind_density,
            bind_scalar,
            bind_reduce,
            bind_rgba,
            rho,
            field,
            range,
            colors,
            staging,
        }
    }

    /// Before frame 0: density and vorticity need the neighbour table, which exists only
    /// after a search, so one search-only pass sorts the initial particles into cell order
    /// (no physics: the first substep's search then finds them in the order it would
    /// have produced, so the run's numbers do not change; only frame 0's draw order does).
    pub fn prepare(&self, gpu: &Gpu, sim: &mut Simulation) {
        if self.with_density {
            sim.encode_search_only(gpu);
        }
    }

    pub fn choice(&self) -> ColorChoice {
        self.choice
    }

    /// Records the passes over particle set `set` (the simulation's current one) and the
    /// copy of the range for `read_range(frame)`.
    pub fn encode(&self, encoder: &mut wgpu::CommandEncoder, set: usize, frame: u32) {
        {
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("color field"),
                timestamp_writes: None,
            });
            if self.with_density {
                pass.set_pipeline(&self.density);
                pass.set_bind_group(0, &self.bind_density[set], &[]);
                pass.dispatch_workgroups(workgroups(self.n), 1, 1);
            }
            pass.set_pipeline(&self.scalar);
            pass.set_bind_group(0, &self.bind_scalar[set], &[]);
            pass.dispatch_workgroups(workgroups(self.n), 1, 1);
            pass.set_pipeline(&self.reduce);
            pass.set_bind_group(0, &self.bind_reduce, &[]);
            pass.dispatch_workgroups(1, 1, 1);
            pass.set_pipeline(&self.rgba);
            pass.set_bind_group(0, &self.bind_rgba, &[]);
            pass.dispatch_workgroups(workgroups(self.n), 1, 1);
        }
        encoder.copy_buffer_to_buffer(&self.range, 0, &self.staging[frame as usize % 2], 0, 8);
    }

    /// The range of frame `frame`, once `submission` (the frame's own; `None`: the latest)
    /// has completed: [lo, hi] as drawn. Valid until frame `frame + 2` is submitted.
    pub fn read_range(
        &self,
        gpu: &Gpu,
        frame: u32,
        submission: Option<wgpu::SubmissionIndex>,
    ) -> anyhow::Result<[f32; 2]> {
        let bytes = try_map_and_read_after(&gpu.device, &self.staging[frame as usize % 2], submission)?;
        let v: &[f32] = bytemuck::cast_slice(&bytes[..8]);
        Ok([v[0], v[1]])
    }
}
