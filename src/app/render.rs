//! `iisph render`: the Taylor–Green vortex advanced on the GPU and drawn every frame
//! (after `substeps` substeps) into a PNG under the run folder, with run.json beside it.
//! Everything is validated before the folder is touched.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};

use crate::app::AppError;
use crate::config::{SimConfig, SimInput};
use crate::gpu::{BackendChoice, Gpu, GpuOptions};
use crate::output::run::{
    check_out_dir, default_run_dir, prepare_out_dir, write_json_atomic, FrameRecord, RenderRecord, RunRecord,
};
use crate::output::FrameWriter;
use crate::render::particles::{ParticleRenderer, RenderSettings};
use crate::scene::initial::taylor_green_state;
use crate::sim::Simulation;

/// Everything `render` takes (the CLI fills it; tests may too).
#[derive(Clone, Debug)]
pub struct RenderOptions {
    pub sim: SimInput,
    pub frames: u32,
    pub size: u32,
    /// `None`: a new folder under `out/`.
    pub out: Option<PathBuf>,
    pub force: bool,
    pub gpu: GpuOptions,
    pub quiet: bool,
}

/// What a finished run reports.
#[derive(Debug)]
pub struct RenderOutcome {
    pub dir: PathBuf,
    pub record: RunRecord,
}

/// Largest particle count whose buffers fit the device's limits.
pub fn max_particles(limits: &wgpu::Limits) -> u64 {
    // The largest per-particle binding is a vec2<f32> array (8 bytes); the sort pairs
    // (8 bytes) are padded to the next power of two; dispatches use one dimension.
    let binding = limits.max_storage_buffer_binding_size.min(limits.max_buffer_size) / 8;
    let pow2 = if binding.is_power_of_two() { binding } else { binding.next_power_of_two() / 2 };
    let dispatch = limits.max_compute_workgroups_per_dimension as u64 * crate::sim::WORKGROUP as u64;
    pow2.min(dispatch)
}

pub fn run(opts: &RenderOptions) -> Result<RenderOutcome, AppError> {
    let cfg = SimConfig::new(&opts.sim).map_err(|e| AppError::Usage(e.0))?;
    if opts.frames == 0 {
        return Err(AppError::Usage("--frames must be ≥ 1".into()));
    }
    if opts.size == 0 {
        return Err(AppError::Usage("--size must be ≥ 1 pixel".into()));
    }
    let dir = opts.out.clone().unwrap_or_else(|| default_run_dir(&PathBuf::from("out"), cfg.count));
    check_out_dir(&dir, opts.force).map_err(AppError::Usage)?;
    let gpu = Gpu::new(&opts.gpu).map_err(|e| AppError::Usage(e.to_string()))?;
    let max_size = gpu.limits.max_texture_dimension_2d;
    if opts.size > max_size {
        return Err(AppError::Usage(format!(
            "--size {} exceeds this adapter's largest texture, {max_size}",
            opts.size
        )));
    }
    let max_n = max_particles(&gpu.limits);
    if cfg.count as u64 > max_n {
        return Err(AppError::Usage(format!(
            "--particles {} ({} on the lattice) exceeds what this adapter's buffers allow: at most {max_n}",
            cfg.requested_particles, cfg.count
        )));
    }
    prepare_out_dir(&dir, opts.force).map_err(|e| AppError::Usage(format!("{e:#}")))?;
    render_frames(opts, &cfg, &gpu, dir)
}

fn say(opts: &RenderOptions, line: &str) {
    if !opts.quiet {
        eprintln!("{line}");
    }
}

fn render_frames(opts: &RenderOptions, cfg: &SimConfig, gpu: &Gpu, dir: PathBuf) -> Result<RenderOutcome, AppError> {
    let started = Instant::now();
    say(opts, &format!("adapter: {}", gpu.adapter_description()));
    if let Some(note) = &gpu.note {
        say(opts, &format!("note: {note}"));
    }
    if cfg.count != cfg.requested_particles {
        say(
            opts,
            &format!(
                "particles: {} requested, {} used ({}×{} lattice)",
                cfg.requested_particles, cfg.count, cfg.n_side, cfg.n_side
            ),
        );
    }
    if let Some(note) = &cfg.dt_note {
        say(opts, &format!("note: {note}"));
    }
    let (x, v) = taylor_green_state(cfg);
    let mut sim = Simulation::new(gpu, cfg, &x, &v);
    let settings = RenderSettings {
        size: opts.size,
        box_size: cfg.box_size as f32,
        disc_diameter: cfg.dx as f32,
        speed_range: [0.0, 1.0],
    };
    let renderer = ParticleRenderer::new(gpu, settings);
    let binds = [0, 1].map(|k| {
        let (pos, vel) = sim.set_buffers(k);
        renderer.bind(gpu, pos, vel)
    });
    let mut record = RunRecord {
        program: format!("iisph {}", env!("CARGO_PKG_VERSION")),
        command: "render".into(),
        status: "running".into(),
        error: None,
        scene: "taylor_green",
        adapter: gpu.adapter_description(),
        backend: format!("{:?}", gpu.info.backend).to_lowercase(),
        parameters: cfg.clone(),
        render: RenderRecord {
            size: opts.size,
            frames: opts.frames,
            disc_diameter: cfg.dx,
            color_by: "speed",
            colormap: "viridis",
            speed_range: settings.speed_range,
        },
        summary: Default::default(),
        frames: Vec::new(),
    };
    let json = dir.join("run.json");
    write_json_atomic(&json, &record)?;
    let threads = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1).clamp(1, 4);
    let writer = FrameWriter::new(&dir, threads);
    let bar = progress_bar(opts);
    let result = (|| -> anyhow::Result<()> {
        for k in 0..opts.frames {
            let mut encoder = gpu.device.create_command_encoder(&Default::default());
            if k > 0 {
                sim.encode_frame(gpu, &mut encoder);
            }
            renderer.encode(&mut encoder, &binds[sim.current_set()], sim.count());
            gpu.queue.submit([encoder.finish()]);
            let stats = (k > 0).then(|| sim.read_frame_stats(gpu));
            let rgba = renderer.read_frame(gpu);
            writer.submit(k, opts.size, opts.size, rgba)?;
            let path = FrameWriter::frame_path(&dir, k);
            record.frames.push(FrameRecord {
                index: k,
                t: k as f64 * cfg.frame_dt,
                file: path.file_name().unwrap().to_string_lossy().into_owned(),
                substeps: stats.as_ref().map(|s| s.substeps.clone()).unwrap_or_default(),
                gpu_ms: stats.and_then(|s| s.gpu_ms),
            });
            bar.inc(1);
        }
        Ok(())
    })();
    let finished = result.and_then(|()| writer.finish().map(|_| ()).context("writing frames"));
    bar.finish_and_clear();
    record.summarize(started.elapsed().as_secs_f64());
    match finished {
        Ok(()) => {
            record.status = "complete".into();
            write_json_atomic(&json, &record)?;
            let s = &record.summary;
            say(
                opts,
                &format!(
                    "wrote {} frames of {} particles to {} in {:.1} s: {:.2} Jacobi iterations per substep, max average density error {:.3} %{}",
                    s.frames_written,
                    cfg.count,
                    dir.display(),
                    s.wall_s,
                    s.mean_iterations,
                    100.0 * s.max_avg_density_error,
                    s.gpu_ms_per_substep_median.map(|ms| format!(", {ms:.2} ms GPU per substep (median)")).unwrap_or_default()
                ),
            );
            Ok(RenderOutcome { dir, record })
        }
        Err(e) => {
            record.status = "failed".into();
            record.error = Some(format!("{e:#}"));
            let _ = write_json_atomic(&json, &record);
            Err(AppError::Runtime(e))
        }
    }
}

fn progress_bar(opts: &RenderOptions) -> ProgressBar {
    if opts.quiet {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(opts.frames as u64);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} frames  {per_sec}  ETA {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar
}

/// Parses `--backend` text (for callers that do not use clap).
pub fn backend_from_str(s: &str) -> Option<BackendChoice> {
    <BackendChoice as clap::ValueEnum>::from_str(s, true).ok()
}
