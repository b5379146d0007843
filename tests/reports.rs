//! What the commands say and record about a run, through the binary: the summary line
//! (counts in the singular and plural, the clock that timed a substep, where the files
//! went), run.json's `arguments` naming every flag (`null` where the program chose), the
//! means of no substeps as 0 (never −0), the remedy by its CLI name, the overlay left out
//! of frames too small for it, an automatic colour range that never collapses to [v, v],
//! the VTK vorticity array, refusals before any work (validate's sample limit, bench's
//! unwritable folder), and a closed stderr that ends no run.

mod common;

use std::io::Read;
use std::path::Path;
use std::process::Stdio;

use common::{iisph, run, stderr, Scratch};
use serde_json::Value;

fn read_json(path: &Path) -> Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap()
}

fn render(dir: &Scratch, args: &[&str]) -> (Value, String) {
    let mut all = vec!["render", "--particles", "256", "--out", dir.arg()];
    all.extend_from_slice(args);
    let o = run(&all);
    let err = stderr(&o);
    assert!(o.status.success(), "iisph {}: {err}", all.join(" "));
    (read_json(&dir.path().join("run.json")), err)
}

#[test]
fn the_summary_counts_in_the_singular_and_names_its_clock() {
    let one = Scratch::new("reports-one");
    let (j, err) = render(&one, &["--frames", "1", "--size", "32"]);
    let last = err.lines().last().unwrap_or_default();
    assert!(last.starts_with("wrote 1 frame of 256 particles in "), "{err}");
    assert!(last.contains("(PNG files and run.json in "), "{err}");
    assert!(last.contains(": 0.00 Jacobi iterations per substep"), "no substeps: +0.00, {err}");
    assert!(!err.contains("-0.00") && !err.contains("GPU per substep"), "{err}");
    assert_eq!(j["summary"]["mean_iterations"].as_f64(), Some(0.0));
    let mean = j["summary"]["mean_iterations"].to_string();
    assert_eq!(mean, "0.0", "+0, not -0: {}", j["summary"]);
    // One frame has no interval to time: no per-substep time at all.
    assert!(j["summary"].get("ms_per_substep_median").is_none(), "{}", j["summary"]);

    let many = Scratch::new("reports-many");
    let (j, err) = render(&many, &["--frames", "6", "--size", "32", "--vtk", "--no-png"]);
    let last = err.lines().last().unwrap_or_default();
    assert!(last.starts_with("wrote 6 frames of 256 particles"), "{err}");
    assert!(last.contains("(VTK files and run.json in "), "--no-png writes no PNG: {err}");
    let clock = j["summary"]["ms_per_substep_clock"].as_str().unwrap();
    let ms = j["summary"]["ms_per_substep_median"].as_f64().unwrap();
    assert!(ms > 0.0, "{}", j["summary"]);
    let cpu = j["adapter"].as_str().unwrap().contains("Cpu");
    if cpu {
        assert_eq!(clock, "wall", "a CPU adapter's timestamps are not GPU time: {}", j["summary"]);
        assert!(last.contains("ms wall time per substep (median)"), "{err}");
        assert!(j["frames"].as_array().unwrap().iter().all(|f| f.get("gpu_ms").is_none()));
    }
    let walls: Vec<Option<f64>> = j["frames"].as_array().unwrap().iter().map(|f| f["wall_ms"].as_f64()).collect();
    assert_eq!(walls[0], None, "frame 0 has no interval");
    assert_eq!(walls[walls.len() - 1], None, "the flushed last frame has none");
    assert!(walls[1..walls.len() - 1].iter().all(|w| w.is_some_and(|w| w > 0.0)), "{walls:?}");
}

#[test]
fn run_json_names_every_argument_and_null_where_the_program_chose() {
    let dir = Scratch::new("reports-arguments");
    let (j, _) = render(&dir, &["--frames", "1", "--size", "32", "-q"]);
    let args = j["arguments"].as_object().unwrap();
    for key in ["dt", "range", "backend", "adapter"] {
        assert_eq!(args.get(key), Some(&Value::Null), "{key}: {args:?}");
    }
    assert_eq!(args["particles"], "256");
    assert_eq!(args["fps"], "60");
    // The record reads back as a scene (the nulls are skipped).
    let again = Scratch::new("reports-arguments-again");
    let scene = dir.path().join("run.json");
    let (k, _) = render(&again, &["--scene", scene.to_str().unwrap(), "-q"]);
    assert_eq!(k["arguments"], j["arguments"]);
}

#[test]
fn validate_names_the_remedy_as_its_flag_and_writes_zero_iterations_at_t0() {
    let dir = Scratch::new("reports-validate");
    let o = run(&["validate", "--particles", "256", "--duration", "0.05", "--out", dir.arg()]);
    let err = stderr(&o);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("remedy remesh") && !err.contains("Remesh"), "{err}");
    let csv = std::fs::read_to_string(dir.path().join("metrics.csv")).unwrap();
    let t0 = csv.lines().nth(1).unwrap();
    assert!(t0.ends_with(",0.000") && !t0.contains("-0."), "t = 0 row: {t0}");
    let j = read_json(&dir.path().join("validate.json"));
    assert_eq!(j["status"], "complete");
    assert_eq!(j["summary"]["particles"], 256);
}

#[test]
fn validate_refuses_a_duration_it_cannot_finish() {
    let dir = Scratch::new("reports-duration");
    let o = run(&["validate", "--particles", "256", "--duration", "1e9", "--out", dir.arg()]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.starts_with("error: --duration 1000000000 needs 60000000000 samples"), "{err}");
    assert!(err.contains("at most 100000") && err.contains("--duration ≤ 1667"), "{err}");
    assert!(!dir.path().exists(), "nothing is written for a refused run");
}

#[cfg(target_os = "linux")]
#[test]
fn bench_refuses_an_unwritable_out_folder_before_measuring() {
    // /proc takes no new folders, also for root (whom a read-only mode would not stop).
    let o = run(&["bench", "--quick", "--out", "/proc/iisph-bench"]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.starts_with("error: cannot create --out /proc/iisph-bench"), "{err}");
    assert!(o.stdout.is_empty(), "nothing measured: {}", String::from_utf8_lossy(&o.stdout));
}

#[test]
fn small_frames_have_no_overlay_and_say_so() {
    let (with, without) = (Scratch::new("reports-overlay"), Scratch::new("reports-no-overlay"));
    let (j, err) = render(&with, &["--frames", "1", "--size", "64"]);
    assert!(err.contains("note: frames below 128² pixels get no overlay"), "{err}");
    assert_eq!(j["render"]["overlay"], false, "run.json records what the frames hold");
    render(&without, &["--frames", "1", "--size", "64", "--no-overlay", "-q"]);
    let frame = |d: &Scratch| std::fs::read(d.path().join("frame_00000.png")).unwrap();
    assert_eq!(frame(&with), frame(&without), "a 64² frame is the same with and without the overlay flag");
}

#[test]
fn a_uniform_field_gets_a_range_not_a_point_and_vtk_carries_the_vorticity() {
    let dir = Scratch::new("reports-range");
    // Frame 0's pressure is zero everywhere (the solver has not run).
    let (j, _) = render(&dir, &["--frames", "1", "--size", "32", "--color-by", "pressure", "--range", "auto", "-q"]);
    assert_eq!(j["frames"][0]["color_range"], serde_json::json!([-1.0, 1.0]), "{}", j["frames"][0]);

    let vtk = Scratch::new("reports-vorticity");
    render(&vtk, &["--frames", "1", "--size", "32", "--color-by", "vorticity", "--vtk", "-q"]);
    let text = std::fs::read_to_string(vtk.path().join("frame_00000.vtu")).unwrap();
    let at = text.find("Name=\"vorticity\"").expect("a vorticity array");
    let values: Vec<f64> = text[at..]
        .split_once('>')
        .and_then(|(_, rest)| rest.split_once("</DataArray>"))
        .map(|(body, _)| body.split_whitespace().map(|v| v.parse().unwrap()).collect())
        .unwrap();
    assert_eq!(values.len(), 256);
    // Taylor–Green's ω = 2 sin x sin y: extremes near ±2 on the lattice.
    let max = values.iter().copied().fold(0.0, f64::max);
    assert!((1.5..2.2).contains(&max), "max vorticity {max}");

    let speed = Scratch::new("reports-no-vorticity");
    render(&speed, &["--frames", "1", "--size", "32", "--vtk", "-q"]);
    let text = std::fs::read_to_string(speed.path().join("frame_00000.vtu")).unwrap();
    assert!(!text.contains("Name=\"vorticity\""));
}

#[test]
fn a_closed_stderr_ends_no_run() {
    let dir = Scratch::new("reports-closed-pipe");
    let mut child = iisph()
        .args(["render", "--particles", "256", "--frames", "4", "--size", "32", "--out", dir.arg()])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Read the first bytes, as `| head -c 10` does, then close both pipes.
    let mut first = [0u8; 10];
    child.stderr.take().unwrap().read_exact(&mut first).unwrap();
    drop(child.stdout.take());
    let status = child.wait().unwrap();
    assert!(status.success(), "exit {status} with stderr closed");
    assert_eq!(read_json(&dir.path().join("run.json"))["status"], "complete");
    assert!(dir.path().join("frame_00003.png").is_file());
}
