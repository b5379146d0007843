//! GPU plumbing shared by the simulation and the renderer: the headless device
//! (`context`), WGSL loading (`shader`) and small buffer/pipeline helpers (`util`).
pub mod context;
pub mod shader;
pub mod timing;
pub mod util;

pub use context::{BackendChoice, Gpu, GpuError, GpuOptions};
