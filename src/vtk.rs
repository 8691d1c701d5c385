//! ParaView output: one VTK XML UnstructuredGrid (`.vtu`) per frame, the particles as
//! vertex cells with their fields, and a `.pvd` collection with the frame times. Written
//! by hand (ASCII): the Rust VTK crates are unmaintained, and the format is small.
//! The `.pvd` is rewritten after every frame, so a stopped run leaves a valid series.

use crate::stream::{Consumer, Frame};
use anyhow::Context;
use std::fmt::Write as _;
use std::io::Write;
use std::path::{Path, PathBuf};

pub struct VtkWriter {
    dir: PathBuf,
    /// (time, file name) of each frame written.
    written: Vec<(f64, String)>,
}

impl VtkWriter {
    pub fn create(dir: &Path) -> anyhow::Result<Self> {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("cannot create the VTK folder {}", dir.display()))?;
        Ok(Self {
            dir: dir.to_path_buf(),
            written: Vec::new(),
        })
    }

    fn write_pvd(&self) -> anyhow::Result<()> {
        let mut s = String::from(
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n",
        );
        for (t, file) in &self.written {
            let _ = writeln!(
                s,
                "    <DataSet timestep=\"{t}\" group=\"\" part=\"0\" file=\"{file}\"/>"
            );
        }
        s.push_str("  </Collection>\n</VTKFile>\n");
        let path = self.dir.join("particles.pvd");
        let tmp = self.dir.join("particles.pvd.tmp");
        std::fs::write(&tmp, s).with_context(|| format!("cannot write {}", tmp.display()))?;
        std::fs::rename(&tmp, &path).with_context(|| format!("cannot write {}", path.display()))
    }
}

/// The `.vtu` text of one frame.
pub fn vtu(frame: &Frame) -> String {
    let n = frame.pos.len();
    let mut s = String::with_capacity(n * 160);
    s.push_str("<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n");
    let _ = writeln!(
        s,
        "  <UnstructuredGrid>\n    <FieldData>\n      <DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">{}</DataArray>\n    </FieldData>",
        frame.time
    );
    let _ = writeln!(
        s,
        "    <Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{n}\">"
    );
    s.push_str("      <PointData Scalars=\"pressure\" Vectors=\"velocity\">\n");
    let array = |s: &mut String,
                 ty: &str,
                 name: &str,
                 comps: usize,
                 values: &mut dyn Iterator<Item = String>| {
        let _ = writeln!(
            s,
            "        <DataArray type=\"{ty}\" Name=\"{name}\" NumberOfComponents=\"{comps}\" format=\"ascii\">"
        );
        for v in values {
            s.push_str(&v);
            s.push('\n');
        }
        s.push_str("        </DataArray>\n");
    };
    array(
        &mut s,
        "Float64",
        "velocity",
        3,
        &mut frame.vel.iter().map(|v| format!("{} {} 0", v.x, v.y)),
    );
    array(
        &mut s,
        "Float64",
        "pressure",
        1,
        &mut frame.pressure.iter().map(|p| p.to_string()),
    );
    array(
        &mut s,
        "Int32",
        "phase",
        1,
        &mut frame.kind.iter().map(|k| (*k as u8).to_string()),
    );
    array(
        &mut s,
        "Float64",
        "number_density",
        1,
        &mut frame.number_density.iter().map(|v| v.to_string()),
    );
    array(
        &mut s,
        "Float64",
        "concentration",
        1,
        &mut frame.concentration.iter().map(|v| v.to_string()),
    );
    array(
        &mut s,
        "UInt8",
        "free_surface",
        1,
        &mut frame.free_surface.iter().map(|f| u8::from(*f).to_string()),
    );
    s.push_str("      </PointData>\n      <Points>\n");
    array(
        &mut s,
        "Float64",
        "position",
        3,
        &mut frame.pos.iter().map(|p| format!("{} {} 0", p.x, p.y)),
    );
    s.push_str("      </Points>\n      <Cells>\n");
    array(
        &mut s,
        "Int64",
        "connectivity",
        1,
        &mut (0..n).map(|i| i.to_string()),
    );
    array(
        &mut s,
        "Int64",
        "offsets",
        1,
        &mut (1..=n).map(|i| i.to_string()),
    );
    // VTK_VERTEX = 1: each particle is a cell of its own.
    array(
        &mut s,
        "UInt8",
        "types",
        1,
        &mut (0..n).map(|_| "1".to_string()),
    );
    s.push_str("      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n");
    s
}

impl Consumer for VtkWriter {
    fn on_frame(&mut self, f: &Frame) -> anyhow::Result<()> {
        let name = format!("particles_{:05}.vtu", self.written.len());
        let path = self.dir.join(&name);
        let mut out = std::io::BufWriter::new(
            std::fs::File::create(&path)
                .with_context(|| format!("cannot create {}", path.display()))?,
        );
        out.write_all(vtu(f).as_bytes())
            .with_context(|| format!("cannot write {}", path.display()))?;
        out.flush()
            .with_context(|| format!("cannot write {}", path.display()))?;
        self.written.push((f.time, name));
        self.write_pvd()
    }
}
