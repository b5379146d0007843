//! The `iisph` binary end to end: bad input is refused with exit code 2 and a clear
//! message before anything is written, `--help` documents defaults and units, and short
//! runs (Vulkan or the default adapter, and the GL fallback) write decodable frames and a
//! complete run.json, with `--force` replacing only an earlier run's files.

mod common;
use common::{assert_refused, run, stderr, Scratch};

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use iisph::config::{SimConfig, SimInput};
use serde_json::Value;

/// Every file and folder under `dir` with its contents (None for folders).
fn snapshot(dir: &Path) -> BTreeMap<PathBuf, Option<Vec<u8>>> {
    let mut all = BTreeMap::new();
    let mut todo = vec![dir.to_path_buf()];
    while let Some(d) = todo.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let path = entry.unwrap().path();
            let rel = path.strip_prefix(dir).unwrap().to_path_buf();
            if path.is_dir() {
                all.insert(rel, None);
                todo.push(path);
            } else {
                all.insert(rel, Some(std::fs::read(&path).unwrap()));
            }
        }
    }
    all
}

/// The names in `dir`, sorted.
fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    v.sort();
    v
}

#[test]
fn too_few_particles_are_refused() {
    assert_refused("particles0", &["--particles", "0"], &["'0' for '--particles", "from 64", "8×8 lattice"]);
    // A negative count names the flag (not "unexpected argument").
    assert_refused("particles-neg", &["--particles", "-5"], &["'-5' for '--particles", "whole number"]);
}

#[test]
fn unstable_dt_is_refused_with_the_largest_stable_dt() {
    let err = assert_refused("dt1", &["--dt", "1.0"], &["--dt", "largest stable dt is "]);
    // The limit in the message is the one the program would use for the default run.
    let text = err.split("largest stable dt is ").nth(1).unwrap().trim();
    let stated: f64 = text.parse().unwrap_or_else(|_| panic!("no number after \"largest stable dt is\": {err}"));
    let dt_max = SimConfig::new(&SimInput::default()).unwrap().dt_max;
    assert!((stated - dt_max).abs() <= 1e-6 * dt_max, "message says {stated}, the limit is {dt_max}");
    assert!(stated < 1.0);
}

#[test]
fn zero_frames_are_refused() {
    assert_refused("frames0", &["--frames", "0"], &["'0' for '--frames", "from 1"]);
}

#[test]
fn zero_size_is_refused() {
    assert_refused("size0", &["--size", "0"], &["'0' for '--size", "from 1"]);
    // Beyond u32: the range says 0 is not allowed either.
    assert_refused("size-u32", &["--size", "4294967296"], &["--size", "from 1 to 4294967295"]);
}

#[test]
fn negative_viscosity_is_refused() {
    assert_refused("visc-eq", &["--viscosity=-1"], &["'-1' for '--viscosity", "finite number ≥ 0"]);
    assert_refused("visc-space", &["--viscosity", "-1"], &["'-1' for '--viscosity", "finite number ≥ 0"]);
    assert_refused("visc-inf", &["--viscosity", "inf"], &["'inf' for '--viscosity", "finite"]);
}

#[test]
fn zero_tolerance_is_refused() {
    assert_refused("tol0", &["--tolerance", "0"], &["'0' for '--tolerance", "finite number > 0"]);
}

#[test]
fn work_beyond_the_adapter_limits_is_refused() {
    // Found after the adapter is opened, still before the folder is touched.
    assert_refused("size-huge", &["--particles", "400", "--size", "100000"], &["--size 100000", "largest texture"]);
    assert_refused("particles-huge", &["--particles", "2000000000"], &["--particles 2000000000", "at most"]);
}

#[test]
fn unknown_adapter_is_refused_with_the_adapters_found() {
    let err = assert_refused("adapter", &["--particles", "400", "--adapter", "no-such-gpu"], &["no-such-gpu"]);
    let found = err.split("adapters found: ").nth(1).unwrap_or_else(|| panic!("no list of adapters: {err}")).trim();
    assert!(!found.is_empty() && found != "none", "this machine has adapters; the message lists none: {err}");
    // Each entry is "name [Backend, DeviceType]".
    for a in found.split("; ") {
        assert!(a.ends_with(']') && a.contains(" ["), "adapter entry {a:?} in {err}");
    }
}

#[test]
fn unknown_flag_is_a_usage_error() {
    assert_refused("flag", &["--no-such-flag"], &["--no-such-flag"]);
}

#[test]
fn non_empty_out_is_refused_without_force() {
    let dir = Scratch::new("nonempty");
    std::fs::create_dir_all(dir.path().join("sub")).unwrap();
    std::fs::write(dir.path().join("notes.txt"), "keep me\n").unwrap();
    std::fs::write(dir.path().join("frame_00000.png"), "not a png").unwrap();
    std::fs::write(dir.path().join("sub/run.json"), "{}").unwrap();
    let before = snapshot(dir.path());
    let out = run(&["render", "--particles", "400", "--frames", "2", "--size", "32", "--out", dir.arg(), "-q"]);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.starts_with("error: ") && err.contains("not empty") && err.contains("--force"), "{err}");
    assert!(err.contains(dir.arg()), "the message names the folder: {err}");
    assert_eq!(snapshot(dir.path()), before, "a refused run changed the folder");
}

#[test]
fn out_that_is_a_file_is_refused() {
    let dir = Scratch::new("outfile");
    std::fs::create_dir_all(dir.path()).unwrap();
    let file = dir.path().join("taken");
    std::fs::write(&file, "data\n").unwrap();
    let out = run(&["render", "--particles", "400", "--out", file.to_str().unwrap(), "-q"]);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.starts_with("error: ") && err.contains("not a folder"), "{err}");
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "data\n");
    assert_eq!(names(dir.path()), ["taken"]);
}

#[test]
fn render_help_mentions_defaults_and_units() {
    let out = run(&["render", "--help"]);
    assert!(out.status.success());
    let help = String::from_utf8(out.stdout).unwrap();
    for needle in [
        "default: 6000",
        "1/300",
        "default: 5]",
        "default: 300]",
        "default: 1024]",
        "default: 0.1]",
        "default: 0.001]",
        "time units",
        "pixels",
        "[0, 2π]²",
        "t = k · dt · substeps",
        "--force",
        "vulkan",
        "gl",
    ] {
        assert!(help.contains(needle), "render --help must mention {needle:?}:\n{help}");
    }
}

/// run.json of a finished run in `dir`.
fn run_json(dir: &Path) -> Value {
    let text = std::fs::read_to_string(dir.join("run.json")).expect("run.json");
    serde_json::from_str(&text).expect("run.json is JSON")
}

/// Checks a finished `--particles 400 --frames FRAMES --size SIZE` run in `dir`: exactly
/// the frames and run.json, no temporaries, every frame a SIZE×SIZE PNG that is not
/// blank, and per-substep statistics for every frame after the first.
fn check_run(dir: &Path, frames: u32, size: u32) -> Value {
    let mut want: Vec<String> = (0..frames).map(|k| format!("frame_{k:05}.png")).collect();
    want.push("run.json".into());
    let got = names(dir);
    assert!(got.iter().all(|n| !n.starts_with('.')), "temporary files left: {got:?}");
    assert_eq!(got, want);
    for k in 0..frames {
        let img = image::open(dir.join(format!("frame_{k:05}.png"))).expect("frame decodes").to_rgba8();
        assert_eq!(img.dimensions(), (size, size), "frame {k}");
        let first = img.get_pixel(0, 0);
        assert!(img.pixels().any(|p| p != first), "frame {k} is one flat colour");
    }
    let j = run_json(dir);
    assert_eq!(j["status"], "complete", "{j:#}");
    assert_eq!(j["command"], "render");
    assert!(j.get("error").is_none());
    assert!(j["adapter"].as_str().is_some_and(|a| !a.is_empty()));
    let p = &j["parameters"];
    assert_eq!(p["count"], 400);
    assert_eq!(p["requested_particles"], 400);
    let substeps = p["substeps"].as_u64().unwrap();
    assert_eq!(substeps, 5);
    let (dt, frame_dt) = (p["dt"].as_f64().unwrap(), p["frame_dt"].as_f64().unwrap());
    assert!((frame_dt - dt * substeps as f64).abs() < 1e-12);
    let (tolerance, max_iter) = (p["tolerance"].as_f64().unwrap(), p["max_iterations"].as_u64().unwrap());
    assert_eq!(j["render"]["size"], size);
    assert_eq!(j["render"]["frames"], frames);
    let recs = j["frames"].as_array().unwrap();
    assert_eq!(recs.len(), frames as usize);
    for (k, f) in recs.iter().enumerate() {
        assert_eq!(f["index"], k);
        assert_eq!(f["file"], format!("frame_{k:05}.png"));
        let t = f["t"].as_f64().unwrap();
        assert!((t - k as f64 * frame_dt).abs() < 1e-12, "frame {k}: t = {t}");
        let stats = f["substeps"].as_array().unwrap();
        assert_eq!(stats.len(), if k == 0 { 0 } else { substeps as usize }, "frame {k}: {f}");
        for s in stats {
            let it = s["iterations"].as_u64().unwrap();
            let err = s["avg_density_error"].as_f64().unwrap();
            assert!((2..=max_iter).contains(&it), "frame {k}: {s}");
            assert!(err.is_finite() && err >= 0.0, "frame {k}: {s}");
            assert!(it == max_iter || err <= tolerance, "frame {k} stopped above the tolerance: {s}");
        }
    }
    let s = &j["summary"];
    assert_eq!(s["frames_written"], frames);
    assert_eq!(s["substeps"], (frames as u64 - 1) * substeps);
    assert!(s["wall_s"].as_f64().is_some_and(|w| w > 0.0));
    j
}

#[test]
fn short_run_writes_frames_and_run_json() {
    let dir = Scratch::new("short");
    let out = run(&["render", "--particles", "400", "--frames", "3", "--size", "64", "--out", dir.arg()]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(stderr(&out).contains("wrote 3 frames of 400 particles"), "the summary line: {}", stderr(&out));
    let j = check_run(dir.path(), 3, 64);
    assert_eq!(j["frames"][1]["substeps"].as_array().unwrap().len(), 5);
    assert_eq!(j["frames"][2]["substeps"].as_array().unwrap().len(), 5);
}

#[test]
fn force_replaces_an_earlier_run_and_keeps_other_files() {
    let dir = Scratch::new("force");
    // An existing empty folder is accepted without --force.
    std::fs::create_dir_all(dir.path()).unwrap();
    let out = run(&["render", "--particles", "400", "--frames", "4", "--size", "32", "--out", dir.arg(), "-q"]);
    assert!(out.status.success(), "{}", stderr(&out));
    check_run(dir.path(), 4, 32);
    let old_frame = std::fs::read(dir.path().join("frame_00000.png")).unwrap();
    std::fs::write(dir.path().join("notes.txt"), "mine\n").unwrap();
    std::fs::write(dir.path().join(".hidden"), "mine too\n").unwrap();
    std::fs::write(dir.path().join("frame_notes.txt"), "not a frame\n").unwrap();
    std::fs::create_dir(dir.path().join("frame_99999.png")).unwrap(); // a folder, not a frame
    std::fs::write(dir.path().join(".frame_00007.png.tmp"), "left by a crash").unwrap();
    std::fs::write(dir.path().join("boundary.vtu"), "left by a --vtk run of a wall scene").unwrap();

    let out =
        run(&["render", "--particles", "400", "--frames", "2", "--size", "48", "--out", dir.arg(), "--force", "-q"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let got = names(dir.path());
    assert_eq!(
        got,
        [
            ".hidden",
            "frame_00000.png",
            "frame_00001.png",
            "frame_99999.png",
            "frame_notes.txt",
            "notes.txt",
            "run.json"
        ],
        "old frames 2 and 3, the stale temporary and the old boundary must go, the rest stay"
    );
    assert_eq!(std::fs::read_to_string(dir.path().join("notes.txt")).unwrap(), "mine\n");
    assert_eq!(std::fs::read_to_string(dir.path().join(".hidden")).unwrap(), "mine too\n");
    assert_eq!(std::fs::read_to_string(dir.path().join("frame_notes.txt")).unwrap(), "not a frame\n");
    assert!(dir.path().join("frame_99999.png").is_dir());
    assert_ne!(std::fs::read(dir.path().join("frame_00000.png")).unwrap(), old_frame, "frame 0 was rewritten");
    for k in 0..2 {
        let img = image::open(dir.path().join(format!("frame_{k:05}.png"))).unwrap();
        assert_eq!((img.width(), img.height()), (48, 48));
    }
    let j = run_json(dir.path());
    assert_eq!(j["status"], "complete");
    assert_eq!(j["frames"].as_array().unwrap().len(), 2);
    assert_eq!(j["render"]["size"], 48);
}

#[test]
fn gl_backend_run_writes_valid_frames() {
    // The path a machine without a Vulkan driver takes: Mesa llvmpipe behind EGL.
    let dir = Scratch::new("gl");
    let out = run(&[
        "render",
        "--particles",
        "400",
        "--frames",
        "3",
        "--size",
        "64",
        "--backend",
        "gl",
        "--out",
        dir.arg(),
        "-q",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let j = check_run(dir.path(), 3, 64);
    assert_eq!(j["backend"], "gl", "{j:#}");
    assert!(j["adapter"].as_str().unwrap().contains("[Gl,"), "{}", j["adapter"]);
}
