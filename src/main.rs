//! The `iisph` command line (clap derive): parse, call the library, map errors to exit
//! codes (2: bad input or no usable adapter, found before any work; 1: a failed run).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand};
use iisph::app::{self, render::RenderOptions};
use iisph::config::{SimInput, SourceMean, DEFAULT_SUBSTEPS};
use iisph::gpu::{BackendChoice, GpuOptions};

#[derive(Parser, Debug)]
#[command(
    name = "iisph",
    version,
    about = "Implicit Incompressible SPH (IISPH) on the GPU: the 2D Taylor–Green vortex, headless"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Simulate the Taylor–Green vortex and write one PNG per frame plus run.json.
    ///
    /// Units are those of the paper: periodic box [0, 2π]², rest density ρ0 = 1, the
    /// initial peak speed 1. Frame k shows time t = k · dt · substeps.
    Render(RenderArgs),
}

#[derive(Args, Debug)]
struct GpuArgs {
    /// Use this wgpu backend only (default: the best adapter of any backend; GL is the fallback).
    #[arg(long, value_enum)]
    backend: Option<BackendChoice>,
    /// Use the adapter whose name contains NAME (case-insensitive), e.g. "llvmpipe".
    #[arg(long, value_name = "NAME")]
    adapter: Option<String>,
}

#[derive(Args, Debug)]
struct SimArgs {
    /// Particle count requested; the lattice is n×n with n = round(√PARTICLES) (6000 → 77×77 = 5929).
    #[arg(long, default_value_t = 6000)]
    particles: u32,
    /// Kinematic viscosity ν (box units²/time unit).
    #[arg(long, default_value_t = 0.1, allow_negative_numbers = true)]
    viscosity: f64,
    /// Time step of one substep (time units) [default: 1/300, lowered automatically when
    /// unstable; an explicit value beyond the CFL/viscous limit is refused].
    #[arg(long, allow_negative_numbers = true)]
    dt: Option<f64>,
    /// Physics substeps per rendered frame.
    #[arg(long, default_value_t = DEFAULT_SUBSTEPS)]
    substeps: u32,
    /// Stop the Jacobi iterations when the average density error (Eq. 31) is below this fraction (0.001 = 0.1 %).
    #[arg(long, default_value_t = 1e-3, allow_negative_numbers = true)]
    tolerance: f64,
    /// At most this many Jacobi iterations per substep (at least 2 are always done).
    #[arg(long, default_value_t = 100)]
    max_iterations: u32,
    /// The box mean of the source term s_i: `keep` is Algorithm 1 as printed; `remove`
    /// subtracts it (the solvability condition of the periodic pressure equation). Without
    /// a disorder remedy, `remove` lets particles clump and the run fails near t ≈ 2.
    #[arg(long, value_enum, default_value_t = SourceMean::Keep)]
    source_mean: SourceMean,
}

impl SimArgs {
    fn input(&self) -> SimInput {
        SimInput {
            particles: self.particles,
            viscosity: self.viscosity,
            dt: self.dt,
            substeps: self.substeps,
            tolerance: self.tolerance,
            max_iterations: self.max_iterations,
            source_mean: self.source_mean,
        }
    }
}

#[derive(Args, Debug)]
struct RenderArgs {
    #[command(flatten)]
    sim: SimArgs,
    /// Frames to write (frame 0 is the initial state, t = 0).
    #[arg(long, default_value_t = 300)]
    frames: u32,
    /// Width and height of each frame in pixels.
    #[arg(long, default_value_t = 1024)]
    size: u32,
    /// Output folder [default: out/tg<count>-<UTC date-time>]; must be empty or new unless --force.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Write into a non-empty --out, replacing the frames and run.json of an earlier run.
    #[arg(long)]
    force: bool,
    #[command(flatten)]
    gpu: GpuArgs,
    /// No progress bar or summary (errors are still printed).
    #[arg(short, long)]
    quiet: bool,
}

/// Mesa's EGL warns on stderr when XDG_RUNTIME_DIR is unset (headless machines): give it
/// a private folder before any GPU instance exists.
fn ensure_runtime_dir() {
    if std::env::var_os("XDG_RUNTIME_DIR").is_some() {
        return;
    }
    let user = std::env::var("USER").unwrap_or_else(|_| "user".into());
    let dir = std::env::temp_dir().join(format!("iisph-runtime-{user}"));
    if std::fs::create_dir_all(&dir).is_ok() {
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let _ = std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o700));
        }
        // Single-threaded here: nothing else reads the environment yet.
        std::env::set_var("XDG_RUNTIME_DIR", &dir);
    }
}

fn main() -> ExitCode {
    ensure_runtime_dir();
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("warn")).init();
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Render(a) => app::render::run(&RenderOptions {
            sim: a.sim.input(),
            frames: a.frames,
            size: a.size,
            out: a.out,
            force: a.force,
            gpu: GpuOptions { backend: a.gpu.backend, adapter: a.gpu.adapter },
            quiet: a.quiet,
        })
        .map(|_| ()),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.exit_code() as u8)
        }
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn cli_is_consistent() {
        use clap::CommandFactory;
        super::Cli::command().debug_assert();
    }
}
