//! Reliability of `iisph render`, mostly through the binary: every bad input
//! not covered by tests/cli.rs is refused with exit code 2 and nothing written; a forced
//! blow-up (`--unsafe-dt`) stops at the first failed substep, keeps the earlier frames and
//! writes status "failed"; SIGINT/SIGTERM mid-run finish the frame in flight, exit 130
//! and leave whole frames and status "interrupted"; a write fault (a folder in the way of
//! a frame, the run folder removed) stops the run with the path and the OS error; a lost
//! device is an error, not a panic. `validate` likewise: a blow-up stops it at the failed
//! frame with the rows before it kept and validate.json's `blow_up`, SIGINT with the rows
//! so far and status "interrupted". The soak (10⁵ substeps, `#[ignore]`) is run with
//!
//! ```text
//! cargo test --release --test reliability -- --ignored --nocapture soak
//! ```
//!
//! (IISPH_SOAK_SUBSTEPS, IISPH_SOAK_PARTICLES and IISPH_SOAK_SOURCE_MEAN=remove change it).

mod common;
use common::{assert_refused, iisph, run, run_in, stderr, Scratch};

use std::path::Path;
use std::process::{Child, Output, Stdio};
use std::time::{Duration, Instant};

use iisph::app::frame_loop::{FrameError, FrameLoop};
use iisph::config::{SimConfig, SimInput, SourceMean};
use iisph::gpu::{Gpu, GpuOptions};
use iisph::scene::initial::initial_state;
use iisph::sim::Simulation;
use serde_json::Value;

// ---- helpers (as in tests/cli.rs) ----

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    v.sort();
    v
}

fn run_json(dir: &Path) -> Value {
    let text = std::fs::read_to_string(dir.join("run.json")).expect("run.json");
    serde_json::from_str(&text).expect("run.json is JSON")
}

/// The frames run.json lists are exactly frames 0..n, each on disk and decodable at
/// `size`², and the folder holds nothing else but run.json and `extra` (no temporaries).
/// Returns n.
fn check_kept_frames(dir: &Path, size: u32, extra: &[&str]) -> u32 {
    let j = run_json(dir);
    let listed: Vec<u32> =
        j["frames"].as_array().unwrap().iter().map(|f| f["index"].as_u64().unwrap() as u32).collect();
    let n = listed.len() as u32;
    assert_eq!(listed, (0..n).collect::<Vec<_>>(), "listed frames are 0, 1, …: {listed:?}");
    assert_eq!(j["summary"]["frames_written"], n);
    if n > 0 {
        assert_eq!(j["last_complete_frame"], n - 1);
    }
    let mut want: Vec<String> = (0..n).map(|k| format!("frame_{k:05}.png")).collect();
    want.push("run.json".into());
    want.extend(extra.iter().map(|s| s.to_string()));
    want.sort();
    assert_eq!(names(dir), want, "exactly the listed frames and run.json, no temporaries");
    for k in 0..n {
        let img = image::open(dir.join(format!("frame_{k:05}.png")))
            .unwrap_or_else(|e| panic!("frame {k} does not decode: {e}"))
            .to_rgba8();
        assert_eq!(img.dimensions(), (size, size), "frame {k}");
    }
    n
}

// ---- bad input ----

#[test]
fn every_bad_parameter_is_refused_before_any_file() {
    let cases: &[(&str, &[&str], &[&str])] = &[
        ("particles63", &["--particles", "63"], &["'63' for '--particles", "from 64"]),
        ("particles-neg", &["--particles=-5"], &["'-5' for '--particles"]),
        ("particles-text", &["--particles", "many"], &["'many' for '--particles"]),
        ("particles-u32", &["--particles", "4294967295"], &["4294967295", "65536×65536", "32-bit"]),
        ("substeps0", &["--substeps", "0"], &["'0' for '--substeps", "from 1"]),
        ("maxit1", &["--max-iterations", "1"], &["'1' for '--max-iterations", "from 2"]),
        ("dt0", &["--dt", "0"], &["'0' for '--dt", "finite number > 0"]),
        ("dt-neg", &["--dt=-0.01"], &["'-0.01' for '--dt", "finite number > 0"]),
        ("dt-neg-space", &["--dt", "-0.01"], &["'-0.01' for '--dt", "finite number > 0"]),
        ("dt-nan", &["--dt", "NaN"], &["'NaN' for '--dt", "finite number > 0"]),
        ("dt-inf", &["--dt", "inf"], &["'inf' for '--dt", "finite number > 0"]),
        ("tol-nan", &["--tolerance", "NaN"], &["'NaN' for '--tolerance"]),
        ("tol-neg", &["--tolerance=-1e-3"], &["'-1e-3' for '--tolerance"]),
        ("visc-nan", &["--viscosity", "NaN"], &["'NaN' for '--viscosity", "finite"]),
        ("visc-inf", &["--viscosity", "inf"], &["'inf' for '--viscosity", "finite"]),
        ("warm-start", &["--warm-start", "1.5"], &["'1.5' for '--warm-start", "from 0 to 1"]),
        ("frames-neg", &["--frames=-1"], &["'-1' for '--frames"]),
        ("size-text", &["--size", "big"], &["'big' for '--size"]),
        ("backend", &["--backend", "opencl"], &["opencl", "vulkan"]),
        ("source-mean", &["--source-mean", "drop"], &["drop", "keep"]),
        ("unsafe-alone", &["--unsafe-dt"], &["--dt"]),
    ];
    for (test, args, needles) in cases {
        let mut all = vec!["--particles", "400"];
        if !args.iter().any(|a| a.starts_with("--particles")) {
            all.extend_from_slice(args);
        } else {
            all = args.to_vec();
        }
        assert_refused(test, &all, needles);
    }
}

#[test]
fn out_below_a_regular_file_is_refused() {
    let base = Scratch::new("below-file");
    std::fs::create_dir_all(base.path()).unwrap();
    let file = base.path().join("plain");
    std::fs::write(&file, "data\n").unwrap();
    for out in [file.join("run"), file.join("a/b/run")] {
        let out = out.to_str().unwrap().to_string();
        let o = run(&["render", "--particles", "400", "--frames", "2", "--size", "16", "--out", &out, "-q"]);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.starts_with("error: cannot create --out"), "{err}");
        assert!(err.contains(&format!("{} is not a folder", file.display())), "{err}");
    }
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "data\n");
    assert_eq!(names(base.path()), ["plain"]);
}

#[cfg(target_os = "linux")]
#[test]
fn out_that_cannot_be_created_is_refused_before_the_gpu_opens() {
    // Even root cannot create folders in /proc/self. Refused before the adapter is
    // opened: a bogus --adapter would otherwise be the error.
    let out = format!("/proc/self/iisph-{}", std::process::id());
    let o = run(&["render", "--particles", "400", "--adapter", "no-such-gpu", "--out", &out, "-q"]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.starts_with(&format!("error: cannot create --out {out}")) && err.contains("os error"), "{err}");
}

#[test]
fn refusals_without_out_create_no_default_folder() {
    let cwd = Scratch::new("no-default-out");
    std::fs::create_dir_all(cwd.path()).unwrap();
    for args in [
        &["render", "--frames", "0", "-q"][..],
        &["render", "--particles", "400", "--adapter", "no-such-gpu", "-q"],
        &["render", "--particles", "400", "--size", "1000000", "-q"],
        &["render", "--particles", "2000000000", "-q"],
    ] {
        let o = run_in(Some(cwd.path()), args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(names(cwd.path()).is_empty(), "{args:?} left {:?}", names(cwd.path()));
    }
}

#[test]
fn an_existing_empty_out_stays_empty_when_the_adapter_refuses() {
    let dir = Scratch::new("empty-kept");
    std::fs::create_dir_all(dir.path()).unwrap();
    let o = run(&["render", "--particles", "400", "--size", "1000000", "--out", dir.arg(), "-q"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(dir.path().is_dir() && names(dir.path()).is_empty(), "{:?}", names(dir.path()));
}

#[test]
fn the_particle_limit_message_states_the_adapters_limit() {
    common::setup_env();
    let gpu = &common::gpu();
    let (max, why) = iisph::app::frame_loop::max_particles(&gpu.limits);
    let err = assert_refused("limit", &["--particles", "2000000000"], &["at most "]);
    let stated: u64 = err.split("at most ").nth(1).unwrap().split(' ').next().unwrap().parse().unwrap();
    assert_eq!(stated, max, "{err}");
    assert!(err.contains(&why), "the message names the deciding limit ({why}): {err}");
    // The suggested count fits, and is the largest lattice that does.
    let side = (max as f64).sqrt().floor() as u64;
    assert!(err.contains(&format!("--particles {})", side * side)), "{err}");
    assert!(side * side <= max && (side + 1) * (side + 1) > max);
    let cfg = SimConfig::new(&SimInput { particles: (side * side) as u32, ..Default::default() }).unwrap();
    assert_eq!(cfg.count as u64, side * side);
}

// ---- blow-up ----

#[test]
fn forced_blow_up_keeps_the_earlier_frames_and_writes_status_failed() {
    // 400 particles: the stable limit is dt ≈ 0.1; 0.6 with one substep per frame lasts a
    // few frames (frame 3 on lavapipe), then the density error runs away.
    let dir = Scratch::new("blowup");
    let args = [
        "render",
        "--particles",
        "400",
        "--frames",
        "40",
        "--size",
        "32",
        "--substeps",
        "1",
        "--dt",
        "0.6",
        "--unsafe-dt",
        "--out",
        dir.arg(),
    ];
    let o = run(&args);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("--unsafe-dt: dt = 0.6 exceeds"), "the note says dt is unsafe: {err}");
    assert!(err.contains("error: the simulation blew up at frame "), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    let j = run_json(dir.path());
    assert_eq!(j["status"], "failed", "{j:#}");
    assert!(j["parameters"]["dt_note"].as_str().unwrap().contains("--unsafe-dt"));
    let b = &j["blow_up"];
    let frame = b["frame"].as_u64().unwrap() as u32;
    assert!(frame >= 1, "{b}");
    assert_eq!(b["substep"], 1);
    assert_eq!(b["run_substep"], frame);
    assert!(["density_error", "position", "velocity", "pressure", "density"].contains(&b["quantity"].as_str().unwrap()));
    let error = j["error"].as_str().unwrap();
    assert!(error.contains(&format!("frame {frame}, substep 1 of 1")), "{error}");
    assert!(err.contains(error), "stderr and run.json give the same reason");
    let kept = check_kept_frames(dir.path(), 32, &[]);
    assert_eq!(kept, frame, "frames 0 … {} are kept, the failed frame is not", frame - 1);
    eprintln!("blew up at frame {frame}: {error}");
}

#[test]
fn non_finite_state_is_caught_on_the_gpu() {
    let dir = Scratch::new("nonfinite");
    let o = run(&[
        "render",
        "--particles",
        "400",
        "--frames",
        "3",
        "--size",
        "16",
        "--substeps",
        "2",
        "--dt",
        "1e20",
        "--unsafe-dt",
        "--out",
        dir.arg(),
        "-q",
    ]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("blew up at frame 1, substep 1 of 2")
            && err.contains("non-finite position in 400 of 400 particles"),
        "{err}"
    );
    let j = run_json(dir.path());
    assert_eq!(j["status"], "failed");
    assert_eq!(j["blow_up"]["quantity"], "position");
    assert_eq!(check_kept_frames(dir.path(), 16, &[]), 1);
}

// ---- interruption ----

/// Starts `iisph ARGS` and waits (at most two minutes) until `path` exists.
fn spawn_until(args: &[&str], path: &Path) -> Child {
    let child = iisph().args(args).stdout(Stdio::null()).stderr(Stdio::piped()).spawn().expect("cannot start iisph");
    let start = Instant::now();
    while !path.exists() {
        assert!(start.elapsed() < Duration::from_secs(120), "{} never appeared", path.display());
        std::thread::sleep(Duration::from_millis(20));
    }
    child
}

/// Starts a long run into `dir` and waits until frame `after` exists.
fn start_long_run(dir: &Scratch, after: u32) -> Child {
    let args = ["render", "--particles", "400", "--frames", "100000", "--size", "64", "--out", dir.arg(), "-q"];
    spawn_until(&args, &dir.path().join(format!("frame_{after:05}.png")))
}

/// Waits for `child` (at most two minutes), returning its output.
fn wait(mut child: Child) -> Output {
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > Duration::from_secs(120) {
            let _ = child.kill();
            panic!("iisph did not stop within two minutes");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let out = child.wait_with_output().unwrap();
    eprintln!("exit: {}\nstderr: {}", out.status, stderr(&out).trim_end());
    out
}

#[cfg(unix)]
fn interrupt_mid_run(test: &str, signal: i32) {
    let dir = Scratch::new(test);
    let child = start_long_run(&dir, 3);
    common::send_signal(child.id(), signal);
    let out = wait(child);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(130), "{err}");
    assert!(err.contains("interrupted: ") && err.contains("run.json says \"interrupted\""), "{err}");
    assert!(!err.contains("error: ") && !err.contains("panicked"), "{err}");
    let j = run_json(dir.path());
    assert_eq!(j["status"], "interrupted", "{j:#}");
    let kept = check_kept_frames(dir.path(), 64, &[]);
    assert!(kept >= 4, "frames 0–3 existed before the signal; {kept} kept");
    assert!(kept < 100_000);
    for f in j["frames"].as_array().unwrap().iter().skip(1) {
        assert_eq!(f["substeps"].as_array().unwrap().len(), 5, "every kept frame has its statistics");
    }
}

#[cfg(unix)]
#[test]
fn sigint_finishes_the_frame_writes_interrupted_and_exits_130() {
    interrupt_mid_run("sigint", libc::SIGINT);
}

#[cfg(unix)]
#[test]
fn sigterm_is_an_interruption_too() {
    interrupt_mid_run("sigterm", libc::SIGTERM);
}

#[test]
fn validate_stops_at_a_blow_up_with_the_rows_before_it() {
    let dir = Scratch::new("validate-blowup");
    let args = [
        "validate",
        "--particles",
        "400",
        "--substeps",
        "1",
        "--dt",
        "0.6",
        "--unsafe-dt",
        "--duration",
        "24",
        "--out",
        dir.arg(),
        "-q",
    ];
    let o = run(&args);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("the simulation blew up at frame "), "{err}");
    let j: Value = serde_json::from_str(&std::fs::read_to_string(dir.path().join("validate.json")).unwrap()).unwrap();
    assert_eq!(j["status"], "failed", "{j:#}");
    let frame = j["blow_up"]["frame"].as_u64().unwrap();
    assert!((1..40).contains(&frame), "{j:#}");
    let csv = std::fs::read_to_string(dir.path().join("metrics.csv")).unwrap();
    // The header, t = 0 and frames 1 … frame − 1: the failed frame is not sampled.
    assert_eq!(csv.lines().count() as u64, 1 + frame, "{csv}");
    assert!(csv.lines().skip(1).all(|l| l.split(',').all(|v| v.parse::<f64>().unwrap().is_finite())), "{csv}");
}

#[cfg(unix)]
#[test]
fn sigint_stops_validate_with_the_rows_so_far_and_exits_130() {
    let dir = Scratch::new("validate-sigint");
    let (child, json) = start_long_validate(&dir);
    common::send_signal(child.id(), libc::SIGINT);
    let out = wait(child);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(130), "{err}");
    assert!(err.contains("interrupted after the sample at t = "), "{err}");
    assert!(!err.contains("error: ") && !err.contains("panicked"), "{err}");
    let j: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(j["status"], "interrupted", "{j:#}");
    let csv = std::fs::read_to_string(dir.path().join("metrics.csv")).unwrap();
    assert!(csv.lines().count() >= 3, "t = 0 and at least one frame were sampled: {csv}");
    assert_summary_of_rows(&j, &csv);
}

/// Starts a long `validate` into `dir` and lets it sample a while (validate.json says
/// "running" once the sampling starts); returns the child and validate.json's path.
#[cfg(unix)]
fn start_long_validate(dir: &Scratch) -> (Child, std::path::PathBuf) {
    let json = dir.path().join("validate.json");
    let child = spawn_until(&["validate", "--particles", "400", "--duration", "1000", "--out", dir.arg(), "-q"], &json);
    std::thread::sleep(Duration::from_millis(1500));
    (child, json)
}

/// validate.json's summary covers exactly metrics.csv's rows.
fn assert_summary_of_rows(j: &Value, csv: &str) {
    let last_t: f64 = csv.lines().last().unwrap().split(',').next().unwrap().parse().unwrap();
    let t_end = j["summary"]["t_end"].as_f64().unwrap_or_else(|| panic!("a summary of the samples so far: {j:#}"));
    assert!((t_end - last_t).abs() < 1e-5, "summary to t = {t_end}, rows to {last_t}");
}

/// Sends SIGINT to `child`, waits until it has said that it is finishing the frame in
/// flight (the first signal delivered and counted: two signals that arrive before the
/// process next runs merge into one), sends the second, and waits for it to exit (at
/// most two minutes); its output.
#[cfg(unix)]
fn interrupt_twice(mut child: Child) -> Output {
    use std::io::Read;
    let mut pipe = child.stderr.take().unwrap();
    let (said, heard) = std::sync::mpsc::channel();
    let reader = std::thread::spawn(move || {
        let (mut all, mut buf) = (Vec::new(), [0u8; 4096]);
        while let Ok(n @ 1..) = pipe.read(&mut buf) {
            all.extend_from_slice(&buf[..n]);
            if String::from_utf8_lossy(&all).contains("finishing the frame in flight") {
                let _ = said.send(());
            }
        }
        all
    });
    common::send_signal(child.id(), libc::SIGINT);
    heard.recv_timeout(Duration::from_secs(60)).expect("the first SIGINT was never acknowledged");
    common::send_signal(child.id(), libc::SIGINT);
    let start = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if start.elapsed() > Duration::from_secs(120) {
            let _ = child.kill();
            panic!("iisph did not stop within two minutes");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let out = Output { status, stdout: Vec::new(), stderr: reader.join().unwrap() };
    eprintln!("exit: {}\nstderr: {}", out.status, stderr(&out).trim_end());
    out
}

#[cfg(unix)]
#[test]
fn a_second_sigint_exits_at_once_with_run_json_interrupted() {
    let dir = Scratch::new("sigint-twice");
    // Frames long enough (many particles, large PNG and video frames, VTK files) that the
    // second signal, sent once the first is acknowledged, arrives while the first one's
    // frame is still being finished.
    let video = std::env::temp_dir().join(format!("iisph-test-{}-sigint-twice.mp4", std::process::id()));
    let args = [
        "render",
        "--particles",
        "20000",
        "--frames",
        "100000",
        "--size",
        "768",
        "--vtk",
        "--video",
        video.to_str().unwrap(),
        "--out",
        dir.arg(),
        "-q",
    ];
    let child = spawn_until(&args, &dir.path().join("frame_00003.png"));
    let out = interrupt_twice(child);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(130), "{err}");
    assert!(err.contains("interrupted again: exiting now"), "{err}");
    let tmp = video.with_file_name(format!(".{}.tmp", video.file_name().unwrap().to_string_lossy()));
    assert!(!video.exists() && !tmp.exists(), "the unclosed video leaves neither FILE nor its temporary");
    let j = run_json(dir.path());
    assert_eq!(j["status"], "interrupted", "never left at running: {j:#}");
    let frames = j["frames"].as_array().unwrap();
    assert!(frames.len() >= 4, "{j:#}");
    for f in frames {
        let png = dir.path().join(f["file"].as_str().unwrap());
        assert!(png.is_file(), "run.json lists {} which is on disk", png.display());
    }
}

#[cfg(unix)]
#[test]
fn a_second_sigint_leaves_validate_json_interrupted_with_its_summary() {
    let dir = Scratch::new("validate-sigint-twice");
    let (child, json) = start_long_validate(&dir);
    let out = interrupt_twice(child);
    assert_eq!(out.status.code(), Some(130), "{}", stderr(&out));
    let j: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(j["status"], "interrupted", "{j:#}");
    let csv = std::fs::read_to_string(dir.path().join("metrics.csv")).unwrap();
    assert!(csv.lines().count() >= 3, "{csv}");
    assert_summary_of_rows(&j, &csv);
}

#[cfg(unix)]
#[test]
fn sigint_stops_figures_keeping_what_the_finished_runs_make() {
    use std::io::{BufRead, BufReader};
    let dir = Scratch::new("figures-sigint");
    let mut child = iisph()
        .args(["figures", "--quick", "--out", dir.arg()])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("cannot start iisph");
    // Signal once the second run has started (the first is finished).
    let mut lines = BufReader::new(child.stderr.take().unwrap()).lines();
    let mut seen = String::new();
    for line in lines.by_ref() {
        let line = line.unwrap();
        seen.push_str(&line);
        seen.push('\n');
        if line.starts_with("[2/") {
            break;
        }
    }
    assert!(seen.contains("[2/"), "figures never started its second run: {seen}");
    common::send_signal(child.id(), libc::SIGINT);
    let rest: Vec<String> = lines.map_while(Result::ok).collect();
    let code = child.wait().unwrap().code();
    let err = seen + &rest.join("\n");
    assert_eq!(code, Some(130), "{err}");
    assert!(err.contains("interrupted during run 2 of 6"), "{err}");
    assert!(err.contains("not made: fig2_evolution.png, fig3_resolution.png"), "{err}");
    let csv = std::fs::read_to_string(dir.path().join("fig4_rmse.csv")).expect("fig4 of the finished run");
    assert_eq!(csv.lines().next().unwrap().split(',').count(), 2, "t and the one finished run: {csv}");
    assert!(dir.path().join("fig4_rmse.png").is_file());
    assert!(!dir.path().join("fig2_evolution.png").exists() && !dir.path().join("fig3_resolution.png").exists());
}

// ---- I/O faults ----

#[test]
fn a_frame_that_cannot_be_written_stops_the_run_with_the_path_and_os_error() {
    // A folder (with a file in it) where frame 3 should go: --force leaves folders alone,
    // and the rename of frame 3 onto it fails.
    let dir = Scratch::new("blocked-frame");
    std::fs::create_dir_all(dir.path().join("frame_00003.png")).unwrap();
    std::fs::write(dir.path().join("frame_00003.png/keep"), "x").unwrap();
    let o =
        run(&["render", "--particles", "400", "--frames", "8", "--size", "32", "--out", dir.arg(), "--force", "-q"]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    let blocked = dir.path().join("frame_00003.png").display().to_string();
    assert!(err.starts_with("error: ") && err.contains(&blocked) && err.contains("os error"), "{err}");
    let j = run_json(dir.path());
    assert_eq!(j["status"], "failed");
    let error = j["error"].as_str().unwrap();
    assert!(error.contains(&blocked) && error.contains("os error"), "{error}");
    // Frames 0–2 are whole; frames after 3 may have been written by another worker
    // before the failure was seen: whatever is listed is on disk, and nothing else.
    let j = run_json(dir.path());
    let listed: Vec<u64> = j["frames"].as_array().unwrap().iter().map(|f| f["index"].as_u64().unwrap()).collect();
    assert!(listed.starts_with(&[0, 1, 2]) && !listed.contains(&3), "{listed:?}");
    let mut want: Vec<String> = listed.iter().map(|k| format!("frame_{k:05}.png")).collect();
    want.extend(["frame_00003.png".to_string(), "run.json".to_string()]);
    want.sort();
    assert_eq!(names(dir.path()), want, "no temporaries");
    for k in listed {
        image::open(dir.path().join(format!("frame_{k:05}.png"))).expect("a kept frame decodes");
    }
}

#[test]
fn removing_the_folder_mid_run_stops_it_with_the_path_and_os_error() {
    let dir = Scratch::new("removed");
    let child = start_long_run(&dir, 2);
    let start = Instant::now();
    // The run keeps writing while we remove: retry until the folder is gone.
    while dir.path().exists() {
        let _ = std::fs::remove_dir_all(dir.path());
        assert!(start.elapsed() < Duration::from_secs(30), "cannot remove {}", dir.path().display());
    }
    let out = wait(child);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.starts_with("error: ") && err.contains(dir.arg()) && err.contains("os error"), "{err}");
    assert!(err.contains("run.json could not be updated"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}

// ---- lost device ----

#[test]
fn a_lost_device_is_an_error_not_a_panic() {
    common::setup_env();
    let gpu = Gpu::new(&GpuOptions::default()).expect("an adapter");
    let cfg = SimConfig::new(&SimInput { particles: 256, ..Default::default() }).unwrap();
    let (x, v) = initial_state(&cfg);
    let mut sim = Simulation::new(&gpu, &cfg, &x, &v);
    let mut frames = FrameLoop::new(&gpu, &cfg);
    assert!(frames.advance(&gpu, &mut sim, 0, |_, _| {}).unwrap().is_none());
    let stats = frames.advance(&gpu, &mut sim, 1, |_, _| {}).unwrap().expect("frame 1 has statistics");
    assert_eq!(stats.substeps.len(), 5);
    assert_eq!(stats.health.len(), 5);
    gpu.device.destroy();
    let err = match frames.advance(&gpu, &mut sim, 2, |_, _| {}) {
        Err(FrameError::Gpu(e)) => format!("{e:#}"),
        Err(e) => panic!("expected a GPU error, got {e}"),
        Ok(_) => panic!("a frame on a destroyed device succeeded"),
    };
    eprintln!("lost device: {err}");
    assert!(err.to_lowercase().contains("lost") || err.to_lowercase().contains("destroyed"), "{err}");
}

// ---- soak ----

fn env_or<T: std::str::FromStr>(name: &str, default: T) -> T {
    std::env::var(name).ok().and_then(|v| v.parse().ok()).unwrap_or(default)
}

/// 10⁵ substeps of a small Taylor–Green box: every substep's average density error under
/// the tolerance, everything finite, and the total momentum at zero to round-off.
#[test]
#[ignore = "long: about half an hour on lavapipe; run with --ignored"]
fn soak_100k_substeps() {
    common::setup_env();
    let substeps: u64 = env_or("IISPH_SOAK_SUBSTEPS", 100_000);
    let particles: u32 = env_or("IISPH_SOAK_PARTICLES", 256);
    let source_mean = if std::env::var("IISPH_SOAK_SOURCE_MEAN").as_deref() == Ok("remove") {
        SourceMean::Remove
    } else {
        SourceMean::Keep
    };
    let per_frame = 50;
    let input = SimInput { particles, substeps: per_frame, source_mean, ..Default::default() };
    let cfg = SimConfig::new(&input).unwrap();
    let gpu = &common::gpu();
    let (x, v) = initial_state(&cfg);
    let mut sim = Simulation::new(gpu, &cfg, &x, &v);
    let mut frames = FrameLoop::new(gpu, &cfg);
    // Momentum scale: Σ m |v| at t = 0 (the exact total momentum is 0).
    let scale: f64 = v.iter().map(|v| cfg.mass * (v[0] as f64).hypot(v[1] as f64)).sum();
    let initial: [f64; 2] = [0, 1].map(|d| v.iter().map(|v| cfg.mass * v[d] as f64).sum());
    let tol = cfg.tolerance as f32;
    let (mut over, mut first_over, mut worst, mut worst_at) = (0u64, None, 0f32, 0u64);
    let (mut max_p, mut max_p_at, mut iterations, mut capped) = (0f64, 0u64, 0u64, 0u64);
    let mut last_kinetic = 0.0;
    let start = Instant::now();
    let frames_needed = substeps.div_ceil(per_frame as u64) as u32;
    let mut done = 0u64;
    for k in 1..=frames_needed {
        let stats = match frames.advance(gpu, &mut sim, k, |_, _| {}) {
            Ok(s) => s.unwrap(),
            Err(e) => panic!("after {done} substeps: {e}"),
        };
        for (s, h) in stats.substeps.iter().zip(&stats.health) {
            done += 1;
            iterations += s.iterations as u64;
            capped += u64::from(s.iterations >= cfg.max_iterations);
            if s.avg_density_error >= tol {
                over += 1;
                first_over.get_or_insert((done, s.avg_density_error, s.iterations));
            }
            if s.avg_density_error > worst {
                (worst, worst_at) = (s.avg_density_error, done);
            }
            let p = (h.momentum[0] as f64).hypot(h.momentum[1] as f64);
            if p > max_p {
                (max_p, max_p_at) = (p, done);
            }
            last_kinetic = h.kinetic as f64;
        }
        if k % 200 == 0 {
            eprintln!(
                "{done} substeps (t = {:.1}), {:.0} s: worst avg density error {:.3e} at {worst_at}, {over} over the \
                 tolerance, max |P| / Σm|v|₀ = {:.2e}, kinetic energy {last_kinetic:.3e}",
                done as f64 * cfg.dt,
                start.elapsed().as_secs_f64(),
                worst,
                max_p / scale
            );
        }
    }
    let summary = format!(
        "soak: {particles} requested, {} particles, {done} substeps (t = {:.2}), source mean {source_mean:?}, {:.0} s on \
         {}: mean {:.2} Jacobi iterations, {capped} substeps at the cap; worst average density error {:.4e} at substep \
         {worst_at}; {over} substeps at or over the tolerance {tol:e} (first: {first_over:?}); initial |P| = {:.2e}; \
         max |Σ m v| = {max_p:.3e} at substep {max_p_at} = {:.2e} of Σ m|v|₀ = {scale:.3}; final kinetic energy {last_kinetic:.3e}",
        cfg.count,
        done as f64 * cfg.dt,
        start.elapsed().as_secs_f64(),
        gpu.adapter_description(),
        iterations as f64 / done as f64,
        worst,
        initial[0].hypot(initial[1]),
        max_p / scale,
    );
    eprintln!("{summary}");
    assert!(done >= substeps);
    // Round-off: f32 sums of ~10² terms of |m v| ≲ 0.1 over 10⁵ steps.
    assert!(max_p <= 1e-4 * scale, "total momentum drifted: {summary}");
    assert_eq!(over, 0, "average density error reached the tolerance: {summary}");
}
