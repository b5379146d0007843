//! The solver's passes one by one, for `iisph bench`: a `Simulation`'s own solver stages
//! (`IisphSolver::encode_stage`, the dispatches its substep records), so that one substep
//! of the default configuration (remedy `remesh` aside, `--source-mean keep`) can be run
//! one pass at a time, each submitted alone and timed by the wall clock (`Timer::wall`: lavapipe's timestamps misplace work between the
//! passes of one submission). Also a bare neighbour pass (Σ_j W_ij, src/sim/query.rs),
//! an empty pass (the cost of a submission and its wait, to subtract), and a pass of
//! zero-workgroup indirect dispatches (what a converged Jacobi iteration issues). The
//! profile runs the solver's own state through real substeps: call it last.

use crate::app::bench::{median, Encode, Timer};
use crate::gpu::util::read_buffer;
use crate::gpu::Gpu;
use crate::sim::iisph::Stage;
use crate::sim::query::KernelSumPass;
use crate::sim::Simulation;

/// Zero-workgroup indirect dispatches in the no-op pass.
pub const NOOP_DISPATCHES: u32 = 64;

/// Median milliseconds of each pass of one substep (see `SolverPasses::profile`), each
/// the wall time of the pass submitted alone, the submission's own cost included.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct PassTimes {
    /// Keys, sort, table clear and cell ranges.
    pub build: f64,
    /// Gather into sorted order.
    pub reorder: f64,
    pub density: f64,
    pub predict: f64,
    /// s_i, a_ii, p⁰ = 0.
    pub source: f64,
    /// One workgroup: box mean of s_i, indirect size.
    pub begin: f64,
    /// One Jacobi iteration that works: a^p, then the update (both indirect).
    pub accel: f64,
    pub jacobi: f64,
    /// The one-workgroup reduction after a working iteration.
    pub finalize: f64,
    /// A converged iteration's finalize (indirect, zero workgroups).
    pub finalize_noop: f64,
    /// A converged iteration's a^p and update passes (zero workgroups each).
    pub accel_noop: f64,
    pub jacobi_noop: f64,
    /// a^p of the final pressure and the symplectic Euler step.
    pub accel_final: f64,
    pub integrate: f64,
    /// The blow-up check.
    pub health: f64,
    /// Σ of the above over the whole substep (every iteration, working or not).
    pub substep_sum: f64,
    /// Σ of the `max_iterations` Jacobi iterations alone.
    pub iterations_sum: f64,
    /// Jacobi iterations that worked (the stop criterion held after them).
    pub iterations: f64,
    /// A bare neighbour pass (Σ_j W_ij over the 3×3 cells), the unit of the bound.
    pub query: f64,
    /// An empty compute pass: what submitting and waiting costs by itself.
    pub empty: f64,
    /// One zero-workgroup indirect dispatch recorded among `NOOP_DISPATCHES` in one
    /// pass, the empty pass's cost subtracted.
    pub noop_dispatch: f64,
}

/// The profiling passes of a `Simulation`: its own solver stages (`Stage`), plus a bare
/// neighbour pass and the buffer of a zero-workgroup indirect dispatch.
pub struct SolverPasses {
    query: KernelSumPass,
    zero_indirect: wgpu::Buffer,
    max_iterations: u32,
}

impl SolverPasses {
    pub fn new(gpu: &Gpu, sim: &Simulation) -> SolverPasses {
        let device = &gpu.device;
        let zero_indirect = wgpu::util::DeviceExt::create_buffer_init(
            device,
            &wgpu::util::BufferInitDescriptor {
                label: Some("bench zero indirect"),
                contents: bytemuck::cast_slice(&[0u32, 1, 1, 0]),
                usage: wgpu::BufferUsages::INDIRECT,
            },
        );
        let (params, cell_range) = (sim.params_buffer(), &sim.search.cell_range);
        SolverPasses {
            query: KernelSumPass::new(device, params, sim.count(), &sim.particles, cell_range),
            zero_indirect,
            max_iterations: sim.params.max_iterations,
        }
    }

    /// Compute passes in one profiled substep.
    pub fn pass_count(&self) -> u32 {
        // build, reorder, query, density, predict, source, begin, 3 per iteration, final
        // a^p, integrate, health, the no-op pass, the empty pass.
        12 + 3 * self.max_iterations
    }

    /// `samples` substeps of `sim`, each recorded pass by pass (parities alternating from
    /// the current one); the median of every pass kind. Leaves the particles advanced
    /// by `samples` substeps without the `Simulation` knowing: call it last.
    pub fn profile(&self, gpu: &Gpu, sim: &Simulation, timer: &mut Timer, samples: u32) -> PassTimes {
        let mut b = sim.current_set();
        let mut runs: Vec<(Vec<f64>, u32)> = Vec::new();
        for _ in 0..samples.max(1) {
            sim.reset_stats(gpu);
            let ms = self.sample(gpu, sim, timer, b);
            let iterations =
                u32::from_le_bytes(read_buffer(&gpu.device, &gpu.queue, &sim.solver.stats)[..4].try_into().unwrap());
            runs.push((ms, iterations));
            b = 1 - b;
        }
        summarize(&runs, self.max_iterations as usize)
    }

    fn sample(&self, gpu: &Gpu, sim: &Simulation, timer: &mut Timer, b: usize) -> Vec<f64> {
        let solver = &sim.solver;
        let stage = |st: Stage| move |pass: &mut wgpu::ComputePass<'_>| solver.encode_stage(pass, st, b);
        let build = |pass: &mut wgpu::ComputePass<'_>| sim.search.encode_build(pass, b);
        let reorder = |pass: &mut wgpu::ComputePass<'_>| sim.search.encode_reorder(pass, b);
        let query = |pass: &mut wgpu::ComputePass<'_>| self.query.encode(pass, 1 - b);
        let (density, predict, source, begin) =
            (stage(Stage::Density), stage(Stage::Predict), stage(Stage::Source), stage(Stage::Begin));
        let (accel, jacobi) = (stage(Stage::Accel), stage(Stage::Jacobi));
        let finalize: Vec<_> = (0..self.max_iterations).map(|l| stage(Stage::Finalize(l))).collect();
        let (accel_final, integrate) = (stage(Stage::AccelFinal), stage(Stage::Integrate));
        let health = |pass: &mut wgpu::ComputePass<'_>| sim.health.encode(pass, b);
        let noop =
            |pass: &mut wgpu::ComputePass<'_>| solver.encode_noops(pass, b, &self.zero_indirect, NOOP_DISPATCHES);
        let mut passes: Vec<Encode<'_>> = vec![&build, &reorder, &query, &density, &predict, &source, &begin];
        for fin in &finalize {
            passes.extend([&accel as Encode<'_>, &jacobi, fin]);
        }
        let empty = |_: &mut wgpu::ComputePass<'_>| {};
        passes.extend([&accel_final as Encode<'_>, &integrate, &health, &noop, &empty]);
        debug_assert_eq!(passes.len() as u32, self.pass_count());
        timer.time(gpu, &passes)
    }
}

/// Medians over the samples, with iterations split into working and no-op ones.
fn summarize(runs: &[(Vec<f64>, u32)], max_iterations: usize) -> PassTimes {
    let at = |k: usize| median(runs.iter().map(|(ms, _)| ms[k]).collect());
    let tail = 7 + 3 * max_iterations;
    let (mut accel, mut jacobi, mut finalize, mut accel_noop, mut jacobi_noop, mut finalize_noop) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for (ms, iterations) in runs {
        for i in 0..max_iterations {
            let base = 7 + 3 * i;
            if i < *iterations as usize {
                accel.push(ms[base]);
                jacobi.push(ms[base + 1]);
                finalize.push(ms[base + 2]);
            } else {
                accel_noop.push(ms[base]);
                jacobi_noop.push(ms[base + 1]);
                finalize_noop.push(ms[base + 2]);
            }
        }
    }
    let med = |v: Vec<f64>| if v.is_empty() { f64::NAN } else { median(v) };
    let sums =
        |range: std::ops::Range<usize>| median(runs.iter().map(|(ms, _)| ms[range.clone()].iter().sum()).collect());
    let substep: Vec<f64> = runs
        .iter()
        .map(|(ms, _)| ms[..tail + 3].iter().sum::<f64>() - ms[2]) // all but the query and no-op passes
        .collect();
    PassTimes {
        build: at(0),
        reorder: at(1),
        query: at(2),
        density: at(3),
        predict: at(4),
        source: at(5),
        begin: at(6),
        accel: med(accel),
        jacobi: med(jacobi),
        finalize: med(finalize),
        finalize_noop: med(finalize_noop),
        accel_noop: med(accel_noop),
        jacobi_noop: med(jacobi_noop),
        accel_final: at(tail),
        integrate: at(tail + 1),
        health: at(tail + 2),
        empty: at(tail + 4),
        noop_dispatch: (at(tail + 3) - at(tail + 4)).max(0.0) / NOOP_DISPATCHES as f64,
        substep_sum: median(substep),
        iterations_sum: sums(7..tail),
        iterations: runs.iter().map(|(_, i)| *i as f64).sum::<f64>() / runs.len() as f64,
    }
}
