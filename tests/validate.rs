//! `validate`: the metrics over a real run, with and without the disorder remedy, and the
//! CLI's metrics.csv.
mod common;

use iisph::app::validate::{frames_for, sample_run, CSV_HEADER};
use iisph::config::{Remedy, SimConfig, SimInput};

fn final_l1(particles: u32, remedy: Remedy, duration: f64) -> (f64, f64) {
    let cfg = SimConfig::new(&SimInput { particles, remedy, ..Default::default() }).unwrap();
    let rows = sample_run(&common::gpu(), &cfg, frames_for(duration, &cfg), |_, _, _, _| Ok(())).unwrap();
    let last = rows.last().unwrap();
    let worst = rows.iter().map(|r| r.avg_density_error).fold(0.0, f64::max);
    eprintln!(
        "{particles} particles, {remedy:?}, t = {:.3}: l1 = {:.4e}, worst ρ_avg,err = {worst:.3e}",
        last.t,
        last.errors().l1
    );
    (last.errors().l1, worst)
}

/// The plain algorithm (`--remedy none`) follows the flow while the particles are still
/// nearly a lattice: on 30×30 particles up to t = 0.25 the L1 speed error is 0.32 %
/// (lavapipe); the bound 1 % leaves a factor 3 for other adapters. (By t = 0.75 it is
/// above 50 %: the disorder this remedy exists for.)
#[test]
fn plain_iisph_follows_the_early_flow() {
    let (l1, worst) = final_l1(900, Remedy::None, 0.25);
    assert!(l1 < 0.01, "l1 {l1}");
    assert!(worst < 1e-3, "density error {worst}");
}

/// With remeshing every 10 substeps the 30×30 run keeps L1 at 0.51 % to t = 1.5 (lavapipe);
/// the error grows about linearly in t from the remaining amplitude error, so 1.5 % is a
/// factor 3 of headroom — and two orders of magnitude below the plain algorithm there (81 %).
#[test]
fn remeshing_keeps_the_flow() {
    let (l1, worst) = final_l1(900, Remedy::Remesh, 1.5);
    assert!(l1 < 0.015, "l1 {l1}");
    assert!(worst < 1e-3, "density error {worst}");
}

#[test]
fn validate_writes_metrics_csv() {
    common::setup_env();
    let dir = std::env::temp_dir().join(format!("iisph-validate-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_iisph"))
        .args(["validate", "--particles", "400", "--duration", "0.2", "-q", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let csv = std::fs::read_to_string(dir.join("metrics.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some(CSV_HEADER));
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    // 0.2 / (5 · 1/300) = 12 frames, plus the t = 0 sample.
    assert_eq!(rows.len(), 13);
    for (k, r) in rows.iter().enumerate() {
        assert_eq!(r.len(), 10);
        assert!((r[0] - k as f64 / 60.0).abs() < 1e-6, "t of row {k}: {}", r[0]);
        assert!((r[6] - (-0.2 * r[0]).exp()).abs() < 1e-6, "vmax_exact of row {k}");
        assert!(r.iter().all(|v| v.is_finite()));
    }
    assert!(rows[12][3] < 0.01 && rows[12][9] >= 2.0, "l1 and iterations of the last row: {:?}", rows[12]);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("validate.json")).unwrap()).unwrap();
    assert_eq!(json["status"], "complete");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `validate --scene NAME` on a scene with solids, small and short: the files and the
/// summary keys of that scene.
fn validate_scene(scene: &str, args: &[&str], files: &[&str], keys: &[&str]) -> serde_json::Value {
    let dir = common::Scratch::new(&format!("validate-{scene}"));
    let mut all = vec!["validate", "--scene", scene, "--out", dir.arg(), "-q"];
    all.extend_from_slice(args);
    let o = common::run(&all);
    assert!(o.status.success(), "{scene}: {}", common::stderr(&o));
    for f in files {
        assert!(dir.path().join(f).is_file(), "{scene}: {f} written");
    }
    let text = std::fs::read_to_string(dir.path().join("validate.json")).unwrap();
    let j: serde_json::Value = serde_json::from_str(&text).unwrap();
    let summary = j["summary"].clone();
    for k in keys {
        assert!(summary.get(*k).is_some_and(|v| !v.is_null()), "{scene}: summary.{k} in {summary}");
    }
    assert_eq!(summary["fluid_particles_lost"], 0, "{scene}: {summary}");
    assert_eq!(summary["wall_penetrations"], 0, "{scene}: {summary}");
    summary
}

#[test]
fn the_scenes_with_solids_write_their_files_and_summary_keys() {
    let solids = ["max_speed", "fluid_particles_lost", "wall_penetrations", "worst_avg_density_error"];
    let s = validate_scene("hydrostatic", &["--particles", "400", "--duration", "0.1"], &["metrics.csv"], &solids);
    assert!(s["pressure_rel_l2"].as_f64().unwrap().is_finite());
    let s = validate_scene("dam-break", &["--particles", "400", "--duration", "0.3"], &["front.csv"], &solids);
    // Early in the collapse the front is within a few per cent of the experiments.
    let (ko, mm) = (s["front_rel_error_ko"].as_f64().unwrap(), s["front_rel_error_mm"].as_f64().unwrap());
    assert!(ko < 0.15 && mm < 0.25, "front off by {ko} (Koshizuka & Oka), {mm} (Martin & Moyce)");
    let s = validate_scene("poiseuille", &["--duration", "0.1"], &["profile.csv"], &solids);
    // 40 particles across the channel: within 2 % of Morris et al.'s series (0.6 % measured).
    let linf = s["worst_velocity_linf_rel"].as_f64().unwrap();
    assert!(linf < 0.02, "Poiseuille profile off by {linf}");
    let cavity = ["steady_change", "averaged_from", "centerline_u_linf_ghia", "centerline_v_linf_ghia"];
    let files = ["centerline_u.csv", "centerline_v.csv"];
    let s = validate_scene("cavity", &["--particles", "400", "--duration", "0.5"], &files, &cavity);
    assert!((s["averaged_from"].as_f64().unwrap() - 0.375).abs() < 0.02, "the last quarter: {s}");
}
