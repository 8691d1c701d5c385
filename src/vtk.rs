//! ParaView output: one VTK XML UnstructuredGrid (`.vtu`) per frame, the particles as
//! vertex cells with their fields, and a `.pvd` collection with the frame times. Written
//! by hand (ASCII): the Rust VTK crates are unmaintained, and the format is small.
//! The `.pvd` is rewritten after every frame, so a stopped run leaves a valid series.

use crate::schema::{Field, FieldType};
use crate::space::Vector;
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
    /// `history`: of a run resumed into this folder; the series keeps the frames its first
    /// part wrote before the resume (from its `.pvd`) and goes on after them.
    pub fn create(dir: &Path, history: Option<&crate::output::History>) -> anyhow::Result<Self> {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("cannot create the VTK folder {}", dir.display()))?;
        let mut written = Vec::new();
        if let Some(h) = history
            && let Ok(pvd) = std::fs::read_to_string(dir.join("particles.pvd"))
        {
            let attr = |line: &str, key: &str| -> Option<String> {
                let rest = line.split(&format!("{key}=\"")).nth(1)?;
                Some(rest.split('"').next()?.to_string())
            };
            for line in pvd.lines().filter(|l| l.contains("<DataSet")) {
                if let (Some(t), Some(file)) = (attr(line, "timestep"), attr(line, "file"))
                    && let Ok(t) = t.parse::<f64>()
                    && h.keeps_frame(t)
                {
                    written.push((t, file));
                }
            }
        }
        Ok(Self {
            dir: dir.to_path_buf(),
            written,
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
pub fn vtu<V: Vector>(frame: &Frame<V>) -> String {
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
    // Every field of the particle schema but the positions (VTK's points).
    for field in Field::ALL.into_iter().filter(|&f| f != Field::Position) {
        let values = frame.values(field);
        let (ty, comps) = match field.field_type() {
            FieldType::Vector => ("Float64", 3),
            FieldType::Scalar => ("Float64", 1),
            FieldType::Phase => ("Int32", 1),
            FieldType::Flag => ("UInt8", 1),
        };
        array(
            &mut s,
            ty,
            field.name(),
            comps,
            &mut (0..n).map(|i| match values.components(i) {
                (c, 2) => format!("{} {} 0", c[0], c[1]),
                (c, 3) => format!("{} {} {}", c[0], c[1], c[2]),
                (c, _) if field.field_type() == FieldType::Scalar => c[0].to_string(),
                (c, _) => (c[0] as u8).to_string(),
            }),
        );
    }
    // The body each particle belongs to (its index in the run header's bodies), −1 for
    // none: not in the particle schema (not a physical field), so written here.
    array(
        &mut s,
        "Int32",
        "body",
        1,
        &mut (0..n).map(|i| match frame.body_of(i) {
            crate::solver::NO_BODY => "-1".to_string(),
            b => b.to_string(),
        }),
    );
    s.push_str("      </PointData>\n      <Points>\n");
    array(
        &mut s,
        "Float64",
        "position",
        3,
        // z = 0 in 2-D.
        &mut frame.pos.iter().map(|p| match V::DIM {
            3 => format!("{} {} {}", p.x(), p.y(), p.axis(2)),
            _ => format!("{} {} 0", p.x(), p.y()),
        }),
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

impl<V: Vector> Consumer<V> for VtkWriter {
    fn on_frame(&mut self, f: &Frame<V>) -> anyhow::Result<()> {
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
