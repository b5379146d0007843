//! The GPU's reductions over all particles against the same sums on the CPU, from the
//! fields read back: the health row of a substep (counts, momentum, kinetic energy, top
//! speed; src/sim/health.rs) and the box mean of s_i (`solver_begin`). One workgroup
//! makes each of them, every invocation taking every SWG-th particle; 1600 particles are
//! not a multiple of the workgroup, so a reduction that skipped or repeated particles
//! would show. 577 600 particles are more than 8 invocations can visit under llvmpipe's
//! loop limit (65 535 iterations per invocation: 524 280 particles), so a reduction
//! whose workgroup did not grow with the count would miss the last ones.

mod common;

use iisph::config::SimInput;
use iisph::gpu::util::read_buffers;
use iisph::sim::Field;

fn floats(bytes: &[u8], n: usize) -> Vec<f32> {
    bytemuck::cast_slice::<u8, f32>(bytes)[..n].to_vec()
}

#[test]
fn health_row_and_source_mean_match_the_cpu_sums() {
    let n = check_reductions(SimInput { particles: 1600, ..Default::default() }, 2);
    assert_eq!(n % iisph::sim::WORKGROUP as usize, 64, "the count should not be a multiple of the workgroup");
}

#[test]
fn reductions_cover_every_particle_beyond_llvmpipes_loop_limit() {
    // One frame of one substep (of the stable Δt that the default frame would be cut
    // into) with few Jacobi iterations (a first frame records them all).
    let stable = iisph::config::SimConfig::new(&SimInput { particles: 577_600, ..Default::default() }).unwrap();
    let input =
        SimInput { particles: 577_600, dt: Some(stable.dt), substeps: 1, max_iterations: 3, ..Default::default() };
    let n = check_reductions(input, 1);
    assert!(n as u32 > 8 * iisph::gpu::shader::LLVMPIPE_LOOP_LIMIT, "{n} particles");
}

/// Runs `frames` frames of `input` and checks the last substep's health row and source
/// mean against the CPU's sums; returns the particle count.
fn check_reductions(input: SimInput, frames: u32) -> usize {
    let gpu = &common::gpu();
    let (cfg, mut sim) = common::taylor_green(input);
    let n = cfg.count as usize;
    let mut stats = sim.run_frame(gpu).unwrap();
    for _ in 1..frames {
        stats = sim.run_frame(gpu).unwrap();
    }

    // The state the frame's last substep left, in slot order (the order the GPU sums in).
    let (pos, vel) = sim.current_buffers();
    let p = sim.pressure_buffer(sim.current_set());
    let parts = read_buffers(&gpu.device, &gpu.queue, &[pos, vel, p, &sim.particles.rho]);
    let (x, v, p, rho) =
        (floats(&parts[0], 2 * n), floats(&parts[1], 2 * n), floats(&parts[2], n), floats(&parts[3], n));
    let m = cfg.mass;
    let (mut momentum, mut kinetic, mut top, mut scale) = ([0.0f64; 2], 0.0f64, 0.0f64, 0.0f64);
    for i in 0..n {
        let (vx, vy) = (v[2 * i] as f64, v[2 * i + 1] as f64);
        momentum[0] += m * vx;
        momentum[1] += m * vy;
        kinetic += 0.5 * m * (vx * vx + vy * vy);
        top = top.max(vx.hypot(vy));
        scale += m * vx.hypot(vy);
    }
    assert!(x.iter().chain(&v).chain(&p).chain(&rho).all(|f| f.is_finite()));
    let h = stats.health.last().expect("a health row per substep");
    eprintln!("health {h:?}; CPU momentum {momentum:?}, kinetic {kinetic:.7e}, top speed {top:.7e}");
    assert_eq!((h.bad_pos, h.bad_vel, h.bad_p, h.bad_rho), (0, 0, 0, 0));
    for k in 0..2 {
        assert!((h.momentum[k] as f64 - momentum[k]).abs() <= 1e-6 * scale, "momentum {k}: {h:?} vs {momentum:?}");
    }
    assert!((h.kinetic as f64 / kinetic - 1.0).abs() < 1e-5, "kinetic energy {} vs {kinetic}", h.kinetic);
    assert!((h.max_speed as f64 / top - 1.0).abs() < 1e-6, "top speed {} vs {top}", h.max_speed);

    // s_i of the last substep; its mean is the `source_mean` of that substep's row.
    let s = sim.read_scalar(gpu, Field::Source);
    let mean = s.iter().map(|&x| x as f64).sum::<f64>() / n as f64;
    let size = s.iter().map(|&x| (x as f64).abs()).sum::<f64>() / n as f64;
    let gpu_mean = stats.substeps.last().unwrap().source_mean as f64;
    eprintln!("source mean: GPU {gpu_mean:.7e}, CPU {mean:.7e} (mean |s_i| {size:.3e})");
    assert!(size > 0.0);
    assert!((gpu_mean - mean).abs() <= 1e-5 * size, "source mean {gpu_mean} vs {mean}");
    n
}
