//! Frame output overlapped with simulation (issue 5.3): frame k is computed, drawn and
//! copied into staging slot k mod 2 (pixels, statistics, health rows, timestamps) in one
//! submission; frame k+1 is submitted next, and only then are frame k's statistics read
//! and health-checked and its pixels mapped (each wait is for frame k's submission only),
//! so the GPU computes frame k+1 while the host checks, reads back and hands on frame k
//! (PNG encoding runs on the writer's worker threads). A frame whose health check fails
//! is never read back, so it is never written (nor is the frame after it, already
//! submitted, which started from its state).

use crate::app::frame_loop::{FrameError, FrameLoop};
use crate::gpu::Gpu;
use crate::render::particles::ParticleRenderer;
use crate::render::target::STAGING_SLOTS;
use crate::sim::{FrameStats, Simulation};

/// A frame that passed its health check and was read back.
#[derive(Debug)]
pub struct CompletedFrame {
    pub index: u32,
    /// RGBA8, top row first, `size * size * 4` bytes.
    pub rgba: Vec<u8>,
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

/// Drives a `FrameLoop` with a renderer so that one frame is always in flight.
pub struct OverlappedFrames<'a> {
    frames: FrameLoop,
    renderer: &'a ParticleRenderer,
    /// The renderer's bind groups of both particle sets.
    binds: &'a [wgpu::BindGroup; 2],
    in_flight: Option<InFlight>,
}

impl<'a> OverlappedFrames<'a> {
    pub fn new(frames: FrameLoop, renderer: &'a ParticleRenderer, binds: &'a [wgpu::BindGroup; 2]) -> Self {
        OverlappedFrames { frames, renderer, binds, in_flight: None }
    }

    /// The frame loop (substep count, GPU faults).
    pub fn frame_loop(&self) -> &FrameLoop {
        &self.frames
    }

    /// Submits frame `index` (substeps, the caller's `extra` commands such as the colour
    /// pass, render pass, copy into its staging slot), then checks and reads back the frame
    /// in flight while `index` computes.
    /// Returns that earlier frame (none on the first call). On `Err` the earlier frame is
    /// not to be kept (a blow-up in it, or a GPU failure); stop.
    pub fn advance(
        &mut self,
        gpu: &Gpu,
        sim: &mut Simulation,
        index: u32,
        extra: impl FnOnce(&Simulation, &mut wgpu::CommandEncoder),
    ) -> Result<Option<CompletedFrame>, FrameError> {
        let slot = index as usize % STAGING_SLOTS;
        let (renderer, binds) = (self.renderer, self.binds);
        let draw = |s: &Simulation, encoder: &mut wgpu::CommandEncoder| {
            extra(s, encoder);
            renderer.encode_to(encoder, &binds[s.current_set()], s.count(), slot);
        };
        let submission = self.frames.submit(gpu, sim, index, draw)?;
        let checked = match self.in_flight.replace(InFlight { index, slot, submission }) {
            Some(f) => Some((self.frames.complete(gpu, sim, f.index, Some(f.submission.clone()))?, f)),
            None => None,
        };
        checked.map(|(stats, f)| self.read_back(gpu, f, stats)).transpose()
    }

    /// Checks and reads back the frame in flight (after the last `advance`, or to stop
    /// early: Ctrl-C finishes the frame in flight).
    pub fn flush(&mut self, gpu: &Gpu, sim: &Simulation) -> Result<Option<CompletedFrame>, FrameError> {
        let Some(f) = self.in_flight.take() else { return Ok(None) };
        let stats = self.frames.complete(gpu, sim, f.index, Some(f.submission.clone()))?;
        self.read_back(gpu, f, stats).map(Some)
    }

    fn read_back(&self, gpu: &Gpu, f: InFlight, stats: Option<FrameStats>) -> Result<CompletedFrame, FrameError> {
        let rgba = self
            .renderer
            .try_read_slot(gpu, f.slot, Some(f.submission.clone()))
            .map_err(|e| self.frames.gpu_error(e))?;
        Ok(CompletedFrame { index: f.index, rgba, stats, submission: f.submission })
    }
}
