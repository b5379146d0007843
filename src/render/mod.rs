//! Off-screen rendering of the particle state: `particles` owns the pipeline that draws
//! the simulation's storage buffers as coloured discs, `target` owns the texture it draws
//! into and the padded copy + readback that turns it into tightly packed RGBA8; `color`
//! is the choice of quantity, colour map and range, `field` the compute passes that
//! produce the colour scalar and its range on the GPU; `colormap` is the shader's tables
//! on the CPU (colour bars, tests) and `overlay` the time label and colour bar drawn
//! into read-back frames.
pub mod color;
pub mod colormap;
pub mod field;
pub mod overlay;
pub mod palette;
pub mod particles;
pub mod target;

pub use particles::{ParticleRenderer, RenderSettings};
pub use target::RenderTarget;
