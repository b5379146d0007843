//! MP4 output (`--video FILE.mp4`), in-process, with nothing installed: H.264 in
//! yuv420p at an exact frame rate, written beside FILE under a temporary name and renamed
//! when whole. `check` refuses a FILE before the run; `rate` is the frame rate as a ratio;
//! `yuv` turns palette frames into I420 pictures; `h264` encodes them (OpenH264, whole
//! macroblocks) and `sps` crops the stream to the frame's side rounded up to even; `mux`
//! writes the MP4 (the `mp4` crate); `writer` runs these on a worker thread fed by a
//! bounded queue.
pub mod check;
pub mod h264;
pub mod mux;
pub mod rate;
pub mod sps;
pub mod writer;
pub mod yuv;

pub use check::check;
pub use rate::FrameRate;
pub use writer::VideoWriter;
