//! `FrameOutputs`: everything `render` does with a finished frame, behind one `submit`
//! and one `finish` — the colour range of the frame (read back when automatic), the
//! overlay drawn into the bytes, then the sinks: PNG (`output::frames`, worker threads),
//! VTK (`output::vtk`, with the particle data read back from the GPU) and MP4
//! (`output::video`, piped to ffmpeg).

use std::path::{Path, PathBuf};

use crate::gpu::util::read_buffers;
use crate::gpu::Gpu;
use crate::output::frames::FinishReport;
use crate::output::video::VideoWriter;
use crate::output::vtk::{self, Particles, VtkSeries};
use crate::output::FrameWriter;
use crate::render::color::ColorRange;
use crate::render::field::ColorField;
use crate::render::overlay::{self, OverlayText};
use crate::sim::Simulation;

/// Which outputs a run writes.
#[derive(Clone, Debug)]
pub struct OutputChoice {
    /// `frame_NNNNN.png` per frame (off with `--no-png`).
    pub png: bool,
    /// `frame_NNNNN.vtu` per frame and `frames.pvd`.
    pub vtk: bool,
    /// An MP4 file.
    pub video: Option<PathBuf>,
    /// Frames per second of the video.
    pub fps: u32,
    /// The time label and colour bar.
    pub overlay: bool,
}

impl Default for OutputChoice {
    fn default() -> Self {
        OutputChoice { png: true, vtk: false, video: None, fps: 60, overlay: true }
    }
}

pub struct FrameOutputs {
    dir: PathBuf,
    choice: OutputChoice,
    size: u32,
    png: Option<FrameWriter>,
    vtk: Option<VtkSeries>,
    video: Option<VideoWriter>,
    /// Frames every sink took.
    submitted: Vec<u32>,
}

impl FrameOutputs {
    /// Starts the sinks (the folder exists; ffmpeg was checked before).
    pub fn new(dir: &Path, size: u32, choice: OutputChoice, threads: usize) -> anyhow::Result<FrameOutputs> {
        let video = match &choice.video {
            Some(path) => Some(VideoWriter::start(path, size, choice.fps)?),
            None => None,
        };
        Ok(FrameOutputs {
            dir: dir.to_path_buf(),
            size,
            png: choice.png.then(|| FrameWriter::new(dir, threads)),
            vtk: choice.vtk.then(|| VtkSeries::new(dir)),
            video,
            choice,
            submitted: Vec::new(),
        })
    }

    /// The file run.json lists for frame `index`: the PNG, else the .vtu, else none ("").
    pub fn frame_file(&self, index: u32) -> String {
        if self.choice.png {
            FrameWriter::frame_path(&self.dir, index).file_name().unwrap().to_string_lossy().into_owned()
        } else if self.choice.vtk {
            vtk::frame_name(index)
        } else {
            String::new()
        }
    }

    /// Hands frame `index` (time `t`, read-back `rgba`) to every sink; `colors` drew it
    /// from `sim`'s current state. Returns the colour range the frame shows.
    pub fn submit(
        &mut self,
        gpu: &Gpu,
        sim: &Simulation,
        colors: &ColorField,
        index: u32,
        t: f64,
        mut rgba: Vec<u8>,
    ) -> anyhow::Result<[f32; 2]> {
        let choice = colors.choice();
        let range = match choice.range {
            ColorRange::Fixed(lo, hi) => [lo, hi],
            ColorRange::Auto => colors.read_range(gpu)?,
        };
        if self.choice.overlay {
            let text = OverlayText { t, quantity: choice.by.name(), map: choice.map, range };
            overlay::draw(&mut rgba, self.size, &text);
        }
        if let Some(vtk) = &mut self.vtk {
            vtk.write(index, t, &read_particles(gpu, sim, colors))?;
        }
        if let Some(video) = &mut self.video {
            video.push(&rgba)?;
        }
        if let Some(png) = &self.png {
            png.submit(index, self.size, self.size, rgba)?;
        }
        self.submitted.push(index);
        Ok(range)
    }

    /// Waits for every sink. `written`: the frames that are whole in every output.
    pub fn finish(self) -> FinishReport {
        let mut report = match self.png {
            Some(png) => png.finish_report(),
            None => FinishReport { written: self.submitted.clone(), error: None },
        };
        if let Some(video) = self.video {
            if let Err(e) = video.finish() {
                report.error.get_or_insert(e);
            }
        }
        report
    }
}

/// Position, velocity, pressure (last solve) and density (of the drawn positions, from
/// `colors`) of every particle, by original id.
pub fn read_particles(gpu: &Gpu, sim: &Simulation, colors: &ColorField) -> Particles {
    let set = &sim.particles.sets[sim.current_set()];
    let n = sim.count() as usize;
    let parts =
        read_buffers(&gpu.device, &gpu.queue, &[&set.pos, &set.vel, &set.id, sim.pressure_buffer(), &colors.rho]);
    let pos: &[[f32; 2]] = bytemuck::cast_slice(&parts[0][..8 * n]);
    let vel: &[[f32; 2]] = bytemuck::cast_slice(&parts[1][..8 * n]);
    let ids: &[u32] = bytemuck::cast_slice(&parts[2][..4 * n]);
    let p: &[f32] = bytemuck::cast_slice(&parts[3][..4 * n]);
    let rho: &[f32] = bytemuck::cast_slice(&parts[4][..4 * n]);
    let mut out =
        Particles { pos: vec![[0.0; 2]; n], vel: vec![[0.0; 2]; n], pressure: vec![0.0; n], density: vec![0.0; n] };
    for (slot, &id) in ids.iter().enumerate() {
        let id = id as usize;
        out.pos[id] = pos[slot];
        out.vel[id] = vel[slot];
        out.pressure[id] = p[slot];
        out.density[id] = rho[slot];
    }
    out
}
