//! `iisph figures --quick` end to end (the binary, as a user runs it): the three PNGs and
//! three CSVs exist, the PNGs have the sizes the layout says, are not blank (panels full of
//! viridis colours that match the colour bar, curves of every run in the RMSE chart), and
//! the CSVs have the expected header, rows and values. Also: a non-empty --out is refused.

use std::collections::HashSet;
use std::path::Path;

mod common;
use common::{run as iisph, Scratch};

use iisph::app::figures::{FigureSpec, FIG2_CSV, FIG2_PNG, FIG3_CSV, FIG3_PNG, FIG4_CSV, FIG4_PNG, PANEL_CSV_HEADER};
use iisph::config::{SimConfig, SimInput};
use iisph::render::colormap::viridis_rgb8;

fn rgb(path: &Path) -> image::RgbImage {
    image::open(path).unwrap_or_else(|e| panic!("cannot decode {}: {e}", path.display())).to_rgb8()
}

fn distinct(img: &image::RgbImage, x0: u32, y0: u32, w: u32, h: u32) -> usize {
    let mut set = HashSet::new();
    for y in y0..y0 + h {
        for x in x0..x0 + w {
            set.insert(img.get_pixel(x, y).0);
        }
    }
    set.len()
}

/// Parses a CSV into its header and rows of fields.
fn csv(path: &Path) -> (String, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    let mut lines = text.lines();
    let header = lines.next().expect("a header").to_string();
    let rows = lines.map(|l| l.split(',').map(str::to_string).collect()).collect();
    (header, rows)
}

/// Every panel pixel that is not the background is a viridis colour: within 3 levels of
/// some row of the colour bar (which the CPU draws from `render::colormap`).
fn panels_match_colorbar(img: &image::RgbImage, origins: &[(u32, u32)], px: u32, bar: (u32, u32, u32, u32)) {
    let (bx, by, bw, bh) = bar;
    let bar_colors: Vec<[u8; 3]> = (by..by + bh).map(|y| img.get_pixel(bx + bw / 2, y).0).collect();
    assert_eq!(bar_colors[0], viridis_rgb8(1.0), "top of the colour bar");
    assert_eq!(*bar_colors.last().unwrap(), viridis_rgb8(0.0), "bottom of the colour bar");
    let background = [13, 13, 18];
    let near = |a: [u8; 3], b: [u8; 3]| a.iter().zip(&b).all(|(x, y)| x.abs_diff(*y) <= 3);
    for &(x0, y0) in origins {
        let (mut disc, mut off) = (0, 0);
        for y in (y0..y0 + px).step_by(3) {
            for x in (x0..x0 + px).step_by(3) {
                let p = img.get_pixel(x, y).0;
                if near(p, background) {
                    continue;
                }
                disc += 1;
                if !bar_colors.iter().any(|&c| near(p, c)) {
                    off += 1;
                }
            }
        }
        assert!(disc > 100, "panel at ({x0}, {y0}): only {disc} disc pixels sampled");
        assert!(off * 100 <= disc, "panel at ({x0}, {y0}): {off} of {disc} pixels are no colour of the bar");
    }
}

#[test]
fn quick_figures_end_to_end() {
    let dir = Scratch::new("figures-quick");
    let out_arg = dir.arg().to_string();
    let started = std::time::Instant::now();
    let out = iisph(&["figures", "--quick", "--out", &out_arg]);
    eprintln!("figures --quick took {:.1} s", started.elapsed().as_secs_f64());
    assert!(out.status.success(), "figures --quick failed: {}", String::from_utf8_lossy(&out.stderr));
    let spec = FigureSpec::quick();
    let path = |name: &str| dir.path().join(name);
    for name in [FIG2_PNG, FIG2_CSV, FIG3_PNG, FIG3_CSV, FIG4_PNG, FIG4_CSV] {
        assert!(path(name).is_file(), "{name} missing");
    }
    let leftovers: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");

    // Fig. 2 and 3: sizes, panels full of colours, the colour bar's viridis.
    let px = spec.panel_px;
    for (name, lay) in [(FIG2_PNG, spec.fig2_layout()), (FIG3_PNG, spec.fig3_layout())] {
        let img = rgb(&path(name));
        assert_eq!(img.dimensions(), (lay.width, lay.height), "{name} size");
        let count = lay.cols * lay.rows;
        let origins: Vec<(u32, u32)> = (0..count).map(|i| lay.panel_origin(i)).collect();
        for &(x, y) in &origins {
            let n = distinct(&img, x, y, px, px);
            // t = 0 is the lattice: its symmetry leaves only a few distinct speeds.
            assert!(n >= 6, "{name}: panel at ({x}, {y}) has only {n} colours");
        }
        panels_match_colorbar(&img, &origins, px, lay.colorbar_rect());
        // Text and ticks: dark pixels in the white margins (title, captions, labels).
        let dark = img.pixels().filter(|p| p.0.iter().all(|&c| c < 80)).count();
        assert!(dark > 2000, "{name}: {dark} dark pixels");
    }

    // Fig. 2's and 3's CSVs.
    let cfg = SimConfig::new(&SimInput { particles: spec.evolution, ..SimInput::default() }).unwrap();
    let (header, rows) = csv(&path(FIG2_CSV));
    assert_eq!(header, PANEL_CSV_HEADER);
    assert_eq!(rows.len(), spec.evolution_times.len());
    for (i, (row, t)) in rows.iter().zip(spec.evolution_times).enumerate() {
        assert_eq!(row.len(), 8, "{row:?}");
        assert_eq!(row[0], (i + 1).to_string());
        assert_eq!(row[2].parse::<u32>().unwrap(), cfg.count);
        let t_row: f64 = row[6].parse().unwrap();
        assert!((t_row - t).abs() <= 0.5 * cfg.frame_dt + 1e-9, "panel {i}: t = {t_row}, wanted {t}");
        let rmse: f64 = row[7].parse().unwrap();
        assert!(rmse.is_finite() && rmse < 0.1, "panel {i}: rmse {rmse}");
    }
    let (header, rows) = csv(&path(FIG3_CSV));
    assert_eq!(header, PANEL_CSV_HEADER);
    assert_eq!(rows.len(), 3);
    for (row, n) in rows.iter().zip(spec.resolutions) {
        let count = SimConfig::new(&SimInput { particles: n, ..SimInput::default() }).unwrap().count;
        assert_eq!((row[2].parse::<u32>().unwrap(), row[3].parse::<u32>().unwrap()), (count, n));
        assert_eq!(row[5], "0");
        assert_eq!(row[6].parse::<f64>().unwrap(), 0.0);
    }

    // Fig. 4: t plus one column per run (each resolution with the default remedy and none).
    let (header, rows) = csv(&path(FIG4_CSV));
    let cols: Vec<&str> = header.split(',').collect();
    assert_eq!(cols[0], "t");
    assert_eq!(cols.len(), 1 + 2 * spec.resolutions.len(), "{header}");
    assert!(cols[1..].iter().all(|c| c.starts_with("rmse_")), "{header}");
    assert_eq!(cols.iter().filter(|c| c.ends_with("_none")).count(), 3, "{header}");
    let frames = iisph::app::validate::frames_for(spec.duration, &cfg) as usize;
    assert_eq!(rows.len(), frames + 1);
    for (k, row) in rows.iter().enumerate() {
        assert_eq!(row.len(), cols.len());
        let t: f64 = row[0].parse().unwrap();
        assert!((t - k as f64 * cfg.frame_dt).abs() < 1e-5, "row {k}: t = {t}");
        for v in &row[1..] {
            let v: f64 = v.parse().unwrap_or_else(|_| panic!("row {k}: {v:?}"));
            assert!(v.is_finite() && (0.0..0.5).contains(&v), "row {k}: rmse {v}");
        }
    }
    let last = rows.last().unwrap();
    eprintln!(
        "fig4 at t = {}: {}",
        last[0],
        cols[1..].iter().zip(&last[1..]).map(|(c, v)| format!("{c} {v}")).collect::<Vec<_>>().join(", ")
    );

    let img = rgb(&path(FIG4_PNG));
    assert_eq!(img.dimensions(), spec.chart_size);
    // Each resolution's colour is drawn (solid and dashed curves and the legend).
    for (name, color) in [("blue", [31, 119, 180]), ("orange", [255, 127, 14]), ("green", [44, 160, 44])] {
        let n = img.pixels().filter(|p| p.0.iter().zip(&color).all(|(a, b)| a.abs_diff(*b) <= 12)).count();
        assert!(n > 300, "fig4: only {n} {name} pixels");
    }
    let (w, h) = spec.chart_size;
    let n = distinct(&img, w / 8, h / 6, w * 3 / 4, h * 2 / 3);
    assert!(n > 20, "fig4: the plot area has only {n} colours");
}

#[test]
fn non_empty_out_is_refused_before_any_run() {
    let dir = Scratch::new("figures-busy");
    std::fs::create_dir_all(dir.path()).unwrap();
    std::fs::write(dir.path().join("keep.txt"), "mine").unwrap();
    let out = iisph(&["figures", "--quick", "--out", dir.arg()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("not empty"));
    let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(names, ["keep.txt"]);
}

/// `--refine-dt` (dt ∝ dx): the resolution study converges. At t = 0.25 the remeshed
/// runs' RMSE falls from 256 to 400 to 576 particles (measured 2.9e-3, 2.1e-3, 1.7e-3 —
/// about first order in dx), and each stays below its `--remedy none` twin.
#[test]
fn refined_time_steps_make_the_rmse_fall_with_resolution() {
    let dir = Scratch::new("figures-refined");
    let out = iisph(&["figures", "--quick", "--refine-dt", "--out", dir.arg()]);
    assert!(out.status.success());
    let (header, rows) = csv(&dir.path().join(FIG4_CSV));
    let names: Vec<&str> = header.split(',').collect();
    let last = rows.last().unwrap();
    let rmse = |name: &str| -> f64 {
        let k = names.iter().position(|n| *n == format!("rmse_{name}")).unwrap_or_else(|| panic!("no {name}"));
        last[k].parse().unwrap()
    };
    let remesh = [rmse("256_remesh"), rmse("400_remesh"), rmse("576_remesh")];
    let none = [rmse("256_none"), rmse("400_none"), rmse("576_none")];
    eprintln!("t = {}: remesh {remesh:?}, none {none:?}", last[0]);
    assert!(remesh[0] > remesh[1] && remesh[1] > remesh[2], "no convergence: {remesh:?}");
    assert!(remesh.iter().zip(&none).all(|(r, n)| r < n), "remesh {remesh:?} vs none {none:?}");
}

#[test]
fn quick_scene_figures_are_drawn_from_their_validate_runs() {
    let dir = Scratch::new("figures-scenes");
    let out =
        iisph(&["figures", "--scene", "hydrostatic,poiseuille,dam-break,cavity", "--quick", "-q", "--out", dir.arg()]);
    assert!(out.status.success(), "{}", common::stderr(&out));
    let runs = [
        ("hydrostatic", "metrics.csv"),
        ("poiseuille", "profile.csv"),
        ("dam-break", "front.csv"),
        ("cavity", "centerline_u.csv"),
    ];
    for (scene, file) in runs {
        let run = dir.path().join(scene);
        let json: serde_json::Value =
            serde_json::from_slice(&std::fs::read(run.join("validate.json")).unwrap()).unwrap();
        assert_eq!(json["status"], "complete", "{scene}: {json}");
        // validate.json repeats the run: its arguments name the scene's flow.
        assert_eq!(json["arguments"]["flow"], scene, "{scene}");
        assert!(run.join(file).exists(), "{scene}: {file}");
        let png = dir
            .path()
            .join(iisph::app::scene_figures::figure_name(iisph::scene::builtin::Flow::by_name(scene).unwrap()));
        let img = rgb(&png);
        assert_eq!(img.dimensions(), (1200, 800), "{}", png.display());
        // Curves and markers in colour, not only the black and grey of the axes.
        let coloured = img.pixels().filter(|p| p.0.iter().max().unwrap() - p.0.iter().min().unwrap() > 80).count();
        assert!(coloured > 500, "{scene}: {coloured} coloured pixels");
    }
}

#[test]
fn scene_figures_refuse_taylor_green_before_any_run() {
    let dir = Scratch::new("figures-scene-tg");
    let out = iisph(&["figures", "--scene", "taylor-green", "--quick", "-q", "--out", dir.arg()]);
    assert_eq!(out.status.code(), Some(2), "{}", common::stderr(&out));
    assert!(common::stderr(&out).contains("the scenes with a figure are"), "{}", common::stderr(&out));
    assert!(!dir.path().exists(), "nothing is written");
}

#[test]
fn quick_solver_figure_runs_each_solver_and_draws_their_errors() {
    let dir = Scratch::new("figures-solvers");
    let out = iisph(&["figures", "--solvers", "--quick", "-q", "--out", dir.arg()]);
    assert!(out.status.success(), "{}", common::stderr(&out));
    let mut l1 = Vec::new();
    for (name, flags) in iisph::app::solver_figures::SETTINGS {
        let run = iisph::app::solver_figures::run_dir(dir.path(), name);
        let json: serde_json::Value =
            serde_json::from_slice(&std::fs::read(run.join("validate.json")).unwrap()).unwrap();
        assert_eq!(json["status"], "complete", "{name}: {json}");
        // Each run is the solver it is named for: WCSPH runs no Jacobi iteration, DFSPH a
        // divergence loop besides the density loop.
        assert_eq!(json["arguments"]["solver"], flags[1], "{name}");
        let iterations = json["summary"]["mean_iterations"].as_f64().unwrap();
        assert_eq!(iterations == 0.0, flags[1] == "wcsph", "{name}: {iterations} iterations");
        let divergence = json["summary"]["mean_divergence_iterations"].as_f64();
        assert_eq!(divergence.is_some_and(|d| d >= 1.0), flags[1] == "dfsph", "{name}: {divergence:?}");
        l1.push(json["summary"]["final_l1"].as_f64().unwrap());
    }
    // The runs differ: the figure compares four simulations, not one drawn four times.
    assert!(l1.windows(2).all(|w| w[0] != w[1]), "{l1:?}");
    let img = rgb(&dir.path().join(iisph::app::solver_figures::FIGURE));
    assert_eq!(img.dimensions(), (1200, 800));
    let coloured = img.pixels().filter(|p| p.0.iter().max().unwrap() - p.0.iter().min().unwrap() > 80).count();
    assert!(coloured > 500, "{coloured} coloured pixels");
}
