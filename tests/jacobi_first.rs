//! The first Jacobi iteration from p⁰ = 0 is recorded without neighbour passes: by default
//! its update is made by the source pass (`Stage::SourceFirst`, then `FinalizeFirst` takes
//! its errors and the box mean of s_i from s_i), and where the box mean of s_i is removed
//! first by a pass of its own (`Stage::JacobiFirst`); by default `FinalizeFirst` also
//! starts the loop, so no set-up pass (`Stage::Begin`) precedes it. Each must give the same
//! bits as the ordinary recording — s_i, `Begin` (the loop's start and the box mean of
//! s_i), then a^p + (Ap)_i in every iteration — from one state: this test compares p, x, v
//! and the substep's statistics (iterations, ρ_avg,err, box mean of s_i, max |ρ_err,i|).

mod common;

use iisph::config::{SimInput, SourceMean};
use iisph::gpu::util::read_buffers;
use iisph::sim::iisph::Stage;
use iisph::sim::Simulation;

/// Substep on parity `b` with `prelude` and every iteration recorded as an ordinary one
/// (a^p, then (Ap)_i and the update, then `finalize`).
fn ordinary_substep(sim: &Simulation, b: usize, prelude: &[Stage]) {
    let gpu = &common::gpu();
    let max = sim.params.max_iterations;
    let mut encoder = gpu.device.create_command_encoder(&Default::default());
    {
        let mut pass = encoder.begin_compute_pass(&Default::default());
        sim.search.encode(&mut pass, b);
        for &stage in prelude {
            sim.solver.encode_stage(&mut pass, stage, b);
        }
        for l in 0..max {
            for stage in [Stage::Accel, Stage::Jacobi, Stage::Finalize(l)] {
                sim.solver.encode_stage(&mut pass, stage, b);
            }
        }
        sim.solver.encode_stage(&mut pass, Stage::AccelFinal, b);
        sim.solver.encode_stage(&mut pass, Stage::Integrate, b);
    }
    gpu.queue.submit([encoder.finish()]);
}

/// p, x and v of particle set `k` (slot order) and the first row of the statistics, as bits.
fn bits(sim: &Simulation, k: usize) -> Vec<Vec<u8>> {
    let gpu = &common::gpu();
    let (pos, vel) = sim.set_buffers(k);
    let mut out = read_buffers(&gpu.device, &gpu.queue, &[sim.pressure_buffer(k), pos, vel, &sim.solver.stats]);
    out[3].truncate(iisph::sim::iisph::STAT_BYTES as usize);
    out
}

/// One substep recorded by the solver and one recorded the ordinary way, from the same
/// initial state; asserts the same bits.
fn compare(input: SimInput, ordinary_prelude: &[Stage]) {
    let gpu = &common::gpu();
    let (_, mut with) = common::taylor_green(input.clone());
    let (_, without) = common::taylor_green(input);
    // One substep each from set 0; the state lands in set 1.
    let stats = with.step(gpu, 1);
    assert_eq!(with.current_set(), 1);
    ordinary_substep(&without, 0, ordinary_prelude);
    let (a, b) = (bits(&with, 1), bits(&without, 1));
    for (name, (x, y)) in ["p", "x", "v", "statistics"].iter().zip(a.iter().zip(&b)) {
        assert!(x == y, "{name} differs between the two recordings of iteration 0");
    }
    assert!(stats[0].iterations >= 2);
    assert!(stats[0].source_mean != 0.0, "the box mean of s_i was taken");
    let p: &[f32] = bytemuck::cast_slice(&a[0]);
    assert!(p.iter().any(|&v| v != 0.0), "the pressure solve did something");
}

#[test]
fn the_first_iteration_in_the_source_pass_gives_the_same_bits() {
    let _gpu = common::gpu();
    let input = SimInput { particles: 1024, ..Default::default() };
    let (_, sim) = common::taylor_green(input.clone());
    assert!(sim.solver.cold_start());
    assert_eq!(
        sim.solver.prelude_stages(),
        [Stage::Density, Stage::Predict, Stage::ViscousCorrection, Stage::SourceFirst]
    );
    assert_eq!(sim.solver.iteration_stages(0).collect::<Vec<_>>(), [Stage::FinalizeFirst]);
    assert_eq!(sim.solver.iteration_stages(1).collect::<Vec<_>>(), [Stage::Accel, Stage::Jacobi, Stage::Finalize(1)]);
    compare(input, &[Stage::Density, Stage::Predict, Stage::ViscousCorrection, Stage::Source, Stage::Begin]);
}

#[test]
fn the_first_iteration_after_removing_the_mean_gives_the_same_bits() {
    let _gpu = common::gpu();
    let input = SimInput { particles: 1024, source_mean: SourceMean::Remove, ..Default::default() };
    let (_, sim) = common::taylor_green(input.clone());
    let prelude =
        [Stage::Density, Stage::Predict, Stage::ViscousCorrection, Stage::Source, Stage::Begin, Stage::Center];
    assert_eq!(sim.solver.prelude_stages(), prelude);
    assert_eq!(sim.solver.iteration_stages(0).collect::<Vec<_>>(), [Stage::JacobiFirst, Stage::Finalize(0)]);
    compare(input, &prelude);
}
