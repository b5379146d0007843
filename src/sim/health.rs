//! The blow-up check (shaders/health.wgsl): after every substep, a GPU reduction over the
//! particle buffers counts non-finite positions, velocities, pressures and densities and
//! sums the momentum and kinetic energy into one row of a small buffer; the rows of a
//! frame are copied out with its solver statistics (no extra CPU round trip per substep).
//! `check_frame` turns a frame's rows and statistics into the first failed substep, if
//! any: a non-finite quantity, or an average density error (Eq. 31) past the limit.

use std::fmt;

use crate::gpu::shader::module_in;
use crate::gpu::util::{bind_group, compute_pipeline, storage};
use crate::sim::particles::ParticleBuffers;
use crate::sim::step::SubstepStat;

/// Bytes of `struct HealthRow` in health.wgsl.
pub const HEALTH_BYTES: u64 = 48;

/// Average density error (Eq. 31, as a fraction) beyond which a substep counts as blown
/// up, unless ten times the tolerance is larger. The plain algorithm's worst measured
/// value on the Taylor–Green runs of docs/validation.md is about 0.1 %; an exploding run passes
/// 10 % within a few substeps.
pub const DENSITY_ERROR_LIMIT: f64 = 0.05;

/// The density-error limit for a run with this Jacobi tolerance.
pub fn density_error_limit(tolerance: f64) -> f64 {
    DENSITY_ERROR_LIMIT.max(10.0 * tolerance)
}

/// What the GPU found after one substep (`struct HealthRow`).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct SubstepHealth {
    /// Particles with a non-finite position (inf or NaN in either component).
    pub bad_pos: u32,
    pub bad_vel: u32,
    pub bad_p: u32,
    pub bad_rho: u32,
    /// Total momentum Σ m v of the box.
    pub momentum: [f32; 2],
    /// Largest finite speed.
    pub max_speed: f32,
    /// Kinetic energy Σ ½ m |v|².
    pub kinetic: f32,
    /// Fluid particles outside the domain through a side without a wall.
    pub lost: u32,
    /// Fluid particles through a wall, beyond its thickness (a leak: a failure).
    pub leaked: u32,
}

impl SubstepHealth {
    /// Parses the rows of a health buffer.
    pub fn parse(bytes: &[u8], count: u32) -> Vec<SubstepHealth> {
        let word = |c: &[u8], k: usize| u32::from_le_bytes(c[4 * k..4 * k + 4].try_into().unwrap());
        let float = |c: &[u8], k: usize| f32::from_bits(word(c, k));
        bytes
            .chunks_exact(HEALTH_BYTES as usize)
            .take(count as usize)
            .map(|c| SubstepHealth {
                bad_pos: word(c, 0),
                bad_vel: word(c, 1),
                bad_p: word(c, 2),
                bad_rho: word(c, 3),
                // Words 4 … 7: the momentum's 16-byte slot (`UniformVecf`).
                momentum: [float(c, 4), float(c, 5)],
                max_speed: float(c, 8),
                kinetic: float(c, 9),
                lost: word(c, 10),
                leaked: word(c, 11),
            })
            .collect()
    }
}

/// The quantity that failed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    Position,
    Velocity,
    Pressure,
    Density,
    DensityError,
    /// Fluid particles through a wall.
    Leak,
}

impl fmt::Display for Quantity {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Quantity::Position => "position",
            Quantity::Velocity => "velocity",
            Quantity::Pressure => "pressure",
            Quantity::Density => "density",
            Quantity::DensityError => "average density error",
            Quantity::Leak => "fluid through a wall",
        })
    }
}

/// Where and how a run blew up.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct BlowUp {
    /// The frame whose substeps failed (its image is not written).
    pub frame: u32,
    /// 1-based substep within that frame.
    pub substep: u32,
    pub substeps_per_frame: u32,
    /// 1-based substep of the whole run.
    pub run_substep: u64,
    /// Simulated time at the end of the failed substep.
    pub t: f64,
    pub quantity: Quantity,
    /// What was seen, e.g. "17 of 400 particles" or "37.2 % > limit 5 %".
    pub detail: String,
}

impl fmt::Display for BlowUp {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let what = match self.quantity {
            Quantity::DensityError | Quantity::Leak => format!("{} {}", self.quantity, self.detail),
            q => format!("non-finite {q} in {}", self.detail),
        };
        write!(
            f,
            "the simulation blew up at frame {}, substep {} of {} (substep {} of the run, t = {}): {what}",
            self.frame,
            self.substep,
            self.substeps_per_frame,
            self.run_substep,
            short(self.t)
        )
    }
}

impl std::error::Error for BlowUp {}

/// Where a frame's substeps lie in the run.
#[derive(Clone, Copy, Debug)]
pub struct FramePlace {
    /// The frame's index.
    pub frame: u32,
    /// The run substep (1-based) of its first substep.
    pub first_run_substep: u64,
    /// Simulated time at the frame's start.
    pub t_start: f64,
    /// Δt of its substeps.
    pub dt: f64,
}

/// The first failed substep of the frame at `at`, or `Ok`. `count`: particles.
pub fn check_frame(
    at: FramePlace,
    count: u32,
    limit: f64,
    stats: &[SubstepStat],
    health: &[SubstepHealth],
) -> Result<(), BlowUp> {
    let solver: Vec<(u32, f32)> = stats.iter().map(|s| (s.iterations, s.avg_density_error)).collect();
    check_rows(at, count, limit, &solver, health)
}

/// `check_frame` on (Jacobi iterations, average density error) per substep.
pub fn check_rows(
    at: FramePlace,
    count: u32,
    limit: f64,
    stats: &[(u32, f32)],
    health: &[SubstepHealth],
) -> Result<(), BlowUp> {
    let FramePlace { frame, first_run_substep, t_start, dt } = at;
    let per_frame = stats.len().max(health.len()) as u32;
    for k in 0..per_frame as usize {
        let run_substep = first_run_substep + k as u64;
        let fail = |quantity, detail| BlowUp {
            frame,
            substep: k as u32 + 1,
            substeps_per_frame: per_frame,
            run_substep,
            t: t_start + (k + 1) as f64 * dt,
            quantity,
            detail,
        };
        if let Some(h) = health.get(k) {
            for (n, q) in [
                (h.bad_pos, Quantity::Position),
                (h.bad_vel, Quantity::Velocity),
                (h.bad_p, Quantity::Pressure),
                (h.bad_rho, Quantity::Density),
            ] {
                if n > 0 {
                    return Err(fail(q, format!("{n} of {count} particles")));
                }
            }
            if h.leaked > 0 {
                return Err(fail(Quantity::Leak, format!("({} of {count} particles)", h.leaked)));
            }
        }
        if let Some(&(iterations, e)) = stats.get(k) {
            let e = e as f64;
            if !e.is_finite() {
                return Err(fail(Quantity::DensityError, format!("is {e} (Eq. 31)")));
            }
            if e > limit {
                return Err(fail(
                    Quantity::DensityError,
                    format!(
                        "{} % (Eq. 31, after {} Jacobi iterations) exceeds the limit {} %",
                        short(100.0 * e),
                        iterations,
                        short(100.0 * limit)
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// A number for a message: 5 significant digits, in scientific notation when large.
fn short(x: f64) -> String {
    if x.abs() >= 1e6 {
        format!("{x:.4e}")
    } else {
        let digits = (4 - x.abs().max(1e-300).log10().floor() as i32).clamp(0, 10) as usize;
        let text = format!("{x:.digits$}");
        if text.contains('.') {
            text.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            text
        }
    }
}

/// The health pass (one workgroup) and its buffers.
pub struct HealthCheck {
    pipeline: wgpu::ComputePipeline,
    /// Per parity b of the substep: bindings to the state it leaves (set 1 − b).
    binds: [wgpu::BindGroup; 2],
    /// One `HealthRow` per substep of a frame.
    pub rows: wgpu::Buffer,
    /// `next_slot` (u32) and padding: reset to 0 by `reset`.
    counter: wgpu::Buffer,
    /// By frame parity, so one frame's rows can be read while the next frame runs.
    staging: [wgpu::Buffer; 2],
    slots: u32,
}

impl HealthCheck {
    /// `slots`: substeps per frame (rows kept between two `reset`s); `n`: the particles.
    pub fn new(
        device: &wgpu::Device,
        params: &wgpu::Buffer,
        particles: &ParticleBuffers,
        n: u32,
        slots: u32,
    ) -> HealthCheck {
        let module =
            module_in(device, "health.wgsl", particles.dim.prelude(), include_str!("../../shaders/health.wgsl"), n);
        let rows = storage(device, "health rows", HEALTH_BYTES * slots.max(1) as u64);
        let counter = storage(device, "health counter", 16);
        let staging = [0, 1].map(|_| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("health staging"),
                size: rows.size(),
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        });
        let pipeline = compute_pipeline(device, &module, "health_row");
        let binds = [0usize, 1].map(|b| {
            let cur = &particles.sets[1 - b];
            bind_group(
                device,
                &pipeline,
                "health_row",
                &[
                    (0, params),
                    (1, &cur.pos),
                    (2, &cur.vel),
                    (3, &particles.rho),
                    (4, &cur.p),
                    (6, &rows),
                    (7, &counter),
                ],
            )
        });
        HealthCheck { pipeline, binds, rows, counter, staging, slots }
    }

    /// Rewinds the rows (with the solver's statistics, before a frame).
    pub fn reset(&self, queue: &wgpu::Queue) {
        queue.write_buffer(&self.counter, 0, bytemuck::bytes_of(&0u32));
    }

    /// Records the check of the state a substep of parity `b` left.
    pub fn encode(&self, pass: &mut wgpu::ComputePass<'_>, b: usize) {
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &self.binds[b], &[]);
        pass.dispatch_workgroups(1, 1, 1);
    }

    /// Records the copy of the rows into staging buffer `slot` (after the frame's substeps).
    pub fn encode_copy(&self, encoder: &mut wgpu::CommandEncoder, slot: usize) {
        encoder.copy_buffer_to_buffer(&self.rows, 0, &self.staging[slot], 0, self.rows.size());
    }

    /// The rows copied into `slot`, once `submission` (`None`: the latest) has completed.
    pub fn read(
        &self,
        device: &wgpu::Device,
        slot: usize,
        submission: Option<wgpu::SubmissionIndex>,
    ) -> anyhow::Result<Vec<SubstepHealth>> {
        let bytes = crate::gpu::util::try_map_and_read_after(device, &self.staging[slot], submission)?;
        Ok(SubstepHealth::parse(&bytes, self.slots))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const OK: (u32, f32) = (2, 1e-4);

    #[test]
    fn first_failed_substep_is_reported() {
        let good = SubstepHealth::default();
        let bad = SubstepHealth { bad_vel: 3, bad_p: 1, ..Default::default() };
        let stats = [OK; 5];
        let at = FramePlace { frame: 4, first_run_substep: 16, t_start: 0.15, dt: 0.01 };
        assert_eq!(check_rows(at, 400, 0.05, &stats, &[good; 5]), Ok(()));
        let e = check_rows(at, 400, 0.05, &stats, &[good, good, bad, bad, good]).unwrap_err();
        assert_eq!((e.frame, e.substep, e.run_substep, e.quantity), (4, 3, 18, Quantity::Velocity));
        let text = e.to_string();
        assert!(text.contains("frame 4, substep 3 of 5") && text.contains("non-finite velocity in 3 of 400"), "{text}");
        assert!((e.t - 0.18).abs() < 1e-12);
    }

    #[test]
    fn density_error_past_the_limit_or_nan_fails() {
        let mut stats = [OK; 3];
        stats[1].1 = 0.2;
        let at = FramePlace { frame: 1, first_run_substep: 1, t_start: 0.0, dt: 0.1 };
        let e = check_rows(at, 64, 0.05, &stats, &[]).unwrap_err();
        assert_eq!((e.substep, e.quantity), (2, Quantity::DensityError));
        assert!(e.to_string().contains("20 % (Eq. 31, after 2 Jacobi iterations) exceeds the limit 5 %"), "{e}");
        stats[0].1 = f32::NAN;
        assert_eq!(check_rows(at, 64, 0.05, &stats, &[]).unwrap_err().substep, 1);
        assert_eq!(density_error_limit(1e-3), DENSITY_ERROR_LIMIT);
        assert_eq!(density_error_limit(0.1), 1.0);
    }

    #[test]
    fn rows_parse() {
        let mut bytes = Vec::new();
        for w in [1u32, 2, 3, 4] {
            bytes.extend_from_slice(&w.to_le_bytes());
        }
        // The momentum's 16-byte slot (its last two floats: a 3D z and padding, unread).
        for f in [0.5f32, -0.25, 7.0, 0.0, 2.0, 8.0] {
            bytes.extend_from_slice(&f.to_le_bytes());
        }
        for w in [5u32, 6] {
            bytes.extend_from_slice(&w.to_le_bytes());
        }
        assert_eq!(bytes.len() as u64, HEALTH_BYTES);
        let h = SubstepHealth::parse(&bytes, 1);
        assert_eq!(
            h,
            [SubstepHealth {
                bad_pos: 1,
                bad_vel: 2,
                bad_p: 3,
                bad_rho: 4,
                momentum: [0.5, -0.25],
                max_speed: 2.0,
                kinetic: 8.0,
                lost: 5,
                leaked: 6,
            }]
        );
    }
}
