//! ParaView output (`--vtk`): one VTK XML UnstructuredGrid file per frame
//! (`frame_NNNNN.vtu`, ASCII, one vertex cell per particle, points at z = 0) with the
//! point arrays velocity (3 components, z = 0), pressure, density, vorticity (with
//! `--color-by vorticity`) and id, in original
//! particle-id order, plus the frame's time as field data `TimeValue`; and `frames.pvd`,
//! the collection that lists every file with its time so ParaView opens the series.
//! Values are written in Rust's shortest round-trip form, so reading them back as f32
//! gives the GPU's bits. Files are written to a temporary name and renamed.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::output::atomic;

/// The collection file's name.
pub const PVD_NAME: &str = "frames.pvd";

/// `frame_NNNNN.vtu`.
pub fn frame_name(index: u32) -> String {
    format!("frame_{index:05}.vtu")
}

/// Per-particle data of one frame, indexed by original particle id.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Particles {
    pub pos: Vec<[f32; 2]>,
    pub vel: Vec<[f32; 2]>,
    pub pressure: Vec<f32>,
    pub density: Vec<f32>,
    /// The SPH vorticity ω_i (the colour field's, with `--color-by vorticity`).
    pub vorticity: Option<Vec<f32>>,
}

/// The text of a .vtu file for `p` at time `t`.
pub fn vtu_text(p: &Particles, t: f64) -> String {
    let n = p.pos.len();
    assert!(p.vel.len() == n && p.pressure.len() == n && p.density.len() == n, "VTK arrays of unequal length");
    let mut s = String::with_capacity(n * 96 + 1024);
    s.push_str("<?xml version=\"1.0\"?>\n");
    s.push_str(
        "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n",
    );
    s.push_str("  <UnstructuredGrid>\n");
    s.push_str("    <FieldData>\n");
    let _ = writeln!(
        s,
        "      <DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">{t}</DataArray>"
    );
    s.push_str("    </FieldData>\n");
    let _ = writeln!(s, "    <Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{n}\">");
    s.push_str("      <PointData Scalars=\"pressure\" Vectors=\"velocity\">\n");
    array(
        &mut s,
        "Float32",
        "velocity",
        3,
        p.vel.iter().flat_map(|v| [v[0].to_string(), v[1].to_string(), "0".into()]),
    );
    array(&mut s, "Float32", "pressure", 1, p.pressure.iter().map(f32::to_string));
    array(&mut s, "Float32", "density", 1, p.density.iter().map(f32::to_string));
    if let Some(w) = &p.vorticity {
        assert_eq!(w.len(), n, "VTK arrays of unequal length");
        array(&mut s, "Float32", "vorticity", 1, w.iter().map(f32::to_string));
    }
    array(&mut s, "UInt32", "id", 1, (0..n).map(|i| i.to_string()));
    s.push_str("      </PointData>\n      <Points>\n");
    array(&mut s, "Float32", "Points", 3, p.pos.iter().flat_map(|x| [x[0].to_string(), x[1].to_string(), "0".into()]));
    s.push_str("      </Points>\n      <Cells>\n");
    array(&mut s, "Int64", "connectivity", 1, (0..n).map(|i| i.to_string()));
    array(&mut s, "Int64", "offsets", 1, (1..=n).map(|i| i.to_string()));
    // VTK_VERTEX = 1.
    array(&mut s, "UInt8", "types", 1, (0..n).map(|_| "1".to_string()));
    s.push_str("      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n");
    s
}

fn array(s: &mut String, ty: &str, name: &str, components: u32, values: impl Iterator<Item = String>) {
    let comps = if components > 1 { format!(" NumberOfComponents=\"{components}\"") } else { String::new() };
    let _ = writeln!(s, "        <DataArray type=\"{ty}\" Name=\"{name}\"{comps} format=\"ascii\">");
    let mut line = 0;
    s.push_str("         ");
    for v in values {
        s.push(' ');
        s.push_str(&v);
        line += 1;
        if line % (6 * components.max(1)) == 0 {
            s.push_str("\n         ");
        }
    }
    s.push_str("\n        </DataArray>\n");
}

/// The text of the .pvd collection of `(t, file)` entries.
pub fn pvd_text(entries: &[(f64, String)]) -> String {
    let mut s = String::from("<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n");
    for (t, file) in entries {
        let _ = writeln!(s, "    <DataSet timestep=\"{t}\" group=\"\" part=\"0\" file=\"{file}\"/>");
    }
    s.push_str("  </Collection>\n</VTKFile>\n");
    s
}

/// The series of one run: a .vtu per frame in `dir` and the .pvd that lists them.
pub struct VtkSeries {
    dir: PathBuf,
    entries: Vec<(f64, String)>,
}

impl VtkSeries {
    pub fn new(dir: &Path) -> VtkSeries {
        VtkSeries { dir: dir.to_path_buf(), entries: Vec::new() }
    }

    /// Writes frame `index` at time `t` and rewrites the .pvd (so an interrupted run's
    /// collection lists exactly the files on disk).
    pub fn write(&mut self, index: u32, t: f64, p: &Particles) -> anyhow::Result<()> {
        let name = frame_name(index);
        atomic::write(&self.dir.join(&name), vtu_text(p, t))?;
        self.entries.push((t, name));
        atomic::write(&self.dir.join(PVD_NAME), pvd_text(&self.entries))
    }

    /// The frames written so far.
    pub fn written(&self) -> usize {
        self.entries.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vtu_holds_every_array_and_the_collection_every_file() {
        let p = Particles {
            pos: vec![[0.5, 1.25], [3.0, 0.1]],
            vel: vec![[0.1, -0.2], [1e-8, 3.5]],
            pressure: vec![-0.25, 0.0],
            density: vec![1.0001, 0.9999],
            vorticity: None,
        };
        let text = vtu_text(&p, 0.5);
        assert!(!text.contains("Name=\"vorticity\""), "{text}");
        let with = vtu_text(&Particles { vorticity: Some(vec![-2.0, 0.5]), ..p.clone() }, 0.5);
        assert!(with.contains("Name=\"vorticity\"") && with.contains(" -2 0.5\n"), "{with}");
        assert!(text.contains("<Piece NumberOfPoints=\"2\" NumberOfCells=\"2\">"), "{text}");
        for name in ["velocity", "pressure", "density", "id", "Points", "connectivity", "offsets", "types"] {
            assert!(text.contains(&format!("Name=\"{name}\"")), "{name} missing: {text}");
        }
        assert!(text.contains(" 0.1 -0.2 0 0.00000001 3.5 0\n"), "{text}");
        assert!(text.contains(" 0.5 1.25 0 3 0.1 0\n"), "{text}");
        assert!(text.contains(">0.5</DataArray>"), "the time as field data: {text}");
        let pvd = pvd_text(&[(0.0, frame_name(0)), (0.25, frame_name(1))]);
        assert!(pvd.contains("<DataSet timestep=\"0.25\" group=\"\" part=\"0\" file=\"frame_00001.vtu\"/>"), "{pvd}");
    }
}
