//! iisph — Implicit Incompressible SPH (Ihmsen et al. 2014) on the GPU with wgpu.
//!
//! Data flow of one frame: `config` validates the parameters once; `scene` builds the
//! Taylor–Green particles; `sim` uploads them and encodes every substep (neighbour search,
//! density, IISPH pressure solve, integration) on the GPU; `render` draws the particle
//! buffers into an off-screen texture; `output` encodes PNGs on worker threads and keeps
//! `run.json`. `reference` is the CPU f64 oracle the tests hold the GPU against.
pub mod analysis;
pub mod app;
pub mod cli;
pub mod config;
pub mod dim;
pub mod gpu;
pub mod kernel;
pub mod output;
pub mod plot;
pub mod reference;
pub mod render;
pub mod scene;
pub mod sim;
