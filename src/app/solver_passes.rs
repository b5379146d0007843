//! The solver's passes one by one, for `iisph bench`: the entry points of
//! shaders/iisph.wgsl rebuilt here with the binding map of src/sim/iisph.rs (which this
//! file must follow; the bench test fails if they drift apart) on a `Simulation`'s own
//! buffers, so that one substep of the default configuration (remedy `remesh` aside,
//! `--source-mean keep`) can be run one pass at a time, each submitted alone and timed
//! by the wall clock (`Timer::wall`: lavapipe's timestamps misplace work between the
//! passes of one submission). Also a bare neighbour pass (Σ_j W_ij, src/sim/query.rs),
//! an empty pass (the cost of a submission and its wait, to subtract), and a pass of
//! zero-workgroup indirect dispatches (what a converged Jacobi iteration issues). The
//! solver's own state, statistics and indirect buffers are not touched.

use crate::app::bench::{median, Encode, Timer};
use crate::gpu::shader::module_with_common;
use crate::gpu::util::{bind_group, compute_pipeline, read_buffer, storage};
use crate::gpu::Gpu;
use crate::sim::query::KernelSumPass;
use crate::sim::{workgroups, Simulation};

/// Zero-workgroup indirect dispatches in the no-op pass.
pub const NOOP_DISPATCHES: u32 = 64;

struct Pass {
    pipeline: wgpu::ComputePipeline,
    /// Per parity.
    binds: [wgpu::BindGroup; 2],
}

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
    /// The one-workgroup reduction after each iteration (also after convergence).
    pub finalize: f64,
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

/// The rebuilt passes of a `Simulation` and the buffers they need of their own.
pub struct SolverPasses {
    density: Pass,
    predict: Pass,
    source: Pass,
    begin: Pass,
    accel: Pass,
    jacobi: Pass,
    finalize: Pass,
    integrate: Pass,
    query: KernelSumPass,
    state: wgpu::Buffer,
    stats: wgpu::Buffer,
    indirect: wgpu::Buffer,
    zero_indirect: wgpu::Buffer,
    _partials: wgpu::Buffer,
    n: u32,
    max_iterations: u32,
}

impl SolverPasses {
    pub fn new(gpu: &Gpu, sim: &Simulation) -> SolverPasses {
        let device = &gpu.device;
        let n = sim.count();
        let module = module_with_common(device, "iisph.wgsl", include_str!("../../shaders/iisph.wgsl"));
        let partials = storage(device, "bench partials", 8 * workgroups(n) as u64);
        let state = storage(device, "bench solver state", 32);
        let stats = storage(device, "bench stats", 16);
        let indirect = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("bench jacobi indirect"),
            size: 16,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::INDIRECT,
            mapped_at_creation: false,
        });
        let zero_indirect = wgpu::util::DeviceExt::create_buffer_init(
            device,
            &wgpu::util::BufferInitDescriptor {
                label: Some("bench zero indirect"),
                contents: bytemuck::cast_slice(&[0u32, 1, 1, 0]),
                usage: wgpu::BufferUsages::INDIRECT,
            },
        );
        let pb = &sim.particles;
        let (params, cell_range) = (sim.params_buffer(), &sim.search.cell_range);
        let make = |entry: &str, bindings: &[u32]| {
            let pipeline = compute_pipeline(device, &module, entry);
            let binds = [0usize, 1].map(|b| {
                let cur = &pb.sets[1 - b];
                let entries: Vec<(u32, &wgpu::Buffer)> = bindings
                    .iter()
                    .map(|&k| {
                        let buffer = match k {
                            0 => params,
                            1 => &cur.pos,
                            2 => &cur.vel,
                            3 => cell_range,
                            4 => &pb.rho,
                            5 => &pb.v_star,
                            6 => &pb.s,
                            7 => &pb.a_ii,
                            8 => &pb.p,
                            9 => &pb.a_p,
                            10 => &partials,
                            11 => &state,
                            12 => &indirect,
                            13 => &stats,
                            _ => unreachable!("the profiled passes use no binding {k}"),
                        };
                        (k, buffer)
                    })
                    .collect();
                bind_group(device, &pipeline, entry, &entries)
            });
            Pass { pipeline, binds }
        };
        SolverPasses {
            density: make("density", &[0, 1, 3, 4]),
            predict: make("predict", &[0, 1, 2, 3, 4, 5]),
            source: make("source", &[0, 1, 3, 4, 5, 6, 7, 8, 10]),
            begin: make("solver_begin", &[0, 10, 11, 12]),
            accel: make("pressure_accel", &[0, 1, 3, 4, 8, 9]),
            jacobi: make("jacobi", &[0, 1, 3, 6, 7, 8, 9, 10]),
            finalize: make("finalize", &[0, 10, 11, 12, 13]),
            integrate: make("integrate", &[0, 1, 2, 5, 9]),
            query: KernelSumPass::new(device, params, n, pb, cell_range),
            state,
            stats,
            indirect,
            zero_indirect,
            _partials: partials,
            n,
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
            gpu.queue.write_buffer(&self.state, 0, &[0u8; 32]);
            let ms = self.sample(gpu, sim, timer, b);
            let iterations =
                u32::from_le_bytes(read_buffer(&gpu.device, &gpu.queue, &self.stats)[..4].try_into().unwrap());
            runs.push((ms, iterations));
            b = 1 - b;
        }
        summarize(&runs, self.max_iterations as usize)
    }

    fn sample(&self, gpu: &Gpu, sim: &Simulation, timer: &mut Timer, b: usize) -> Vec<f64> {
        let g = workgroups(self.n);
        let direct = |p, groups| direct(p, b, groups);
        let indirect = |p| indirect(p, b, &self.indirect);
        let build = |pass: &mut wgpu::ComputePass<'_>| sim.search.encode_build(pass, b);
        let reorder = |pass: &mut wgpu::ComputePass<'_>| sim.search.encode_reorder(pass, b);
        let query = |pass: &mut wgpu::ComputePass<'_>| self.query.encode(pass, 1 - b);
        let (density, predict, source, begin) =
            (direct(&self.density, g), direct(&self.predict, g), direct(&self.source, g), direct(&self.begin, 1));
        let (accel, jacobi, finalize) = (indirect(&self.accel), indirect(&self.jacobi), direct(&self.finalize, 1));
        let (accel_final, integrate) = (direct(&self.accel, g), direct(&self.integrate, g));
        let health = |pass: &mut wgpu::ComputePass<'_>| sim.health.encode(pass, b);
        let noop = |pass: &mut wgpu::ComputePass<'_>| {
            pass.set_pipeline(&self.accel.pipeline);
            pass.set_bind_group(0, &self.accel.binds[b], &[]);
            for _ in 0..NOOP_DISPATCHES {
                pass.dispatch_workgroups_indirect(&self.zero_indirect, 0);
            }
        };
        let mut passes: Vec<Encode<'_>> = vec![&build, &reorder, &query, &density, &predict, &source, &begin];
        for _ in 0..self.max_iterations {
            passes.extend([&accel as Encode<'_>, &jacobi, &finalize]);
        }
        let empty = |_: &mut wgpu::ComputePass<'_>| {};
        passes.extend([&accel_final as Encode<'_>, &integrate, &health, &noop, &empty]);
        debug_assert_eq!(passes.len() as u32, self.pass_count());
        timer.time(gpu, &passes)
    }
}

/// Records `p` over `groups` workgroups on parity `b`.
fn direct(p: &Pass, b: usize, groups: u32) -> impl Fn(&mut wgpu::ComputePass<'_>) + '_ {
    move |pass: &mut wgpu::ComputePass<'_>| {
        pass.set_pipeline(&p.pipeline);
        pass.set_bind_group(0, &p.binds[b], &[]);
        pass.dispatch_workgroups(groups, 1, 1);
    }
}

/// Records `p` with the workgroup count in `args` (a Jacobi loop pass).
fn indirect<'a>(p: &'a Pass, b: usize, args: &'a wgpu::Buffer) -> impl Fn(&mut wgpu::ComputePass<'_>) + 'a {
    move |pass: &mut wgpu::ComputePass<'_>| {
        pass.set_pipeline(&p.pipeline);
        pass.set_bind_group(0, &p.binds[b], &[]);
        pass.dispatch_workgroups_indirect(args, 0);
    }
}

/// Medians over the samples, with iterations split into working and no-op ones.
fn summarize(runs: &[(Vec<f64>, u32)], max_iterations: usize) -> PassTimes {
    let at = |k: usize| median(runs.iter().map(|(ms, _)| ms[k]).collect());
    let tail = 7 + 3 * max_iterations;
    let (mut accel, mut jacobi, mut finalize, mut accel_noop, mut jacobi_noop) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for (ms, iterations) in runs {
        for i in 0..max_iterations {
            let base = 7 + 3 * i;
            finalize.push(ms[base + 2]);
            if i < *iterations as usize {
                accel.push(ms[base]);
                jacobi.push(ms[base + 1]);
            } else {
                accel_noop.push(ms[base]);
                jacobi_noop.push(ms[base + 1]);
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
