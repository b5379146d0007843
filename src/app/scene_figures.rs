//! `iisph figures --scene NAME,…`: one figure per validation scene, each from a real
//! `validate` run of the scene (into `OUT/NAME/`: validate.json, metrics.csv and the
//! scene's CSVs), drawn from the files that run wrote:
//!
//! - `fig_hydrostatic.png` — `pressure_rel_l2` and max |v| / √(gH) against t (log axis);
//! - `fig_poiseuille.png` — u(y) across the channel at five times (rings), with the series
//!   solution of Morris et al. 1997 (lines);
//! - `fig_dam_break.png` — the surge front Z = x/a against T = t√(2g/a), with the points of
//!   Martin & Moyce 1952 and Koshizuka & Oka 1996;
//! - `fig_cavity.png` — u(y) on x = 0.5 and v(x) on y = 0.5, with Ghia et al. 1982's points.
//!
//! `--quick` runs each scene small and short ([`quick_flags`]; tests). A failed or
//! interrupted run draws what its files hold and the error is returned after the figure.

use std::path::{Path, PathBuf};
use std::time::Instant;

use plotters::style::RGBColor;

use crate::analysis::{cavity, dam_break};
use crate::app::figures::FiguresOutcome;
use crate::app::validate::{self, ValidateOptions};
use crate::app::AppError;
use crate::config::SimConfig;
use crate::output::run::{check_out_dir, prepare_out_dir};
use crate::plot::chart::{draw_chart, Chart, Series};
use crate::scene::builtin::Flow;

/// The scenes that have a figure.
pub const SCENES: [Flow; 4] = [Flow::Hydrostatic, Flow::Poiseuille, Flow::DamBreak, Flow::Cavity];

/// The figure file of `flow` ("fig_dam_break.png").
pub fn figure_name(flow: Flow) -> String {
    format!("fig_{}.png", flow.name().replace('-', "_"))
}

/// The `validate` flags of `--quick`: a few hundred particles, a fraction of a second.
pub fn quick_flags(flow: Flow) -> &'static [&'static str] {
    match flow {
        Flow::Hydrostatic => &["--particles", "400", "--duration", "0.1"],
        Flow::Poiseuille => &["--duration", "0.05"],
        Flow::DamBreak => &["--particles", "300", "--duration", "0.3"],
        _ => &["--particles", "400", "--duration", "0.5"],
    }
}

const SIZE: (u32, u32) = (1200, 800);
const BLUE: RGBColor = RGBColor(31, 119, 180);
const ORANGE: RGBColor = RGBColor(230, 120, 20);
const GREEN: RGBColor = RGBColor(44, 160, 44);
const RED: RGBColor = RGBColor(214, 39, 40);
const PURPLE: RGBColor = RGBColor(148, 103, 189);
const GREY: RGBColor = RGBColor(120, 120, 120);
const COLORS: [RGBColor; 5] = [BLUE, ORANGE, GREEN, RED, PURPLE];

/// Runs each scene's validation (`runs`: one per scene, `out` already `OUT/NAME`, with
/// `force`: a re-run under `figures --force` replaces the earlier one) and draws its figure
/// into `out`.
pub fn run(runs: &[ValidateOptions], out: &Path, force: bool, quiet: bool) -> Result<FiguresOutcome, AppError> {
    check_out_dir(out, force).map_err(AppError::Usage)?;
    let mut flows = Vec::new();
    for opts in runs {
        let flow = opts.sim.flow;
        if !SCENES.contains(&flow) {
            let names: Vec<&str> = SCENES.iter().map(|f| f.name()).collect();
            return Err(AppError::Usage(format!(
                "figures --scene {}: the scenes with a figure are {} (Taylor–Green's are the default fig2–fig4)",
                flow.name(),
                names.join(", ")
            )));
        }
        flows.push((flow, SimConfig::new(&opts.sim).map_err(|e| AppError::Usage(e.0))?));
    }
    prepare_out_dir(out, force).map_err(|e| AppError::Usage(format!("{e:#}")))?;
    let started = Instant::now();
    let mut files = Vec::new();
    for (opts, (flow, cfg)) in runs.iter().zip(flows) {
        crate::app::console::say(quiet, &format!("{}: validate into {}", flow.name(), opts.out.display()));
        let result = validate::run(opts);
        let png = out.join(figure_name(flow));
        if opts.out.join("validate.json").exists() {
            let canvas = draw(flow, &cfg, &opts.out).map_err(AppError::Runtime)?;
            canvas.save_png(&png).map_err(AppError::Runtime)?;
            crate::app::console::say(quiet, &format!("wrote {}", png.display()));
            files.push(png);
        }
        result?;
    }
    Ok(FiguresOutcome { runs: Vec::new(), files, wall_s: started.elapsed().as_secs_f64() })
}

/// The figure of `flow` from the files of its validate run in `dir`.
pub fn draw(flow: Flow, cfg: &SimConfig, dir: &Path) -> anyhow::Result<crate::plot::Canvas> {
    let summary: serde_json::Value = serde_json::from_slice(&std::fs::read(dir.join("validate.json"))?)?;
    let summary = &summary["summary"];
    let number = |key: &str| summary[key].as_f64().unwrap_or(f64::NAN);
    let t_end = number("t_end");
    let particles = format!("{} fluid particles", cfg.count);
    match flow {
        Flow::Hydrostatic => {
            let [t, p, v] = columns(&dir.join("metrics.csv"), ["t", "pressure_rel_l2", "max_speed"])?;
            let block = cfg.scene.fluid[0].size();
            let g = cfg.scene.gravity[0].hypot(cfg.scene.gravity[1]);
            let scale = (g * block[1]).sqrt();
            let series = [
                line("pressure_rel_l2", BLUE, false, t.iter().copied().zip(p.iter().copied()).collect()),
                line("max |v| / √(gH)", ORANGE, false, t.iter().zip(&v).map(|(&t, &v)| (t, v / scale)).collect()),
                line("target 1 %", GREY, true, vec![(0.0, 0.01), (t_end, 0.01)]),
            ];
            let subtitle = format!(
                "{particles}, H = {} m, gravity ramped in over {} s; at t = {t_end}: pressure_rel_l2 {:.2} %, \
                 max speed {:.2e} √(gH)",
                block[1],
                cfg.scene.gravity_ramp,
                100.0 * number("pressure_rel_l2"),
                number("max_speed") / scale
            );
            let values = series.iter().flat_map(|s| s.points.iter().map(|p| p.1));
            let (lo, hi) = log_range(values);
            draw_chart(&Chart {
                size: SIZE,
                title: "Hydrostatic tank: pressure against ρ0 g (H − y), and the residual motion",
                subtitle: &subtitle,
                x_label: "time t (s)",
                y_label: "relative error, speed",
                x_range: (0.0, t_end),
                y_range: (lo, hi),
                log_y: true,
                series: &series,
                legend_title: "quantity",
            })
        }
        Flow::Poiseuille => {
            let [t, y, u, exact] = columns(&dir.join("profile.csv"), ["t", "y", "u", "u_exact"])?;
            let width = cfg.domain_size()[1];
            let scale = exact.iter().fold(0.0f64, |m, &e| m.max(e.abs())).max(f64::MIN_POSITIVE);
            let mut times: Vec<f64> = t.clone();
            times.dedup();
            let picks: Vec<f64> = (1..=5).map(|k| times[(k * (times.len() - 1)) / 5]).fold(Vec::new(), |mut v, x| {
                if v.last() != Some(&x) {
                    v.push(x);
                }
                v
            });
            let mut series = Vec::new();
            for (k, &at) in picks.iter().enumerate() {
                let rows: Vec<usize> = (0..t.len()).filter(|&i| t[i] == at).collect();
                let color = COLORS[k % COLORS.len()];
                let label = format!("t = {}", crate::plot::fmt_time(at));
                series.push(marks(&label, color, rows.iter().map(|&i| (y[i] / width, u[i] / scale)).collect()));
                let exact_label = format!("series, t = {}", crate::plot::fmt_time(at));
                series.push(line(
                    &exact_label,
                    color,
                    false,
                    rows.iter().map(|&i| (y[i] / width, exact[i] / scale)).collect(),
                ));
            }
            let subtitle = format!(
                "{particles}; u is each lattice row's mean; worst max-norm error relative to the peak: {:.2} %",
                100.0 * number("worst_velocity_linf_rel")
            );
            draw_chart(&Chart {
                size: SIZE,
                title: "Poiseuille flow from rest against Morris et al. 1997's series solution",
                subtitle: &subtitle,
                x_label: "y / L across the channel",
                y_label: "u / the largest series u",
                x_range: (0.0, 1.0),
                y_range: (-0.05, 1.1),
                log_y: false,
                series: &series,
                legend_title: "run (rings), series (lines)",
            })
        }
        Flow::DamBreak => {
            let [big_t, z] = columns(&dir.join("front.csv"), ["T", "Z"])?;
            let run: Vec<(f64, f64)> = big_t.iter().copied().zip(z.iter().copied()).collect();
            let series = [
                line("iisph", BLUE, false, run),
                marks("Koshizuka & Oka 1996", RED, dam_break::experiment("ko")),
                marks("Martin & Moyce 1952, a = 2.25 in", GREEN, dam_break::experiment("mm_2.25")),
                marks("Martin & Moyce 1952, a = 1.125 in", PURPLE, dam_break::experiment("mm_1.125")),
            ];
            // Up to a little past the experiments' last point (the front then rests on the far wall).
            let t_data = series[1..].iter().flat_map(|s| s.points.iter().map(|p| p.0)).fold(0.0, f64::max);
            let t_run = series[0].points.iter().map(|p| p.0).fold(0.0, f64::max);
            let t_max = t_run.min(1.3 * t_data);
            let subtitle = format!(
                "{particles}; mean |Z − Z_exp| / Z_exp before the far wall: {:.1} % (Koshizuka & Oka), {:.1} % \
                 (Martin & Moyce)",
                100.0 * number("front_rel_error_ko"),
                100.0 * number("front_rel_error_mm")
            );
            draw_chart(&Chart {
                size: SIZE,
                title: "Dam break: the surge front along the floor",
                subtitle: &subtitle,
                x_label: "T = t √(2g/a)",
                y_label: "Z = x_front / a",
                x_range: (0.0, t_max.max(0.1)),
                y_range: (1.0, 4.2),
                log_y: false,
                series: &series,
                legend_title: "front",
            })
        }
        _ => {
            let [yu, u] = columns(&dir.join("centerline_u.csv"), ["y", "u"])?;
            let [xv, v] = columns(&dir.join("centerline_v.csv"), ["x", "v"])?;
            let series = [
                line("u(y) on x = 0.5", BLUE, false, yu.into_iter().zip(u).collect()),
                marks("Ghia et al. 1982, u", BLUE, cavity::ghia("u")),
                line("v(x) on y = 0.5", ORANGE, false, xv.into_iter().zip(v).collect()),
                marks("Ghia et al. 1982, v", ORANGE, cavity::ghia("v")),
            ];
            let of = number;
            let subtitle = format!(
                "Re = 100, {particles}; averaged from t = {}; steady change {:.1} %; largest distance to Ghia: u {:.3}, v {:.3}",
                crate::plot::fmt_time(of("averaged_from")),
                100.0 * of("steady_change"),
                of("centerline_u_linf_ghia"),
                of("centerline_v_linf_ghia")
            );
            draw_chart(&Chart {
                size: SIZE,
                title: "Lid-driven cavity: velocity on the centre lines",
                subtitle: &subtitle,
                x_label: "position along the line (y for u, x for v)",
                y_label: "velocity (lid speed 1)",
                x_range: (0.0, 1.0),
                y_range: (-0.6, 1.1),
                log_y: false,
                series: &series,
                legend_title: "centre line",
            })
        }
    }
}

fn line(label: &str, color: RGBColor, dashed: bool, points: Vec<(f64, f64)>) -> Series {
    Series { label: label.to_string(), color, dashed, markers: false, stroke: 2, points }
}

fn marks(label: &str, color: RGBColor, points: Vec<(f64, f64)>) -> Series {
    Series { label: label.to_string(), color, dashed: false, markers: true, stroke: 2, points }
}

/// A log axis around the positive finite values (a decade each side of nothing).
pub(crate) fn log_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| *v > 0.0 && v.is_finite())
        .fold((f64::INFINITY, 0.0f64), |(lo, hi), v| (lo.min(v), hi.max(v)));
    if lo.is_finite() {
        (lo / 1.6, hi * 1.6)
    } else {
        (1e-4, 1.0)
    }
}

/// The named columns of a CSV file with a header line (empty fields read as NaN).
pub(crate) fn columns<const N: usize>(path: &Path, names: [&str; N]) -> anyhow::Result<[Vec<f64>; N]> {
    let text = std::fs::read_to_string(path).map_err(|e| anyhow::anyhow!("cannot read {}: {e}", path.display()))?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or_default().split(',').collect();
    let index = names.map(|n| header.iter().position(|h| *h == n));
    if let Some(missing) = names.iter().zip(&index).find(|(_, i)| i.is_none()) {
        anyhow::bail!("{} has no column {}", path.display(), missing.0);
    }
    let mut out: [Vec<f64>; N] = std::array::from_fn(|_| Vec::new());
    for row in lines {
        let fields: Vec<&str> = row.split(',').collect();
        for (column, i) in out.iter_mut().zip(&index) {
            column.push(fields.get(i.unwrap()).and_then(|f| f.trim().parse().ok()).unwrap_or(f64::NAN));
        }
    }
    Ok(out)
}

/// The output folder of `flow`'s validate run under the figures' folder.
pub fn run_dir(out: &Path, flow: Flow) -> PathBuf {
    out.join(flow.name())
}
