//! The first Jacobi iteration from p⁰ = 0 is recorded as `Stage::JacobiFirst` (the update
//! with (Ap)_i = 0, no neighbour passes) instead of a^p + (Ap)_i. Both must give the same
//! bits: this test records substeps both ways from one state and compares p, x and v.

mod common;

use iisph::config::SimInput;
use iisph::gpu::util::read_buffers;
use iisph::sim::iisph::Stage;
use iisph::sim::Simulation;

/// Substep on parity `b` with iteration 0 recorded as an ordinary one (a^p, then (Ap)_i).
fn substep_without_shortcut(sim: &Simulation, b: usize) {
    let gpu = common::gpu();
    let max = sim.params.max_iterations;
    let mut encoder = gpu.device.create_command_encoder(&Default::default());
    {
        let mut pass = encoder.begin_compute_pass(&Default::default());
        sim.search.encode(&mut pass, b);
        for stage in [Stage::Density, Stage::Predict, Stage::Source, Stage::Begin] {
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

/// p, x and v of particle set `k` (slot order), as bits.
fn set_bits(sim: &Simulation, k: usize) -> Vec<Vec<u8>> {
    let gpu = common::gpu();
    let (pos, vel) = sim.set_buffers(k);
    read_buffers(&gpu.device, &gpu.queue, &[sim.pressure_buffer(k), pos, vel])
}

#[test]
fn the_first_iteration_without_neighbours_gives_the_same_bits() {
    let gpu = common::gpu();
    let input = SimInput { particles: 1024, ..Default::default() };
    let (_, mut with) = common::taylor_green(input.clone());
    let (_, without) = common::taylor_green(input);
    assert!(with.solver.cold_start());
    let stages: Vec<Stage> = with.solver.iteration_stages(0).collect();
    assert_eq!(stages, [Stage::JacobiFirst, Stage::Finalize(0)]);
    assert_eq!(with.solver.iteration_stages(1).collect::<Vec<_>>(), [Stage::Accel, Stage::Jacobi, Stage::Finalize(1)]);

    // One substep each from set 0; the state lands in set 1.
    let stats = with.step(gpu, 1);
    assert_eq!(with.current_set(), 1);
    substep_without_shortcut(&without, 0);
    let (a, b) = (set_bits(&with, 1), set_bits(&without, 1));
    for (name, (x, y)) in ["p", "x", "v"].iter().zip(a.iter().zip(&b)) {
        assert!(x == y, "{name} differs between the two recordings of iteration 0");
    }
    assert!(stats[0].iterations >= 2);
    let p: &[f32] = bytemuck::cast_slice(&a[0]);
    assert!(p.iter().any(|&v| v != 0.0), "the pressure solve did something");
}
