//! Frame output overlapped with simulation: frame k is computed, drawn and
//! copied into staging slot k mod 2 (pixels, statistics, health rows, timestamps) in one
//! submission; frame k+1 is submitted next, and only then are frame k's statistics read
//! and health-checked and its pixels mapped (each wait is for frame k's submission only),
//! so the GPU computes frame k+1 while the host checks, reads back and hands on frame k
//! (PNG encoding runs on the writer's worker threads). A frame whose health check fails
//! is never read back, so it is never written (nor is the frame after it, already
//! submitted, which started from its state). A frame that must be recomputed (its
//! adaptive Jacobi cap may have cut a substep short) is submitted again, and so is the
//! frame after it. Without a renderer (`compute_only`, the bench's frames without
//! output) the same loop runs the substeps alone and reads back no pixels.

use crate::app::frame_loop::{Completion, FrameError, FrameLoop};
use crate::gpu::Gpu;
use crate::render::particles::ParticleRenderer;
use crate::render::target::STAGING_SLOTS;
use crate::sim::{FrameStats, Simulation};

/// A frame that passed its health check and was read back.
#[derive(Debug)]
pub struct CompletedFrame {
    pub index: u32,
    /// Palette indices (src/render/palette.rs), top row first, `size * size` bytes (empty
    /// without a renderer).
    pub pixels: Vec<u8>,
    /// `None` for frame 0 (no substeps).
    pub stats: Option<FrameStats>,
    /// The frame's own submission (complete): what its other readbacks wait for.
    pub submission: wgpu::SubmissionIndex,
}

/// The frame submitted last, not yet checked or read back.
struct InFlight {
    index: u32,
    slot: usize,
    submission: wgpu::SubmissionIndex,
}

/// Drives a `FrameLoop`, with a renderer or without, so that one frame is always in flight.
pub struct OverlappedFrames<'a> {
    frames: FrameLoop,
    /// The renderer and its bind groups of both particle sets (`None`: no draw, no pixels).
    output: Option<(&'a ParticleRenderer, &'a [wgpu::BindGroup; 2])>,
    in_flight: Option<InFlight>,
}

impl<'a> OverlappedFrames<'a> {
    pub fn new(frames: FrameLoop, renderer: &'a ParticleRenderer, binds: &'a [wgpu::BindGroup; 2]) -> Self {
        OverlappedFrames { frames, output: Some((renderer, binds)), in_flight: None }
    }

    /// The loop without output: each frame's substeps (and the caller's `extra`), its
    /// statistics and health check, one frame in flight; `CompletedFrame::pixels` is empty.
    pub fn compute_only(frames: FrameLoop) -> Self {
        OverlappedFrames { frames, output: None, in_flight: None }
    }

    /// The frame loop (substep count, GPU faults).
    pub fn frame_loop(&self) -> &FrameLoop {
        &self.frames
    }

    /// Submits frame `index` (substeps, the caller's `extra(sim, encoder, index)` commands
    /// such as the colour pass, render pass, copy into its staging slot), then checks and
    /// reads back the frame in flight while `index` computes. Returns that earlier frame
    /// (none on the first call). Where the earlier frame must be recomputed (its adaptive
    /// Jacobi cap may have cut it short), it is submitted again with `extra` of its own
    /// index and waited for, and then frame `index` again, from the recomputed state.
    /// On `Err` the earlier frame is not to be kept (a blow-up in it, or a GPU failure); stop.
    pub fn advance(
        &mut self,
        gpu: &Gpu,
        sim: &mut Simulation,
        index: u32,
        extra: impl Fn(&Simulation, &mut wgpu::CommandEncoder, u32),
    ) -> Result<Option<CompletedFrame>, FrameError> {
        let submission = self.submit(gpu, sim, index, &extra)?;
        let Some(earlier) = self.in_flight.replace(InFlight { index, slot: slot_of(index), submission }) else {
            return Ok(None);
        };
        let (stats, earlier, redone) = self.complete(gpu, sim, earlier, &extra)?;
        if redone {
            // Frame `index` started from the state the recomputation replaced.
            let submission = self.submit(gpu, sim, index, &extra)?;
            self.in_flight = Some(InFlight { index, slot: slot_of(index), submission });
        }
        self.read_back(gpu, earlier, stats).map(Some)
    }

    /// Checks and reads back the frame in flight (after the last `advance`, or to stop
    /// early: Ctrl-C finishes the frame in flight); `extra` as for `advance`, for a
    /// recomputation.
    pub fn flush(
        &mut self,
        gpu: &Gpu,
        sim: &mut Simulation,
        extra: impl Fn(&Simulation, &mut wgpu::CommandEncoder, u32),
    ) -> Result<Option<CompletedFrame>, FrameError> {
        let Some(f) = self.in_flight.take() else { return Ok(None) };
        let (stats, f, _) = self.complete(gpu, sim, f, &extra)?;
        self.read_back(gpu, f, stats).map(Some)
    }

    /// Records frame `index` and its draw into staging slot `index` mod 2, and submits it.
    fn submit(
        &mut self,
        gpu: &Gpu,
        sim: &mut Simulation,
        index: u32,
        extra: &impl Fn(&Simulation, &mut wgpu::CommandEncoder, u32),
    ) -> Result<wgpu::SubmissionIndex, FrameError> {
        let output = self.output;
        let draw = |s: &Simulation, encoder: &mut wgpu::CommandEncoder| {
            extra(s, encoder, index);
            if let Some((renderer, binds)) = output {
                renderer.encode_to(encoder, &binds[s.current_set()], s.count(), slot_of(index));
            }
        };
        self.frames.submit(gpu, sim, index, draw)
    }

    /// Checks frame `f`, recomputing it until it is not cut short (once at most: a
    /// recomputation records every iteration). Returns its statistics, the frame as last
    /// submitted, and whether it was recomputed.
    fn complete(
        &mut self,
        gpu: &Gpu,
        sim: &mut Simulation,
        mut f: InFlight,
        extra: &impl Fn(&Simulation, &mut wgpu::CommandEncoder, u32),
    ) -> Result<(Option<FrameStats>, InFlight, bool), FrameError> {
        let mut redone = false;
        loop {
            match self.frames.complete(gpu, sim, f.index, Some(f.submission.clone()))? {
                Completion::Checked(stats) => return Ok((stats, f, redone)),
                Completion::Redo => {
                    f.submission = self.submit(gpu, sim, f.index, extra)?;
                    redone = true;
                }
            }
        }
    }

    fn read_back(&self, gpu: &Gpu, f: InFlight, stats: Option<FrameStats>) -> Result<CompletedFrame, FrameError> {
        let pixels = match self.output {
            Some((renderer, _)) => {
                renderer.try_read_slot(gpu, f.slot, Some(f.submission.clone())).map_err(|e| self.frames.gpu_error(e))?
            }
            None => Vec::new(),
        };
        Ok(CompletedFrame { index: f.index, pixels, stats, submission: f.submission })
    }
}

fn slot_of(index: u32) -> usize {
    index as usize % STAGING_SLOTS
}
