//! The adaptive Jacobi cap of frames (src/sim/frame_start.rs): frames record a margin over
//! the iterations the last frame needed, and a frame the cap may have cut short is
//! recomputed from its start with every iteration. These tests force cuts (a cap of one
//! iteration, where every substep needs at least two) and check that the run is bit for
//! bit the run that never had a cap: through `FrameLoop::advance`, through the overlapped
//! frames of `render` (a cut found when the next frame is already submitted, and one found
//! in the last frame's flush), and through `Simulation::run_frame` (`validate`).

mod common;

use iisph::app::frame_loop::FrameLoop;
use iisph::app::overlap::OverlappedFrames;
use iisph::config::{SimConfig, SimInput};
use iisph::render::color::ColorChoice;
use iisph::render::field::ColorField;
use iisph::render::{ParticleRenderer, RenderSettings};
use iisph::sim::frame_start::IterationCap;
use iisph::sim::{FrameStats, ParticleState, Simulation, SubstepStat};

const FRAMES: u32 = 6;

fn input() -> SimInput {
    SimInput { particles: 256, ..Default::default() }
}

fn bits(state: &ParticleState) -> Vec<u32> {
    state.pos.iter().chain(&state.vel).flat_map(|p| [p[0].to_bits(), p[1].to_bits()]).collect()
}

/// Frames 0 ..= FRAMES through `FrameLoop::advance`, the cap forced to 1 before the frames
/// in `cut`; the substep statistics of every frame and the final state.
fn advance_run(cut: &[u32]) -> (Vec<Vec<SubstepStat>>, ParticleState, u64, Vec<u32>) {
    let gpu = &common::gpu();
    let (cfg, mut sim) = common::taylor_green(input());
    let mut frames = FrameLoop::new(gpu, &cfg);
    let mut stats = Vec::new();
    let mut caps = Vec::new();
    for k in 0..=FRAMES {
        if cut.contains(&k) {
            sim.limit_next_frame(1);
        }
        if let Some(s) = frames.advance(gpu, &mut sim, k, |_, _| {}).expect("frame") {
            caps.push(s.cap);
            stats.push(s.substeps);
        }
    }
    (stats, sim.read_state(gpu), sim.frames_redone(), caps)
}

#[test]
fn frames_cut_short_are_recomputed_bit_for_bit() {
    let (plain, plain_state, plain_redone, caps) = advance_run(&[]);
    assert_eq!(plain_redone, 0);
    let max = SimConfig::new(&input()).unwrap().max_iterations;
    // Frame 1 records every iteration; Taylor–Green needs 2, so later frames record MIN.
    assert_eq!(caps[0], max);
    assert!(caps[1..].iter().all(|&c| c == IterationCap::MIN), "{caps:?}");
    assert!(plain.iter().flatten().all(|s| s.iterations == 2), "{plain:?}");

    let (cut, cut_state, cut_redone, cut_caps) = advance_run(&[2, 3, 5]);
    assert_eq!(cut_redone, 3, "each forced cut is found and the frame recomputed");
    assert_eq!(cut_caps[1], max, "a recomputed frame records every iteration");
    assert_eq!(cut, plain, "the statistics of every frame");
    assert!(bits(&cut_state) == bits(&plain_state), "positions and velocities differ after recomputed frames");
}

/// A completed frame: its index, pixels and statistics.
type Frame = (u32, Vec<u8>, Option<FrameStats>);

/// Frames 0 ..= FRAMES through the overlapped frames of `render` (64² px, the speed's
/// colour pass), the cap forced to 1 before the frames in `cut`; every frame's pixels and
/// statistics, the final state.
fn overlapped_run(cut: &[u32]) -> (Vec<Frame>, ParticleState, u64) {
    let gpu = &common::gpu();
    let (cfg, mut sim): (SimConfig, Simulation) = common::taylor_green(input());
    let settings = RenderSettings { width: 64, height: 64, ..Default::default() };
    let renderer = ParticleRenderer::new(gpu, settings);
    let colors = ColorField::new(gpu, &sim, ColorChoice::default(), false);
    let binds = [0, 1].map(|k| renderer.bind_field(gpu, sim.set_buffers(k).0, &colors.colors));
    let color_pass = |s: &Simulation, encoder: &mut wgpu::CommandEncoder, k| colors.encode(encoder, s.current_set(), k);
    let mut frames = OverlappedFrames::new(FrameLoop::new(gpu, &cfg), &renderer, &binds);
    let mut out = Vec::new();
    for k in 0..=FRAMES + 1 {
        if cut.contains(&k) {
            sim.limit_next_frame(1);
        }
        let done = if k <= FRAMES {
            frames.advance(gpu, &mut sim, k, color_pass)
        } else {
            frames.flush(gpu, &mut sim, color_pass)
        };
        if let Some(f) = done.expect("frame") {
            out.push((f.index, f.pixels, f.stats));
        }
    }
    (out, sim.read_state(gpu), sim.frames_redone())
}

#[test]
fn overlapped_frames_recompute_the_cut_frame_and_the_one_after_it() {
    let (plain, plain_state, _) = overlapped_run(&[]);
    // A cut in frame 3 is found while frame 4 is in flight; one in the last frame, in the flush.
    let (cut, cut_state, redone) = overlapped_run(&[3, FRAMES]);
    assert_eq!(redone, 2);
    assert_eq!(cut.len(), FRAMES as usize + 1);
    for ((ka, pa, sa), (kb, pb, sb)) in plain.iter().zip(&cut) {
        assert_eq!(ka, kb);
        assert!(pa == pb, "frame {ka}: pixels differ");
        let subs = |s: &Option<FrameStats>| s.as_ref().map(|s| s.substeps.clone());
        assert_eq!(subs(sa), subs(sb), "frame {ka}: statistics differ");
    }
    assert!(bits(&cut_state) == bits(&plain_state), "the final states differ");
}

#[test]
fn run_frame_recomputes_too() {
    let gpu = &common::gpu();
    let run = |cut: bool| {
        let (_, mut sim) = common::taylor_green(input());
        let mut stats = Vec::new();
        for k in 1..=4 {
            if cut && k % 2 == 0 {
                sim.limit_next_frame(1);
            }
            let s = sim.run_frame(gpu).expect("frame");
            assert!(!s.cut_short);
            stats.push(s.substeps);
        }
        (stats, bits(&sim.read_state(gpu)), sim.frames_redone())
    };
    let (a, state_a, redone_a) = run(false);
    let (b, state_b, redone_b) = run(true);
    assert_eq!((redone_a, redone_b), (0, 2));
    assert_eq!(a, b);
    assert!(state_a == state_b);
}
