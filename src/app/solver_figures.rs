//! `iisph figures --solvers`: the pressure solvers side by side on the Taylor–Green vortex
//! at Re = 100 (ν = 2π/100, 2500 particles, to t = 4π), one real `validate` run per
//! solver setting ([`SETTINGS`]: IISPH, DFSPH, WCSPH, WCSPH with shifting) into `OUT/solvers/NAME/` (validate.json, metrics.csv),
//! drawn from the files they wrote:
//!
//! - `fig_solvers.png` — the velocity error l1 against t (log axis), one curve per run,
//!   with each run's final l1, Jacobi iterations per substep (DFSPH: both loops') and
//!   wall time in the legend.
//!
//! `--quick` runs 256 particles to t = 0.25 (tests). A failed run ends the figure: the
//! runs before it are drawn and the error is returned.

use std::path::{Path, PathBuf};
use std::time::Instant;

use plotters::style::RGBColor;

use crate::app::figures::FiguresOutcome;
use crate::app::validate::{self, ValidateOptions};
use crate::app::AppError;
use crate::output::run::{check_out_dir, prepare_out_dir};
use crate::plot::chart::{draw_chart, Chart, Series};

/// The figure's file.
pub const FIGURE: &str = "fig_solvers.png";

/// The runs: a name (its folder under `OUT/solvers/`) and the `validate` flags that set
/// its solver. WCSPH runs twice: remeshing (the Taylor–Green default remedy) resets the
/// density, WCSPH's pressure, to the lattice's every 10 substeps, so it is shown with
/// particle shifting too.
pub const SETTINGS: [(&str, &[&str]); 4] = [
    ("iisph", &["--solver", "iisph"]),
    ("dfsph", &["--solver", "dfsph"]),
    ("wcsph", &["--solver", "wcsph"]),
    ("wcsph-shift", &["--solver", "wcsph", "--remedy", "shift"]),
];

/// The flow's flags: Re = 100 to t = 4π at 2500 particles, or the `--quick` version.
pub fn flow_flags(quick: bool) -> &'static [&'static str] {
    if quick {
        &["--particles", "256", "--viscosity", "0.0628319", "--duration", "0.25"]
    } else {
        &["--particles", "2500", "--viscosity", "0.0628319", "--duration", "12.566"]
    }
}

/// The folder of run `name` under `out`.
pub fn run_dir(out: &Path, name: &str) -> PathBuf {
    out.join("solvers").join(name)
}

const COLORS: [RGBColor; 4] =
    [RGBColor(31, 119, 180), RGBColor(148, 103, 189), RGBColor(230, 120, 20), RGBColor(44, 160, 44)];

/// Runs each setting's validation (`runs`, in the order of [`SETTINGS`], each `out`
/// already `OUT/solvers/NAME`) and draws the figure into `out`.
pub fn run(
    runs: &[(String, ValidateOptions)],
    out: &Path,
    force: bool,
    quiet: bool,
) -> Result<FiguresOutcome, AppError> {
    check_out_dir(out, force).map_err(AppError::Usage)?;
    prepare_out_dir(out, force).map_err(|e| AppError::Usage(format!("{e:#}")))?;
    let started = Instant::now();
    let mut drawn = Vec::new();
    let mut failure = None;
    for (name, opts) in runs {
        crate::app::console::say(quiet, &format!("{name}: validate into {}", opts.out.display()));
        match validate::run(opts) {
            Ok(_) => drawn.push((name.clone(), opts.out.clone())),
            Err(e) => {
                failure = Some(e);
                break;
            }
        }
    }
    let png = out.join(FIGURE);
    let mut files = Vec::new();
    if !drawn.is_empty() {
        draw(&drawn).map_err(AppError::Runtime)?.save_png(&png).map_err(AppError::Runtime)?;
        crate::app::console::say(quiet, &format!("wrote {}", png.display()));
        files.push(png);
    }
    if let Some(e) = failure {
        return Err(e);
    }
    Ok(FiguresOutcome { runs: Vec::new(), files, wall_s: started.elapsed().as_secs_f64() })
}

/// The figure from the runs' folders (name, folder).
fn draw(runs: &[(String, PathBuf)]) -> anyhow::Result<crate::plot::Canvas> {
    let mut series = Vec::new();
    let mut t_end = 0.0f64;
    let mut particles = 0;
    for (k, (name, dir)) in runs.iter().enumerate() {
        let json: serde_json::Value = serde_json::from_slice(&std::fs::read(dir.join("validate.json"))?)?;
        let summary = &json["summary"];
        let number = |key: &str| summary[key].as_f64().unwrap_or(f64::NAN);
        particles = summary["particles"].as_u64().unwrap_or(0);
        let [t, l1] = crate::app::scene_figures::columns(&dir.join("metrics.csv"), ["t", "l1"])?;
        t_end = t_end.max(t.last().copied().unwrap_or(0.0));
        // DFSPH's iterations are both loops'.
        let iterations = number("mean_iterations") + summary["mean_divergence_iterations"].as_f64().unwrap_or(0.0);
        let label = format!(
            "{name}: {:.2} %, {iterations:.1} iterations/substep, {:.1} s",
            100.0 * number("final_l1"),
            number("wall_s")
        );
        let points = t.into_iter().zip(l1).filter(|&(t, _)| t > 0.0).collect();
        series.push(Series {
            label,
            color: COLORS[k % COLORS.len()],
            dashed: false,
            markers: false,
            stroke: 2,
            points,
        });
    }
    let values = series.iter().flat_map(|s| s.points.iter().map(|p| p.1));
    let (lo, hi) = crate::app::scene_figures::log_range(values);
    let subtitle = format!(
        "{particles} particles, ν = 0.0628319 (Re = 100), each solver's default time step; legend: l1 at t = {t_end:.2}"
    );
    draw_chart(&Chart {
        size: (1200, 800),
        title: "Taylor–Green vortex: velocity error of each pressure solver",
        subtitle: &subtitle,
        x_label: "time t",
        y_label: "l1 = mean |‖v‖ − ‖v_exact‖| / mean ‖v_exact‖",
        x_range: (0.0, t_end.max(f64::MIN_POSITIVE)),
        y_range: (lo, hi),
        log_y: true,
        series: &series,
        legend_title: "solver",
    })
}
