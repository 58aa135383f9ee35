//! Result files: streamed CSV tables, VTK XML frames (`.vtu`) and their `.pvd` series index.
//!
//! Every writer flushes after each row or frame, and the `.pvd` index is rewritten atomically
//! (written to a temporary file, then renamed) after every frame, so that whatever is on disk is
//! complete and readable even if the run stops abruptly.

use anyhow::{Context, Result};
use std::fmt::Write as _;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// A CSV table written row by row and flushed after every row.
pub struct Csv {
    path: PathBuf,
    out: BufWriter<File>,
    line: String,
    rows: usize,
}

impl Csv {
    /// Create (truncate) `path` and write the header.
    pub fn create(path: &Path, header: &[String]) -> Result<Self> {
        let file = File::create(path).with_context(|| format!("cannot create {}", path.display()))?;
        let mut csv = Csv { path: path.to_path_buf(), out: BufWriter::new(file), line: String::new(), rows: 0 };
        csv.out.write_all(header.join(",").as_bytes())?;
        csv.out.write_all(b"\n")?;
        csv.out.flush().with_context(|| format!("cannot write {}", csv.path.display()))?;
        Ok(csv)
    }

    /// Append one row of numbers (shortest round-trip formatting) and flush.
    pub fn row(&mut self, values: &[f64]) -> Result<()> {
        self.line.clear();
        for (i, v) in values.iter().enumerate() {
            if i > 0 {
                self.line.push(',');
            }
            push_number(&mut self.line, *v);
        }
        self.line.push('\n');
        self.out
            .write_all(self.line.as_bytes())
            .and_then(|_| self.out.flush())
            .with_context(|| format!("cannot write {}", self.path.display()))?;
        self.rows += 1;
        Ok(())
    }

    /// Data rows written so far.
    pub fn rows(&self) -> usize {
        self.rows
    }
}

/// Shortest round-trip text of a number: plain for 1e-4 ≤ |v| < 1e15 (and 0), else scientific.
pub fn push_number(out: &mut String, v: f64) {
    let a = v.abs();
    if v == 0.0 || (1e-4..1e15).contains(&a) || !v.is_finite() {
        let _ = write!(out, "{v}");
    } else {
        let _ = write!(out, "{v:e}");
    }
}

/// [`push_number`] into a new string.
pub fn number(v: f64) -> String {
    let mut s = String::new();
    push_number(&mut s, v);
    s
}

/// Write `contents` to `path` atomically (temporary file in the same folder, then rename).
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<()> {
    let tmp = path.with_extension("tmp");
    {
        let mut f = File::create(&tmp).with_context(|| format!("cannot create {}", tmp.display()))?;
        f.write_all(contents).with_context(|| format!("cannot write {}", tmp.display()))?;
        f.flush()?;
    }
    std::fs::rename(&tmp, path).with_context(|| format!("cannot rename {} to {}", tmp.display(), path.display()))
}

/// One frame's geometry and fields.
pub struct Frame<'a> {
    /// Current node positions.
    pub points: &'a [[f64; 3]],
    /// Displacement from the stress-free reference, per node.
    pub displacement: &'a [[f64; 3]],
    /// Mean fold angle of the crease nodes at each node (0 elsewhere), rad.
    pub fold_angle: &'a [f64],
    /// Four corner nodes per element (counter-clockwise in the flat pattern).
    pub cells: &'a [[usize; 4]],
    /// Element strain energy / reference area (J/m²).
    pub strain_energy_density: &'a [f64],
    /// Element membrane energy (J).
    pub membrane_energy: &'a [f64],
    /// Element bending energy (J).
    pub bending_energy: &'a [f64],
}

fn finite(v: f64) -> f64 {
    if v.is_finite() {
        v
    } else {
        0.0
    }
}

fn array(out: &mut String, ty: &str, name: &str, components: usize, values: impl Iterator<Item = String>) {
    let comps = if components > 1 { format!(" NumberOfComponents=\"{components}\"") } else { String::new() };
    let name = if name.is_empty() { String::new() } else { format!(" Name=\"{name}\"") };
    let _ = writeln!(out, "        <DataArray type=\"{ty}\"{name}{comps} format=\"ascii\">");
    let mut line = String::from("         ");
    for (i, v) in values.enumerate() {
        line.push(' ');
        line.push_str(&v);
        if i % 12 == 11 {
            out.push_str(&line);
            out.push('\n');
            line = String::from("         ");
        }
    }
    if line.trim().is_empty() {
        // nothing pending
    } else {
        out.push_str(&line);
        out.push('\n');
    }
    out.push_str("        </DataArray>\n");
}

/// The ASCII VTK XML UnstructuredGrid of one frame (VTK_QUAD cells).
pub fn vtu(frame: &Frame<'_>, time: f64) -> String {
    let mut s = String::with_capacity(64 * frame.points.len() + 128 * frame.cells.len() + 1024);
    s.push_str("<?xml version=\"1.0\"?>\n");
    s.push_str("<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n");
    s.push_str("  <UnstructuredGrid>\n");
    let _ = writeln!(
        s,
        "    <FieldData>\n      <DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" \
         format=\"ascii\">{}</DataArray>\n    </FieldData>",
        finite(time)
    );
    let _ =
        writeln!(s, "    <Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">", frame.points.len(), frame.cells.len());
    s.push_str("      <PointData Vectors=\"displacement\" Scalars=\"fold_angle\">\n");
    let vec3 = |p: &[[f64; 3]]| p.iter().flat_map(|x| x.map(|c| number(finite(c)))).collect::<Vec<_>>();
    array(&mut s, "Float64", "displacement", 3, vec3(frame.displacement).into_iter());
    array(&mut s, "Float64", "fold_angle", 1, frame.fold_angle.iter().map(|v| number(finite(*v))));
    s.push_str("      </PointData>\n");
    s.push_str("      <CellData Scalars=\"strain_energy_density\">\n");
    for (name, values) in [
        ("strain_energy_density", frame.strain_energy_density),
        ("membrane_energy", frame.membrane_energy),
        ("bending_energy", frame.bending_energy),
    ] {
        array(&mut s, "Float64", name, 1, values.iter().map(|v| number(finite(*v))));
    }
    s.push_str("      </CellData>\n");
    s.push_str("      <Points>\n");
    array(&mut s, "Float64", "Points", 3, vec3(frame.points).into_iter());
    s.push_str("      </Points>\n");
    s.push_str("      <Cells>\n");
    array(&mut s, "Int64", "connectivity", 1, frame.cells.iter().flat_map(|c| c.map(|n| n.to_string())));
    array(&mut s, "Int64", "offsets", 1, (1..=frame.cells.len()).map(|i| (4 * i).to_string()));
    array(&mut s, "UInt8", "types", 1, frame.cells.iter().map(|_| "9".to_string()));
    s.push_str("      </Cells>\n");
    s.push_str("    </Piece>\n");
    s.push_str("  </UnstructuredGrid>\n");
    s.push_str("</VTKFile>\n");
    s
}

/// The `.pvd` collection of the frames written so far (`(time, relative file)`).
pub fn pvd(frames: &[(f64, String)]) -> String {
    let mut s = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  \
         <Collection>\n",
    );
    for (t, file) in frames {
        let _ = writeln!(s, "    <DataSet timestep=\"{}\" group=\"\" part=\"0\" file=\"{file}\"/>", finite(*t));
    }
    s.push_str("  </Collection>\n</VTKFile>\n");
    s
}
