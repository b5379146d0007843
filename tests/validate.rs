//! `validate`: the metrics over a real run, with and without the disorder remedy, and the
//! CLI's metrics.csv.
mod common;

use iisph::app::validate::{frames_for, sample_run, CSV_HEADER};
use iisph::config::{Remedy, SimConfig, SimInput};

fn final_l1(particles: u32, remedy: Remedy, duration: f64) -> (f64, f64) {
    let cfg = SimConfig::new(&SimInput { particles, remedy, ..Default::default() }).unwrap();
    let rows = sample_run(&common::gpu(), &cfg, frames_for(duration, &cfg), |_, _, _| Ok(())).unwrap();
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
