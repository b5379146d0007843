//! `iisph bench --frame-output`: what a frame's output costs, part by part, per particle
//! count at the frame size of `--size`: the draw (the colour pass, the render pass and the
//! copy into a staging buffer, in one submission waited for), the readback (map, strip the
//! row padding into the frame), the PNG encoding of that frame on one thread with the
//! writer's settings (src/output/frames.rs), and the PNG's bytes. Wall ms, the median of
//! `repeats` after one warm-up round, the three parts in turn each round, from the state
//! after one substep of the default configuration. In `render` the draw is on the GPU's
//! path (a frame's substeps wait for the draw before them), while the readback and the
//! PNG overlap the next frame's substeps (src/app/overlap.rs). Writes output.csv.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context;

use crate::app::bench::{median, write_atomic};
use crate::app::render::{build_gpu_state, GpuState};
use crate::app::AppError;
use crate::config::SimConfig;
use crate::gpu::Gpu;
use crate::output::frames::encode_png;
use crate::render::color::ColorChoice;
use crate::render::FrameSize;

/// One particle count's output costs. Times in ms.
#[derive(Clone, Debug, serde::Serialize)]
pub struct OutputRow {
    pub particles: u32,
    /// Frame pixels along the domain's long side (square frames on a square domain).
    pub size: u32,
    /// Colour pass + render pass + copy into the staging buffer, submitted and waited for.
    pub draw_ms: f64,
    /// Mapping the staging buffer and copying the frame out of it.
    pub readback_ms: f64,
    /// Encoding the frame as PNG on one thread.
    pub png_ms: f64,
    /// The PNG's size in bytes (the last round's frame).
    pub png_bytes: usize,
}

/// Measures every count of `configs` with frames of `size` px along the domain's long
/// side; prints the table and writes
/// `out`/output.csv.
pub fn run(
    gpu: &Gpu,
    configs: &[SimConfig],
    size: u32,
    repeats: u32,
    out: &Path,
    say: &dyn Fn(&str),
) -> Result<(Vec<OutputRow>, PathBuf), AppError> {
    say(&format!("frame output part by part at {size} px along the long side, wall ms, median of {repeats}"));
    say(&format!("{:>9} {:>8} {:>9} {:>8} {:>8} {:>9}", "N", "draw", "readback", "PNG", "sum", "PNG KiB"));
    let mut rows = Vec::new();
    for cfg in configs {
        let r = measure(gpu, cfg, size, repeats)?;
        say(&format!(
            "{:>9} {:>8.2} {:>9.2} {:>8.2} {:>8.2} {:>9.0}",
            r.particles,
            r.draw_ms,
            r.readback_ms,
            r.png_ms,
            r.draw_ms + r.readback_ms + r.png_ms,
            r.png_bytes as f64 / 1024.0
        ));
        rows.push(r);
    }
    let path = out.join("output.csv");
    write_csv(&path, &rows, &gpu.adapter_description(), repeats)?;
    say(&format!("wrote {}", path.display()));
    Ok((rows, path))
}

/// The three parts of one count, `repeats` rounds after a warm-up round.
fn measure(gpu: &Gpu, cfg: &SimConfig, size: u32, repeats: u32) -> Result<OutputRow, AppError> {
    let (width, height) = FrameSize::Long(size).resolve(cfg.domain_size(), false);
    let GpuState { mut sim, renderer, colors, binds } =
        build_gpu_state(gpu, cfg, (width, height), ColorChoice::default(), false, true).map_err(AppError::Usage)?;
    // Off the lattice, as in a run (one substep: the draw does not depend on how far).
    sim.step(gpu, 1);
    let palette = renderer.palette(colors.choice().map);
    let (mut draw, mut readback, mut png) = (Vec::new(), Vec::new(), Vec::new());
    let mut png_bytes = 0;
    for round in 0..=repeats {
        let start = Instant::now();
        let mut encoder = gpu.device.create_command_encoder(&Default::default());
        colors.encode(&mut encoder, sim.current_set(), 1);
        renderer.encode_to(&mut encoder, &binds[sim.current_set()], sim.count(), 0);
        let submission = gpu.queue.submit([encoder.finish()]);
        gpu.device
            .poll(wgpu::PollType::Wait { submission_index: Some(submission.clone()), timeout: None })
            .map_err(|e| AppError::Runtime(anyhow::anyhow!("the draw did not complete: {e}")))?;
        let draw_ms = ms_since(start);

        let start = Instant::now();
        let pixels = renderer.try_read_slot(gpu, 0, Some(submission)).map_err(AppError::Runtime)?;
        let readback_ms = ms_since(start);

        let start = Instant::now();
        let file = encode_png(&pixels, width, height, &palette)
            .context("cannot encode the frame as PNG")
            .map_err(AppError::Runtime)?;
        let png_ms = ms_since(start);
        if round > 0 {
            draw.push(draw_ms);
            readback.push(readback_ms);
            png.push(png_ms);
            png_bytes = file.len();
        }
    }
    Ok(OutputRow {
        particles: cfg.count,
        size,
        draw_ms: median(draw),
        readback_ms: median(readback),
        png_ms: median(png),
        png_bytes,
    })
}

fn ms_since(start: Instant) -> f64 {
    start.elapsed().as_secs_f64() * 1e3
}

/// The columns of output.csv.
pub const CSV_COLUMNS: [&str; 8] =
    ["particles", "size", "draw_ms", "readback_ms", "png_ms", "png_bytes", "repeats", "adapter"];

fn write_csv(path: &Path, rows: &[OutputRow], adapter: &str, repeats: u32) -> Result<(), AppError> {
    let mut text = CSV_COLUMNS.join(",") + "\n";
    for r in rows {
        text.push_str(&format!(
            "{},{},{:.4},{:.4},{:.4},{},{},\"{}\"\n",
            r.particles,
            r.size,
            r.draw_ms,
            r.readback_ms,
            r.png_ms,
            r.png_bytes,
            repeats,
            adapter.replace('"', "'")
        ));
    }
    write_atomic(path, &text)
}
