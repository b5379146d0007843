//! Off-screen rendering of the particle state: `particles` owns the pipeline that draws
//! the simulation's storage buffers as viridis-coloured discs, `target` owns the texture
//! it draws into and the padded copy + readback that turns it into tightly packed RGBA8;
//! `colormap` is the shader's viridis table on the CPU (colour bars, tests).
pub mod colormap;
pub mod particles;
pub mod target;

pub use particles::{ParticleRenderer, RenderSettings};
pub use target::RenderTarget;
