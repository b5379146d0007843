//! What a run leaves on disk: `frames` encodes the rendered frames as PNGs on worker
//! threads, off the GPU thread.
pub mod frames;

pub use frames::FrameWriter;
pub mod run;
