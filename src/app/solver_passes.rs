//! The solver's passes one by one, for `iisph bench`: a `Simulation`'s own solver stages
//! (`PressureSolver::encode_stage`, the dispatches its substep records), so that one substep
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
pub const NOOP_DISPATCHES: u32 = 256;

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
    /// The viscous term's correction after `predict` (`--viscous-operator corrected`;
    /// NaN where it is not run).
    pub viscous_correction: f64,
    /// s_i and a_ii; from p⁰ = 0 (the default) also the first Jacobi iteration's update,
    /// which needs no neighbours (`Stage::SourceFirst`).
    pub source: f64,
    /// One Jacobi iteration that works: the walls' extrapolated pressure (with solids),
    /// a^p, then the update (all indirect).
    pub solid_pressure: f64,
    pub accel: f64,
    pub jacobi: f64,
    /// The one-workgroup reduction after a working iteration (after the first).
    pub finalize: f64,
    /// The first iteration's finalize (`Stage::FinalizeFirst`), one workgroup: it also
    /// starts the loop and takes the box mean of s_i.
    pub finalize_first: f64,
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
    /// A bare neighbour pass (Σ_j W_ij over the 3×3 cells), the unit of `bound_ratio`.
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
    /// The solver stages of one profiled substep.
    stages: u32,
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
        let max_iterations = sim.params.max_iterations;
        SolverPasses {
            query: KernelSumPass::new(device, params, sim.count(), &sim.particles, cell_range),
            zero_indirect,
            max_iterations,
            stages: Self::stages(&sim.solver, max_iterations).len() as u32,
        }
    }

    /// Compute passes in one profiled substep: build, reorder, query, the solver's stages,
    /// health, the no-op pass, the empty pass.
    pub fn pass_count(&self) -> u32 {
        6 + self.stages
    }

    /// The solver's stages of a substep with every iteration recorded, and their kinds.
    fn stages(solver: &crate::sim::iisph::PressureSolver, max_iterations: u32) -> Vec<(Kind, Stage)> {
        solver
            .prelude_stages()
            .into_iter()
            .map(|st| (Kind::Stage(st), st))
            .chain(
                (0..solver.loop_iterations(max_iterations))
                    .flat_map(|l| solver.iteration_stages(l).map(move |st| (Kind::Iteration(l, st), st))),
            )
            .chain(solver.final_stages().into_iter().map(|st| (Kind::Stage(st), st)))
            .collect()
    }

    /// `samples` substeps of `sim`, each recorded pass by pass (parities alternating from
    /// the current one); the median of every pass kind. Leaves the particles advanced
    /// by `samples` substeps without the `Simulation` knowing: call it last.
    pub fn profile(&self, gpu: &Gpu, sim: &Simulation, timer: &mut Timer, samples: u32) -> PassTimes {
        let mut b = sim.current_set();
        let mut runs: Vec<Run> = Vec::new();
        for _ in 0..samples.max(1) {
            sim.reset_stats(gpu);
            let (ms, kinds) = self.sample(gpu, sim, timer, b);
            let iterations =
                u32::from_le_bytes(read_buffer(&gpu.device, &gpu.queue, &sim.solver.stats)[..4].try_into().unwrap());
            runs.push(Run { ms, kinds, iterations });
            b = 1 - b;
        }
        summarize(&runs)
    }

    fn sample(&self, gpu: &Gpu, sim: &Simulation, timer: &mut Timer, b: usize) -> (Vec<f64>, Vec<Kind>) {
        let solver = &sim.solver;
        let stages = Self::stages(solver, self.max_iterations);
        let stage_passes: Vec<_> = stages
            .iter()
            .map(|&(_, st)| move |pass: &mut wgpu::ComputePass<'_>| solver.encode_stage(pass, st, b))
            .collect();
        let build = |pass: &mut wgpu::ComputePass<'_>| sim.search.encode_build(pass, b);
        let reorder = |pass: &mut wgpu::ComputePass<'_>| sim.search.encode_reorder(pass, b);
        let query = |pass: &mut wgpu::ComputePass<'_>| self.query.encode(pass, 1 - b);
        let health = |pass: &mut wgpu::ComputePass<'_>| sim.health.encode(pass, b);
        let noop =
            |pass: &mut wgpu::ComputePass<'_>| solver.encode_noops(pass, b, &self.zero_indirect, NOOP_DISPATCHES);
        let empty = |_: &mut wgpu::ComputePass<'_>| {};
        let mut passes: Vec<Encode<'_>> = vec![&build, &reorder, &query];
        let mut kinds = vec![Kind::Build, Kind::Reorder, Kind::Query];
        for (pass, &(kind, _)) in stage_passes.iter().zip(&stages) {
            passes.push(pass);
            kinds.push(kind);
        }
        passes.extend([&health as Encode<'_>, &noop, &empty]);
        kinds.extend([Kind::Health, Kind::Noop, Kind::Empty]);
        debug_assert_eq!(passes.len() as u32, self.pass_count());
        (timer.time(gpu, &passes), kinds)
    }
}

/// What a profiled pass was.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Kind {
    Build,
    Reorder,
    Query,
    /// A stage outside the Jacobi loop.
    Stage(Stage),
    /// A stage of Jacobi iteration l.
    Iteration(u32, Stage),
    Health,
    Noop,
    Empty,
}

/// One profiled substep: each pass's milliseconds and kind, and the iterations that worked.
struct Run {
    ms: Vec<f64>,
    kinds: Vec<Kind>,
    iterations: u32,
}

/// Medians over the samples, with iterations split into working and no-op ones.
fn summarize(runs: &[Run]) -> PassTimes {
    let of = |want: &dyn Fn(Kind, u32) -> bool| -> Vec<f64> {
        runs.iter()
            .flat_map(|r| r.kinds.iter().zip(&r.ms).filter(|(k, _)| want(**k, r.iterations)).map(|(_, &ms)| ms))
            .collect()
    };
    let med = |v: Vec<f64>| if v.is_empty() { f64::NAN } else { median(v) };
    let kind = |k: Kind| med(of(&|x, _| x == k));
    let stage = |st: Stage| kind(Kind::Stage(st));
    let working = |st: Stage| med(of(&|x, n| matches!(x, Kind::Iteration(l, s) if s == st && l < n)));
    let converged = |st: Stage| med(of(&|x, n| matches!(x, Kind::Iteration(l, s) if s == st && l >= n)));
    let finalize =
        |done: bool| med(of(&|x, n| matches!(x, Kind::Iteration(l, Stage::Finalize(_)) if (l >= n) == done)));
    // Per run: Σ of the iterations, and of every pass but the query and the no-op pass.
    let sum_of = |want: &dyn Fn(Kind) -> bool| {
        median(
            runs.iter().map(|r| r.kinds.iter().zip(&r.ms).filter(|(k, _)| want(**k)).map(|(_, ms)| ms).sum()).collect(),
        )
    };
    let (empty, noop) = (kind(Kind::Empty), kind(Kind::Noop));
    PassTimes {
        build: kind(Kind::Build),
        reorder: kind(Kind::Reorder),
        query: kind(Kind::Query),
        density: stage(Stage::Density),
        predict: stage(Stage::Predict),
        viscous_correction: stage(Stage::ViscousCorrection),
        source: med(of(&|x, _| matches!(x, Kind::Stage(Stage::Source | Stage::SourceFirst)))),
        solid_pressure: working(Stage::SolidPressure),
        accel: working(Stage::Accel),
        jacobi: working(Stage::Jacobi),
        finalize: finalize(false),
        finalize_first: working(Stage::FinalizeFirst),
        finalize_noop: finalize(true),
        accel_noop: converged(Stage::Accel),
        jacobi_noop: converged(Stage::Jacobi),
        accel_final: stage(Stage::AccelFinal),
        integrate: stage(Stage::Integrate),
        health: kind(Kind::Health),
        empty,
        noop_dispatch: (noop - empty).max(0.0) / NOOP_DISPATCHES as f64,
        substep_sum: sum_of(&|k| !matches!(k, Kind::Query | Kind::Noop | Kind::Empty)),
        iterations_sum: sum_of(&|k| matches!(k, Kind::Iteration(..))),
        iterations: runs.iter().map(|r| r.iterations as f64).sum::<f64>() / runs.len() as f64,
    }
}
