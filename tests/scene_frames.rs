//! `render` and `validate --png-size` of the scenes with solids, through the binary: the
//! frame's size from `--size N` (the long side, the short one from the domain's aspect
//! ratio) or `--size WxH`, as run.json records it; the walls in the palette's grey
//! (outside the domain, beneath the fluid) and `--no-walls` without them; the default
//! speed range from the scene's velocity scale; bad sizes refused naming the flag; a splash
//! along a wall's upper end leaves over the top, not through the wall.

mod common;

use std::path::Path;

use common::{assert_refused, run, stderr, Scratch};
use iisph::render::palette::SOLID_RGB;
use serde_json::Value;

/// A dam break of 400 particles (the 4 m × 4 m tank), two frames, with `args`.
fn dam_break(test: &str, args: &[&str]) -> Scratch {
    scene_run("dam-break", test, args)
}

/// Two frames of `scene` with 400 particles and `args`.
fn scene_run(scene: &str, test: &str, args: &[&str]) -> Scratch {
    let dir = Scratch::new(test);
    let mut all = vec!["render", "--scene", scene, "--particles", "400", "--frames", "2"];
    all.extend_from_slice(args);
    all.extend_from_slice(&["--out", dir.arg(), "-q"]);
    let out = run(&all);
    assert!(out.status.success(), "{args:?}: {}", stderr(&out));
    dir
}

fn frame(dir: &Path, k: u32) -> image::RgbaImage {
    image::open(dir.join(format!("frame_{k:05}.png"))).expect("the frame decodes").to_rgba8()
}

fn run_json(dir: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("run.json")).unwrap()).unwrap()
}

/// Pixels of the solids' grey.
fn grey(img: &image::RgbaImage) -> usize {
    img.pixels().filter(|p| p.0[..3] == SOLID_RGB).count()
}

#[test]
fn the_long_side_or_wxh_sets_the_frame_and_run_json_records_it() {
    // The tank at rest is 1 m × 1.25 m: the long side is the height.
    for (size, want) in [("400", (320, 400)), ("400x300", (400, 300)), ("300x200", (300, 200))] {
        let dir = scene_run("hydrostatic", &format!("size-{size}"), &["--size", size]);
        for k in 0..2 {
            assert_eq!(frame(dir.path(), k).dimensions(), want, "--size {size}, frame {k}");
        }
        let j = run_json(dir.path());
        let r = &j["render"];
        assert_eq!((r["width"].as_u64(), r["height"].as_u64()), (Some(want.0.into()), Some(want.1.into())), "{r}");
        assert_eq!(r["size"], want.0.max(want.1), "the long side");
        assert_eq!(j["arguments"]["size"], size, "as given");
        // The speed range defaults to the scene's velocity scale, √(g H).
        let top = r["range"][1].as_f64().unwrap();
        assert!((top - 9.81f64.sqrt()).abs() < 1e-5, "range {}", r["range"]);
    }
}

#[test]
fn walls_are_grey_outside_the_domain_and_no_walls_hides_them() {
    let walls = dam_break("walls", &["--size", "400", "--no-overlay"]);
    let bare = dam_break("no-walls", &["--size", "400", "--no-overlay", "--no-walls"]);
    assert_eq!(run_json(walls.path())["render"]["walls"], true);
    assert_eq!(run_json(bare.path())["render"]["walls"], false);
    for k in 0..2 {
        let (w, b) = (frame(walls.path(), k), frame(bare.path(), k));
        let n = grey(&w);
        assert!(n > 1000, "frame {k}: {n} grey pixels");
        assert_eq!(grey(&b), 0, "frame {k}: grey with --no-walls");
        // The walls lie outside the domain: the left wall at the left edge, the floor at
        // the bottom, the right wall at the right edge; the open top has none.
        let (width, height) = w.dimensions();
        let column = |x: u32| (0..height).filter(|&y| w.get_pixel(x, y).0[..3] == SOLID_RGB).count();
        let row = |y: u32| (0..width).filter(|&x| w.get_pixel(x, y).0[..3] == SOLID_RGB).count();
        assert!(column(1) > height as usize / 2 && column(width - 2) > height as usize / 2, "frame {k}: side walls");
        // (A square frame of the square tank has thin bars above and below: the walls make
        // the drawn area wider than high.)
        let floor = (height - height / 8..height).map(row).max().unwrap();
        assert!(floor > width as usize / 2, "frame {k}: the floor");
        // The side walls reach past the open top (src/scene/spec.rs), which no wall spans.
        let across = (width / 8..width - width / 8).filter(|&x| w.get_pixel(x, 0).0[..3] == SOLID_RGB).count();
        assert_eq!(across, 0, "frame {k}: the top is open");
        assert!(row(0) > 0, "frame {k}: the side walls reach the top edge");
        // The solids change no pixel but their own: the same fluid either way.
        let changed = w.pixels().zip(b.pixels()).filter(|(p, q)| p != q).count();
        assert_eq!(changed, n, "frame {k}: pixels other than the walls' differ");
    }
}

#[test]
fn every_colour_quantity_draws_the_walls() {
    for by in ["pressure", "density", "vorticity"] {
        let dir = dam_break(&format!("walls-{by}"), &["--size", "160", "--color-by", by]);
        let img = frame(dir.path(), 1);
        assert_eq!(img.dimensions(), (160, 160));
        assert!(grey(&img) > 200, "--color-by {by}: {} grey pixels", grey(&img));
    }
}

#[test]
fn validate_pngs_follow_the_domain_and_show_the_walls() {
    let dir = Scratch::new("validate-png");
    let out = run(&[
        "validate",
        "--scene",
        "hydrostatic",
        "--particles",
        "400",
        "--duration",
        "0.02",
        "--png-size",
        "100",
        "--out",
        dir.arg(),
        "-q",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let img = frame(dir.path(), 0);
    assert_eq!(img.dimensions(), (80, 100), "the 1 m × 1.25 m tank");
    assert!(grey(&img) > 200, "{} grey pixels", grey(&img));
}

#[test]
fn bad_sizes_are_usage_errors_naming_the_flag() {
    for (size, needle) in [("0", "from 1"), ("10x", "the height is none"), ("x5", "the width is none"), ("abc", "e.g.")]
    {
        assert_refused(&format!("bad-size-{size}"), &["--size", size], &[&format!("'{size}' for '--size"), needle]);
    }
    let dir = Scratch::new("bad-png-size");
    let out = run(&["validate", "--png-size", "7x", "--out", dir.arg()]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("'7x' for '--png-size"), "{}", stderr(&out));
    assert!(!dir.path().exists());
}

/// The dam break's run-up at the fixed Δt of its velocity scale (968 particles) throws
/// particles up the far wall and over the open top by t = 1.3 s; one skimming the wall's
/// upper end went through it where the wall stopped at the domain's edge (a leak, which
/// fails the run). The side walls reach past the open top, so the run completes and the
/// splash is counted as lost over the top.
#[test]
fn a_splash_along_a_walls_upper_end_leaves_over_the_top() {
    let dir = Scratch::new("splash");
    let args =
        ["render", "--scene", "dam-break", "--particles", "968", "--frames", "130", "--dt", "2.0833333333333333e-3"];
    let out = run(&[&args[..], &["--size", "64", "--out", dir.arg(), "-q"]].concat());
    assert!(out.status.success(), "{}", stderr(&out));
    let j = run_json(dir.path());
    assert_eq!(j["status"], "complete", "{j:#}");
    let lost = j["frames"].as_array().unwrap().last().unwrap()["fluid_particles_lost"].as_u64().unwrap();
    assert!(lost > 0, "the run-up threw no particle over the top by frame 129");
}
