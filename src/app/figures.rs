//! `iisph figures`: the paper's Fig. 2–4 (§8.2–8.5) regenerated from real runs of the
//! Taylor–Green vortex, with the CSVs behind them:
//!
//! - `fig2_evolution.png` — the 6000-particle run at t = 0, 1, …, 5, one panel each;
//! - `fig3_resolution.png` — the speed field at t = 0 for 1500, 6000 and 12000 particles;
//! - `fig4_rmse.png` — velocity RMSE against t for the three resolutions, with the default
//!   remedy (solid) and `--remedy none` (dashed);
//! - `fig2_evolution.csv`, `fig3_resolution.csv` (one row per panel: run, particles, frame,
//!   t, rmse) and `fig4_rmse.csv` (t and one RMSE column per run).
//!
//! Each run goes through `validate::sample_run` (metrics after every frame); panels are the
//! particle renderer's frames of the live simulation, read back and composed by `plot`.
//! `--quick` is the same pipeline at 256/400/576 particles to t = 0.25 (for tests).
//! Ctrl-C (SIGINT, SIGTERM) abandons the run in flight, starts no other, and writes what
//! the runs so far can make whole: fig4 from the finished runs, fig3 where each
//! resolution's t = 0 panel exists; a figure that cannot be whole is not written. Exit 130.
//! `--refine-dt` refines the time step with the lattice (dt ∝ dx, see [`refined_input`]),
//! the resolution study in which the RMSE converges; by default every run has the paper's
//! five substeps of 1/300 per frame.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context;
use clap::ValueEnum;
use plotters::style::RGBColor;

use crate::app::signals;
use crate::app::validate::{frames_for, sample_run, Interrupted, MetricsRow};
use crate::app::AppError;
use crate::config::{Remedy, SimConfig, SimInput};
use crate::gpu::{Gpu, GpuOptions};
use crate::output::run::{check_out_dir, prepare_out_dir};
use crate::plot::chart::{draw_chart, Chart, Series};
use crate::plot::fmt_time;
use crate::plot::panels::{draw_panels, Panel, PanelFigure, PanelLayout};
use crate::render::color::{ColorChoice, ColorRange};
use crate::render::particles::{ParticleRenderer, RenderSettings};

pub const FIG2_PNG: &str = "fig2_evolution.png";
pub const FIG2_CSV: &str = "fig2_evolution.csv";
pub const FIG3_PNG: &str = "fig3_resolution.png";
pub const FIG3_CSV: &str = "fig3_resolution.csv";
pub const FIG4_PNG: &str = "fig4_rmse.png";
pub const FIG4_CSV: &str = "fig4_rmse.csv";

/// Header of the panel CSVs (fig2, fig3): one row per panel.
pub const PANEL_CSV_HEADER: &str = "panel,run,particles,requested_particles,remedy,frame,t,rmse";

/// The speeds the panels and colour bars span (the renderer's fixed range).
pub const SPEED_RANGE: [f32; 2] = [0.0, 1.0];

#[derive(Clone, Debug)]
pub struct FiguresOptions {
    pub out: PathBuf,
    /// The small version (tests): [`FigureSpec::quick`].
    pub quick: bool,
    pub force: bool,
    /// The remedy of the solid curves and of the panels; `none` is always run beside it.
    pub remedy: Remedy,
    /// dt ∝ dx across the resolutions ([`refined_input`]) instead of the paper's fixed dt.
    pub refine_dt: bool,
    pub gpu: GpuOptions,
    pub quiet: bool,
}

/// The resolution study's input for a lattice of side `n` when the coarsest has side `n0`:
/// the frame time stays 1/60 (`DEFAULT_SUBSTEPS` × `DEFAULT_DT`), split into
/// round(5 n / n0) substeps, so dt/dx is the same at every resolution (to rounding), and the
/// remeshing keeps its period in time (every two frames, as 10 substeps of 1/300 are).
/// At a fixed dt the first-order time error of the symplectic Euler step (≈ 6e-4 in the
/// RMSE after one frame, whatever the resolution) hides the spatial convergence.
pub fn refined_input(base: &SimInput, n: u32, n0: u32) -> SimInput {
    use crate::config::{DEFAULT_DT, DEFAULT_SUBSTEPS};
    let frame_dt = DEFAULT_DT * DEFAULT_SUBSTEPS as f64;
    let substeps = ((DEFAULT_SUBSTEPS * n) as f64 / n0 as f64).round().max(1.0) as u32;
    SimInput { dt: Some(frame_dt / substeps as f64), substeps, remesh_interval: 2 * substeps, ..base.clone() }
}

/// What the figures contain.
#[derive(Clone, Debug, PartialEq)]
pub struct FigureSpec {
    /// Requested particle counts of Fig. 3 and Fig. 4 (each rounded to its n² lattice).
    pub resolutions: [u32; 3],
    /// The requested count of Fig. 2's run (one of `resolutions`).
    pub evolution: u32,
    /// Simulated time of every run.
    pub duration: f64,
    /// The times of Fig. 2's panels (each taken at the nearest frame).
    pub evolution_times: [f64; 6],
    /// Side of each panel in pixels.
    pub panel_px: u32,
    /// Fig. 4's width and height in pixels.
    pub chart_size: (u32, u32),
}

impl FigureSpec {
    /// The paper's: 1500, 6000, 12000 particles, t = 0 … 5, panels at t = 0, 1, …, 5.
    pub fn full() -> FigureSpec {
        FigureSpec {
            resolutions: [1500, 6000, 12000],
            evolution: 6000,
            duration: 5.0,
            evolution_times: [0.0, 1.0, 2.0, 3.0, 4.0, 5.0],
            panel_px: 360,
            chart_size: (1200, 720),
        }
    }

    /// Small and short, every code path of `full`: 256, 400, 576 particles to t = 0.25,
    /// panels at t = 0, 0.05, …, 0.25 (every third frame).
    pub fn quick() -> FigureSpec {
        FigureSpec {
            resolutions: [256, 400, 576],
            evolution: 400,
            duration: 0.25,
            evolution_times: [0.0, 0.05, 0.1, 0.15, 0.2, 0.25],
            panel_px: 128,
            chart_size: (820, 480),
        }
    }

    pub fn new(quick: bool) -> FigureSpec {
        if quick {
            FigureSpec::quick()
        } else {
            FigureSpec::full()
        }
    }

    /// Fig. 2's panel grid (3 × 2).
    pub fn fig2_layout(&self) -> PanelLayout {
        PanelLayout::new(self.evolution_times.len() as u32, 3, self.panel_px)
    }

    /// Fig. 3's panel row (3 × 1).
    pub fn fig3_layout(&self) -> PanelLayout {
        PanelLayout::new(self.resolutions.len() as u32, 3, self.panel_px)
    }
}

/// One simulation behind the figures.
#[derive(Clone, Debug)]
pub struct FigureRun {
    /// Short name, the CSV column suffix: e.g. `5929_remesh`.
    pub name: String,
    pub requested: u32,
    pub count: u32,
    pub n_side: u32,
    pub remedy: Remedy,
    pub frame_dt: f64,
    /// The metrics after every frame, t = 0 first (up to the failure, if any: then empty).
    pub rows: Vec<MetricsRow>,
    /// Why the run stopped early (only `--remedy none` runs may fail without failing the command).
    pub failure: Option<String>,
    pub wall_s: f64,
}

#[derive(Debug)]
pub struct FiguresOutcome {
    pub runs: Vec<FigureRun>,
    /// Every file written, in order.
    pub files: Vec<PathBuf>,
    pub wall_s: f64,
}

/// The CLI name of a remedy (`remesh`, `shift`, `none`).
pub fn remedy_name(r: Remedy) -> String {
    r.to_possible_value().map(|v| v.get_name().to_string()).unwrap_or_else(|| format!("{r:?}").to_lowercase())
}

/// A panel to render: which frame of which run, and where it goes.
#[derive(Clone, Copy, Debug)]
struct PanelRequest {
    figure: u8,
    slot: usize,
    frame: u32,
}

/// A rendered panel and what it shows.
struct PanelShot {
    figure: u8,
    slot: usize,
    run: usize,
    frame: u32,
    t: f64,
    rgba: Vec<u8>,
}

pub fn run(opts: &FiguresOptions) -> Result<FiguresOutcome, AppError> {
    let spec = FigureSpec::new(opts.quick);
    check_out_dir(&opts.out, opts.force).map_err(AppError::Usage)?;
    let gpu = Gpu::new(&opts.gpu).map_err(|e| AppError::Usage(e.to_string()))?;
    if spec.panel_px > gpu.limits.max_texture_dimension_2d {
        return Err(AppError::Usage(format!(
            "the panels ({} px) exceed this adapter's largest texture, {}",
            spec.panel_px, gpu.limits.max_texture_dimension_2d
        )));
    }
    let say = |line: &str| crate::app::console::say(opts.quiet, line);
    let inputs: Vec<(u32, Remedy)> = spec
        .resolutions
        .iter()
        .flat_map(|&n| {
            let mut v = vec![(n, opts.remedy)];
            if opts.remedy != Remedy::None {
                v.push((n, Remedy::None));
            }
            v
        })
        .collect();
    let n0 = crate::scene::taylor_green::lattice_side(spec.resolutions[0]);
    let configs = inputs
        .iter()
        .map(|&(particles, remedy)| {
            let input = SimInput { particles, remedy, ..SimInput::default() };
            let n = crate::scene::taylor_green::lattice_side(particles);
            let input = if opts.refine_dt { refined_input(&input, n, n0) } else { input };
            SimConfig::new(&input)
        })
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| AppError::Usage(e.0))?;
    prepare_out_dir(&opts.out, opts.force).map_err(|e| AppError::Usage(format!("{e:#}")))?;
    if let Err(e) = signals::install() {
        log::warn!("{e}; Ctrl-C will stop the figures without writing the finished runs' figures");
    }
    signals::reset();
    say(&format!("adapter: {}", gpu.adapter_description()));
    if let Some(note) = &gpu.note {
        say(&format!("note: {note}"));
    }

    let started = Instant::now();
    let mut runs = Vec::new();
    let mut shots: Vec<PanelShot> = Vec::new();
    let mut interrupted = None;
    for (i, (cfg, &(requested, remedy))) in configs.iter().zip(&inputs).enumerate() {
        if signals::requested() {
            interrupted = Some(format!("interrupted before run {} of {}", i + 1, configs.len()));
            break;
        }
        let frames = frames_for(spec.duration, cfg);
        let frame_of = |t: f64| ((t / cfg.frame_dt).round().max(0.0) as u32).min(frames);
        let mut wanted = Vec::new();
        if remedy == opts.remedy {
            if requested == spec.evolution {
                for (slot, &t) in spec.evolution_times.iter().enumerate() {
                    wanted.push(PanelRequest { figure: 2, slot, frame: frame_of(t) });
                }
            }
            if let Some(slot) = spec.resolutions.iter().position(|&r| r == requested) {
                wanted.push(PanelRequest { figure: 3, slot, frame: 0 });
            }
        }
        let name = format!("{}_{}", cfg.count, remedy_name(remedy));
        say(&format!(
            "[{}/{}] {} particles ({}²), remedy {}: {frames} frames to t = {}",
            i + 1,
            configs.len(),
            cfg.count,
            cfg.n_side,
            remedy_name(remedy),
            fmt_time(frames as f64 * cfg.frame_dt)
        ));
        let run_started = Instant::now();
        let (result, mut new_shots) = simulate(&gpu, cfg, frames, spec.panel_px, &wanted, runs.len());
        let wall_s = run_started.elapsed().as_secs_f64();
        shots.append(&mut new_shots);
        let (rows, failure) = match result {
            Ok(rows) => (rows, None),
            Err(e) if e.is::<Interrupted>() => {
                say(&format!("    abandoned after {wall_s:.1} s: {e}"));
                interrupted =
                    Some(format!("interrupted during run {} of {} ({name}, abandoned)", i + 1, configs.len()));
                break;
            }
            Err(e) if remedy != opts.remedy => (Vec::new(), Some(format!("{e:#}"))),
            Err(e) => return Err(AppError::Runtime(e.context(format!("the {name} run behind the figures failed")))),
        };
        match (&failure, rows.last()) {
            (Some(why), _) => say(&format!("    failed after {wall_s:.1} s: {why}")),
            (None, Some(last)) => say(&format!(
                "    t = {}: rmse {:.3e}, l1 {:.2} %, {:.2} Jacobi iterations per substep on average, {wall_s:.1} s",
                fmt_time(last.t),
                last.errors().rmse,
                100.0 * last.errors().l1,
                crate::analysis::stats::mean(rows.iter().skip(1).map(|r| r.iterations))
            )),
            (None, None) => {}
        }
        runs.push(FigureRun {
            name,
            requested,
            count: cfg.count,
            n_side: cfg.n_side,
            remedy,
            frame_dt: cfg.frame_dt,
            rows,
            failure,
            wall_s,
        });
    }

    let steps = time_steps(&configs, opts.refine_dt);
    let partial = interrupted.is_some();
    let made = write_figures(&spec, opts.remedy, &configs[0], &steps, &runs, &shots, &opts.out, partial);
    let wall_s = started.elapsed().as_secs_f64();
    let (files, skipped) = match (made, interrupted) {
        (Ok(made), None) => made,
        (Ok((files, skipped)), Some(why)) => {
            let left_out =
                if skipped.is_empty() { String::new() } else { format!("; not made: {}", skipped.join(", ")) };
            return Err(AppError::Interrupted(format!(
                "{why}: wrote {} of the finished runs to {}{left_out}",
                crate::app::console::count(files.len() as u64, "file"),
                opts.out.display()
            )));
        }
        (Err(e), Some(why)) => {
            return Err(AppError::Interrupted(format!("{why}; the figures could not be written: {e:#}")))
        }
        (Err(e), None) => return Err(AppError::Runtime(e)),
    };
    debug_assert!(skipped.is_empty(), "a whole set of runs makes every figure");
    say(&format!(
        "wrote {} to {} in {wall_s:.1} s",
        crate::app::console::count(files.len() as u64, "file"),
        opts.out.display()
    ));
    Ok(FiguresOutcome { runs, files, wall_s })
}

/// One run through `sample_run`, rendering the requested frames.
fn simulate(
    gpu: &Gpu,
    cfg: &SimConfig,
    frames: u32,
    panel_px: u32,
    wanted: &[PanelRequest],
    run: usize,
) -> (anyhow::Result<Vec<MetricsRow>>, Vec<PanelShot>) {
    let renderer = (!wanted.is_empty()).then(|| {
        ParticleRenderer::new(gpu, RenderSettings::square(panel_px, cfg.periodic_box() as f32, cfg.dx as f32))
    });
    // Speed on viridis over SPEED_RANGE, drawn as `render` draws.
    let choice = ColorChoice { range: ColorRange::Fixed(SPEED_RANGE[0], SPEED_RANGE[1]), ..ColorChoice::default() };
    let mut pass = None;
    let mut shots = Vec::new();
    let result = sample_run(gpu, cfg, frames, |k, sim, _, _| {
        let Some(renderer) = &renderer else { return Ok(()) };
        if !wanted.iter().any(|w| w.frame == k) {
            return Ok(());
        }
        let pass = pass.get_or_insert_with(|| crate::app::render::color_pass(gpu, sim, renderer, choice, false));
        crate::app::render::draw_frame(gpu, sim, renderer, pass, k);
        let indices = renderer.try_read_frame(gpu).context("reading a panel back")?;
        let rgba = renderer.palette(choice.map).to_rgba(&indices);
        for w in wanted.iter().filter(|w| w.frame == k) {
            let t = k as f64 * cfg.frame_dt;
            shots.push(PanelShot { figure: w.figure, slot: w.slot, run, frame: k, t, rgba: rgba.clone() });
        }
        Ok(())
    });
    (result, shots)
}

/// Colours of the three resolutions (matplotlib's tab10 blue, orange, green).
const RESOLUTION_COLORS: [RGBColor; 3] = [RGBColor(31, 119, 180), RGBColor(255, 127, 14), RGBColor(44, 160, 44)];

/// Fig. 4's note on the time steps: "dt = 1/300" or "dt = 1/300, 1/600, 1/840 (dt/dx fixed)".
fn time_steps(configs: &[SimConfig], refined: bool) -> String {
    let mut steps: Vec<String> = configs.iter().map(|c| fmt_dt(c.dt)).collect();
    steps.dedup();
    let list = steps.join(", ");
    if refined {
        format!("dt = {list} (dt/dx fixed)")
    } else {
        format!("dt = {list}")
    }
}

/// 1/k where dt is the reciprocal of a whole number, else three digits.
fn fmt_dt(dt: f64) -> String {
    let k = (1.0 / dt).round();
    if k >= 1.0 && (1.0 / dt - k).abs() < 1e-6 * k {
        format!("1/{k}")
    } else {
        format!("{dt:.3e}")
    }
}

/// Writes the figures and their CSVs; returns the files written and, with `partial` (an
/// interrupted set of runs), the figures left out because their runs did not finish.
#[allow(clippy::too_many_arguments)]
fn write_figures(
    spec: &FigureSpec,
    remedy: Remedy,
    cfg0: &SimConfig,
    steps: &str,
    runs: &[FigureRun],
    shots: &[PanelShot],
    out: &Path,
    partial: bool,
) -> anyhow::Result<(Vec<PathBuf>, Vec<&'static str>)> {
    let mut files = Vec::new();
    let mut skipped = Vec::new();
    let rname = remedy_name(remedy);
    let nu = cfg0.nu;

    // Fig. 2 and Fig. 3: panels, sorted into their slots.
    for figure in [2u8, 3] {
        let mut mine: Vec<&PanelShot> = shots.iter().filter(|s| s.figure == figure).collect();
        mine.sort_by_key(|s| s.slot);
        let expected = if figure == 2 { spec.evolution_times.len() } else { spec.resolutions.len() };
        if partial && mine.len() != expected {
            skipped.push(if figure == 2 { FIG2_PNG } else { FIG3_PNG });
            continue;
        }
        anyhow::ensure!(mine.len() == expected, "figure {figure}: {} of {expected} panels rendered", mine.len());
        let mut csv = String::from(PANEL_CSV_HEADER);
        csv.push('\n');
        let mut panels = Vec::new();
        for s in &mine {
            let r = &runs[s.run];
            let rmse = r.rows.get(s.frame as usize).map(|row| row.errors().rmse).unwrap_or(f64::NAN);
            let _ = writeln!(
                csv,
                "{},{},{},{},{},{},{:.6},{:.6e}",
                s.slot + 1,
                r.name,
                r.count,
                r.requested,
                remedy_name(r.remedy),
                s.frame,
                s.t,
                rmse
            );
            let caption = if figure == 2 {
                format!("t = {}", fmt_time(s.t))
            } else {
                format!("{} particles ({}²), t = {}", r.count, r.n_side, fmt_time(s.t))
            };
            panels.push(Panel { caption, rgba: s.rgba.clone() });
        }
        let (title, png, csv_name) = if figure == 2 {
            let r = &runs[mine[0].run];
            (
                format!(
                    "Taylor–Green vortex, {} particles ({}²), ν = {nu}, remedy {rname}: speed |v| from t = 0 to {}",
                    r.count,
                    r.n_side,
                    fmt_time(mine.last().map(|s| s.t).unwrap_or(0.0))
                ),
                FIG2_PNG,
                FIG2_CSV,
            )
        } else {
            ("Speed field at t = 0 for three resolutions".to_string(), FIG3_PNG, FIG3_CSV)
        };
        let fig = PanelFigure {
            title: &title,
            cols: 3,
            panel_px: spec.panel_px,
            box_size: cfg0.periodic_box(),
            colorbar_label: "speed |v|  (units of U₀)",
            range: SPEED_RANGE,
        };
        let canvas = draw_panels(&fig, &panels)?;
        files.push(save_png(&canvas, &out.join(png))?);
        files.push(write_text(&out.join(csv_name), &csv)?);
    }

    // Fig. 4: RMSE against t.
    if runs.is_empty() {
        skipped.push(FIG4_PNG);
        return Ok((files, skipped));
    }
    let frames = runs.iter().map(|r| r.rows.len()).max().unwrap_or(0);
    let dt0 = runs[0].frame_dt;
    anyhow::ensure!(
        runs.iter().all(|r| (r.frame_dt - dt0).abs() < 1e-12),
        "the runs sample at different frame times; fig4_rmse.csv needs one t column"
    );
    let mut csv = String::from("t");
    for r in runs {
        let _ = write!(csv, ",rmse_{}", r.name);
    }
    csv.push('\n');
    for k in 0..frames {
        let _ = write!(csv, "{:.6}", k as f64 * dt0);
        for r in runs {
            match r.rows.get(k) {
                Some(row) => {
                    let _ = write!(csv, ",{:.6e}", row.errors().rmse);
                }
                None => csv.push(','),
            }
        }
        csv.push('\n');
    }
    let mut series = Vec::new();
    for r in runs {
        let color = RESOLUTION_COLORS[spec.resolutions.iter().position(|&q| q == r.requested).unwrap_or(0) % 3];
        let none = r.remedy == Remedy::None && remedy != Remedy::None;
        let mut label = format!("{}, {}", r.count, remedy_name(r.remedy));
        if let Some(why) = &r.failure {
            label.push_str(&format!(" (failed: {})", why.chars().take(30).collect::<String>()));
        }
        series.push(Series {
            label,
            color,
            dashed: none,
            markers: false,
            stroke: 2,
            points: r.rows.iter().map(|row| (row.t, row.errors().rmse)).collect(),
        });
    }
    let t_end = spec.duration;
    series.push(Series {
        label: "exact peak speed exp(−2νt)".to_string(),
        color: RGBColor(120, 120, 120),
        dashed: false,
        markers: false,
        stroke: 1,
        points: (0..=100).map(|i| t_end * i as f64 / 100.0).map(|t| (t, (-2.0 * nu * t).exp())).collect(),
    });
    let positive = runs.iter().flat_map(|r| r.rows.iter().filter(|row| row.t > 0.0).map(|row| row.errors().rmse));
    let lo = positive.clone().filter(|v| *v > 0.0 && v.is_finite()).fold(f64::INFINITY, f64::min);
    let hi = positive.filter(|v| v.is_finite()).fold(1.0f64, f64::max);
    let lo = if lo.is_finite() { lo / 1.6 } else { 1e-4 };
    let title = "Velocity RMSE against the analytic Taylor–Green solution";
    let styles = if remedy == Remedy::None {
        "all runs --remedy none".to_string()
    } else {
        format!("remedy {rname} solid, none dashed")
    };
    let subtitle = format!("RMSE = √(mean_i |v_i − v_exact(x_i, t)|²), Eq. 34–35; ν = {nu}; {steps}; {styles}");
    let chart = Chart {
        size: spec.chart_size,
        title,
        subtitle: &subtitle,
        x_label: "time t  (box units: side 2π, U₀ = 1)",
        y_label: "velocity RMSE  (units of U₀)",
        x_range: (0.0, t_end),
        y_range: (lo, hi * 1.6),
        log_y: true,
        series: &series,
        legend_title: "particles, remedy",
    };
    let canvas = draw_chart(&chart)?;
    files.push(save_png(&canvas, &out.join(FIG4_PNG))?);
    files.push(write_text(&out.join(FIG4_CSV), &csv)?);
    Ok((files, skipped))
}

fn save_png(canvas: &crate::plot::Canvas, path: &Path) -> anyhow::Result<PathBuf> {
    canvas.save_png(path)?;
    Ok(path.to_path_buf())
}

fn write_text(path: &Path, text: &str) -> anyhow::Result<PathBuf> {
    crate::output::atomic::write(path, text)?;
    Ok(path.to_path_buf())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn specs_are_consistent() {
        for spec in [FigureSpec::full(), FigureSpec::quick()] {
            assert!(spec.resolutions.contains(&spec.evolution));
            assert!(spec.evolution_times.iter().all(|&t| (0.0..=spec.duration).contains(&t)));
            assert_eq!(*spec.evolution_times.last().unwrap(), spec.duration);
        }
        assert_eq!(FigureSpec::full().resolutions, [1500, 6000, 12000]);
        assert_eq!(remedy_name(Remedy::None), "none");
        assert_eq!(remedy_name(Remedy::Remesh), "remesh");
    }
}
