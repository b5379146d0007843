//! What a run leaves on disk: `frames` encodes the rendered frames as PNGs on worker
//! threads, off the GPU thread; `vtk` writes ParaView files (from the particle arrays
//! `snapshot` copies out of each frame, and the solids' boundary particles); `video`
//! encodes the frames into an MP4 in-process, on its own thread; `run` owns the run
//! folder and run.json; `atomic` makes files appear whole.
pub mod atomic;
pub mod frames;

pub use frames::FrameWriter;
pub mod run;
pub mod snapshot;
pub mod video;
pub mod vtk;
