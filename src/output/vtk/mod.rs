//! ParaView output (`--vtk`): one VTK XML UnstructuredGrid file per frame
//! (`frame_NNNNN.vtu`) with the fluid particles — point arrays velocity, pressure,
//! density, vorticity (with `--color-by vorticity`) and id, in original particle-id
//! order, and the frame's time as field data `TimeValue` —; in a scene with solids,
//! `boundary.vtu`, written once before the first frame, with the boundary particles and
//! their velocity v_b; and `frames.pvd`, the collection that lists every file with its
//! time so ParaView opens the series. The text of the files is `text`'s.
//!
//! The boundary is a file of its own, not a second `<Piece>` of each frame: VTK's XML
//! readers take a file's pieces as parts of one dataset, concatenated, with the arrays of
//! the first piece (the fluid's pressure, density and id, which the boundary lacks), so
//! ParaView would show fluid and boundary as one grid. The .pvd lists `boundary.vtu` at
//! every time step, as part 1 named `boundary` beside the frame as part 0 named `fluid`:
//! ParaView's collection reader keeps only the datasets whose `timestep` is the one shown
//! and makes each a block named by its `name`, so every step is a multiblock of the two.
//! Written once, it holds no per-frame quantity (the boundary pressure p_b is not in it).
//! A scene without solids writes no boundary file and a .pvd of one dataset per step.
//!
//! Every file is written to a temporary name and renamed; the .pvd is rewritten after
//! every frame, so an interrupted run's collection lists exactly the files on disk.

mod text;

use std::path::{Path, PathBuf};

pub use text::{boundary_vtu_text, pvd_text, vtu_text, Boundary, Particles};

use crate::output::atomic;

/// The collection file's name.
pub const PVD_NAME: &str = "frames.pvd";

/// The boundary particles' file (scenes with solids).
pub const BOUNDARY_NAME: &str = "boundary.vtu";

/// `frame_NNNNN.vtu`.
pub fn frame_name(index: u32) -> String {
    format!("frame_{index:05}.vtu")
}

/// The series of one run: a .vtu per frame in `dir`, the boundary's .vtu where the scene
/// has solids, and the .pvd that lists them.
pub struct VtkSeries {
    dir: PathBuf,
    /// Whether `BOUNDARY_NAME` was written (and is listed at every step).
    boundary: bool,
    entries: Vec<(f64, String)>,
}

impl VtkSeries {
    /// Starts the series in `dir`; a non-empty `boundary` is written at once as
    /// `BOUNDARY_NAME`.
    pub fn new(dir: &Path, boundary: Boundary) -> anyhow::Result<VtkSeries> {
        let has_boundary = !boundary.is_empty();
        if has_boundary {
            atomic::write(&dir.join(BOUNDARY_NAME), boundary_vtu_text(boundary))?;
        }
        Ok(VtkSeries { dir: dir.to_path_buf(), boundary: has_boundary, entries: Vec::new() })
    }

    /// Writes frame `index` at time `t` and rewrites the .pvd.
    pub fn write(&mut self, index: u32, t: f64, p: &Particles) -> anyhow::Result<()> {
        let name = frame_name(index);
        atomic::write(&self.dir.join(&name), vtu_text(p, t))?;
        self.entries.push((t, name));
        atomic::write(&self.dir.join(PVD_NAME), pvd_text(&self.entries, self.boundary.then_some(BOUNDARY_NAME)))
    }

    /// The frames written so far.
    pub fn written(&self) -> usize {
        self.entries.len()
    }
}
