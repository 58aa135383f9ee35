//! Result files: buffered CSV tables, binary VTK XML frames (`.vtu`) and their `.pvd` series index.
//!
//! Writing stays off the critical path without ever leaving a broken file behind:
//!
//! * CSV rows go into a large buffer; the recorder flushes it at every frame boundary, at least
//!   every [`FLUSH_INTERVAL`] of wall time, and when the run ends (completed, failed or
//!   interrupted), so the table on disk always ends with a complete row.
//! * A frame is one binary VTU file (base64 inline data, `header_type="UInt64"`; ParaView and any
//!   VTK reader open it), complete on disk before the series lists it.
//! * The series index is a complete document after every frame: each new entry is written, together
//!   with the closing tags, over the previous closing tags in a single write, so adding a frame costs
//!   one small write however long the series is.

use crate::error::{Result, RunError};
use base64::Engine as _;
use std::fmt::Write as _;
use std::fs::File;
use std::io::{Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::time::Duration;

/// Buffer of each CSV table: rows reach the disk at frame boundaries, not one by one.
const CSV_BUFFER: usize = 1 << 16;

/// Longest wall time between two flushes of the CSV tables (when frames are rare or off).
pub const FLUSH_INTERVAL: Duration = Duration::from_millis(500);

/// A CSV table written row by row into a buffer (see [`Csv::flush`]).
pub struct Csv {
    path: PathBuf,
    out: csv::Writer<File>,
    field: String,
    rows: usize,
}

impl Csv {
    /// Create (truncate) `path` and write the header (fields quoted where CSV needs it, e.g. a
    /// probe name with a comma), flushed at once.
    pub fn create(path: &Path, header: &[String]) -> Result<Self> {
        let file = File::create(path).map_err(RunError::io(path))?;
        let out = csv::WriterBuilder::new().buffer_capacity(CSV_BUFFER).from_writer(file);
        let mut csv = Csv { path: path.to_path_buf(), out, field: String::new(), rows: 0 };
        csv.out.write_record(header).map_err(|e| csv.csv_error(e))?;
        csv.flush()?;
        Ok(csv)
    }

    fn csv_error(&self, source: csv::Error) -> RunError {
        RunError::Csv { path: self.path.clone(), source }
    }

    /// Append one row of numbers (shortest round-trip formatting) to the buffer.
    pub fn row(&mut self, values: &[f64]) -> Result<()> {
        for v in values {
            self.field.clear();
            push_number(&mut self.field, *v);
            self.out.write_field(&self.field).map_err(|e| self.csv_error(e))?;
        }
        self.out.write_record(None::<&[u8]>).map_err(|e| self.csv_error(e))?;
        self.rows += 1;
        Ok(())
    }

    /// Write the buffered rows to the file.
    pub fn flush(&mut self) -> Result<()> {
        self.out.flush().map_err(RunError::io(&self.path))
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

/// Write `contents` to a new file `path` (truncating an old one).
pub fn write_file(path: &Path, contents: &[u8]) -> Result<()> {
    File::create(path).and_then(|mut f| f.write_all(contents)).map_err(RunError::io(path))
}

/// Write `contents` to `path` atomically (temporary file in the same folder, then rename).
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<()> {
    let tmp = path.with_extension("tmp");
    File::create(&tmp).and_then(|mut f| f.write_all(contents).and(f.flush())).map_err(RunError::io(&tmp))?;
    std::fs::rename(&tmp, path).map_err(RunError::io(path))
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

/// VTK cell type of a four-node quadrilateral.
const VTK_QUAD: u8 = 9;

/// Appends one inline binary `<DataArray>`: base64 of (UInt64 byte count, little-endian values),
/// the header and the data in one base64 stream as VTK's own writer does for uncompressed data.
/// `fill` appends the values' little-endian bytes to the scratch buffer.
fn binary_array(
    out: &mut String,
    scratch: &mut Vec<u8>,
    ty: &str,
    name: &str,
    components: usize,
    fill: impl FnOnce(&mut Vec<u8>),
) {
    let _ = write!(out, "        <DataArray type=\"{ty}\" Name=\"{name}\"");
    if components > 1 {
        let _ = write!(out, " NumberOfComponents=\"{components}\"");
    }
    out.push_str(" format=\"binary\">\n          ");
    scratch.clear();
    scratch.extend_from_slice(&0u64.to_le_bytes());
    fill(scratch);
    let bytes = (scratch.len() - 8) as u64;
    scratch[..8].copy_from_slice(&bytes.to_le_bytes());
    base64::engine::general_purpose::STANDARD.encode_string(&scratch[..], out);
    out.push_str("\n        </DataArray>\n");
}

fn f64_bytes<'v>(values: impl Iterator<Item = &'v f64>) -> impl FnOnce(&mut Vec<u8>) {
    move |b: &mut Vec<u8>| values.for_each(|v| b.extend_from_slice(&finite(*v).to_le_bytes()))
}

/// The VTK XML UnstructuredGrid of one frame (VTK_QUAD cells), every array inline binary.
pub fn vtu(frame: &Frame<'_>, time: f64) -> String {
    let (np, nc) = (frame.points.len(), frame.cells.len());
    // base64 of 8 bytes a value: 7 points and displacements, 4 corners, 3 cell energies, offsets.
    let mut s = String::with_capacity(8 * 4 / 3 * (7 * np + 9 * nc) + 2048);
    let mut scratch = Vec::with_capacity(8 * (3 * np + 4 * nc) + 8);
    s.push_str("<?xml version=\"1.0\"?>\n");
    s.push_str(
        "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n",
    );
    s.push_str("  <UnstructuredGrid>\n");
    let _ = writeln!(
        s,
        "    <FieldData>\n      <DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" \
         format=\"ascii\">{}</DataArray>\n    </FieldData>",
        finite(time)
    );
    let _ = writeln!(s, "    <Piece NumberOfPoints=\"{np}\" NumberOfCells=\"{nc}\">");
    s.push_str("      <PointData Vectors=\"displacement\" Scalars=\"fold_angle\">\n");
    binary_array(&mut s, &mut scratch, "Float64", "displacement", 3, f64_bytes(frame.displacement.iter().flatten()));
    binary_array(&mut s, &mut scratch, "Float64", "fold_angle", 1, f64_bytes(frame.fold_angle.iter()));
    s.push_str("      </PointData>\n");
    s.push_str("      <CellData Scalars=\"strain_energy_density\">\n");
    for (name, values) in [
        ("strain_energy_density", frame.strain_energy_density),
        ("membrane_energy", frame.membrane_energy),
        ("bending_energy", frame.bending_energy),
    ] {
        binary_array(&mut s, &mut scratch, "Float64", name, 1, f64_bytes(values.iter()));
    }
    s.push_str("      </CellData>\n");
    s.push_str("      <Points>\n");
    binary_array(&mut s, &mut scratch, "Float64", "Points", 3, f64_bytes(frame.points.iter().flatten()));
    s.push_str("      </Points>\n");
    s.push_str("      <Cells>\n");
    binary_array(&mut s, &mut scratch, "Int64", "connectivity", 1, |b| {
        frame.cells.iter().flatten().for_each(|&n| b.extend_from_slice(&(n as i64).to_le_bytes()))
    });
    binary_array(&mut s, &mut scratch, "Int64", "offsets", 1, |b| {
        (1..=nc).for_each(|i| b.extend_from_slice(&(4 * i as i64).to_le_bytes()))
    });
    binary_array(&mut s, &mut scratch, "UInt8", "types", 1, |b| b.resize(b.len() + nc, VTK_QUAD));
    s.push_str("      </Cells>\n");
    s.push_str("    </Piece>\n");
    s.push_str("  </UnstructuredGrid>\n");
    s.push_str("</VTKFile>\n");
    s
}

const PVD_HEAD: &str =
    "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n";
const PVD_TAIL: &str = "  </Collection>\n</VTKFile>\n";

/// The `.pvd` collection listing the frames, complete on disk after every [`Series::add`].
pub struct Series {
    path: PathBuf,
    file: File,
    /// Where the closing tags start.
    tail_at: u64,
    text: String,
}

impl Series {
    /// Create (truncate) `path` as an empty collection.
    pub fn create(path: &Path) -> Result<Self> {
        let mut file = File::create(path).map_err(RunError::io(path))?;
        file.write_all(format!("{PVD_HEAD}{PVD_TAIL}").as_bytes()).map_err(RunError::io(path))?;
        Ok(Series { path: path.to_path_buf(), file, tail_at: PVD_HEAD.len() as u64, text: String::new() })
    }

    /// List the frame `file` (relative to the index) at `time`: one write of the entry and the
    /// closing tags over the previous closing tags.
    pub fn add(&mut self, time: f64, file: &str) -> Result<()> {
        self.text.clear();
        let _ =
            writeln!(self.text, "    <DataSet timestep=\"{}\" group=\"\" part=\"0\" file=\"{file}\"/>", finite(time));
        let entry = self.text.len() as u64;
        self.text.push_str(PVD_TAIL);
        self.file
            .seek(SeekFrom::Start(self.tail_at))
            .and_then(|_| self.file.write_all(self.text.as_bytes()))
            .map_err(RunError::io(&self.path))?;
        self.tail_at += entry;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_round_trip_and_keep_their_text() {
        for v in [0.0, -0.0, 1.0, 0.1, 1e-4, 9.999e-5, 1e15, 123456.789, -2.5e-300, f64::MAX, f64::MIN_POSITIVE] {
            let mut s = String::new();
            push_number(&mut s, v);
            assert_eq!(s.parse::<f64>().unwrap().to_bits(), v.to_bits(), "{s}");
        }
        let text = |v| {
            let mut s = String::new();
            push_number(&mut s, v);
            s
        };
        assert_eq!(text(1.0), "1");
        assert_eq!(text(1e-5), "1e-5");
        assert_eq!(text(0.25), "0.25");
    }

    /// The bytes of the inline binary array `Name="name"`: the UInt64 header, then the data.
    fn decoded(xml: &str, name: &str) -> Vec<u8> {
        let at = xml.find(&format!("Name=\"{name}\"")).unwrap();
        let open = &xml[..at].rfind('<').map(|i| &xml[i..]).unwrap();
        let tag = &open[..open.find('>').unwrap()];
        assert!(tag.contains("format=\"binary\""), "{tag}");
        let body = &open[tag.len() + 1..open.find("</DataArray>").unwrap()];
        let bytes = base64::engine::general_purpose::STANDARD.decode(body.trim()).unwrap();
        let count = u64::from_le_bytes(bytes[..8].try_into().unwrap()) as usize;
        assert_eq!(count, bytes.len() - 8, "{name}: header = byte count");
        bytes[8..].to_vec()
    }

    fn f64s(bytes: &[u8]) -> Vec<f64> {
        bytes.chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().unwrap())).collect()
    }

    #[test]
    fn binary_frame_decodes_to_the_values_written() {
        let points = [[0.1, -0.0, 1e-300], [f64::MAX, 2.5, -7.0], [1.0 / 3.0, 0.0, 5e-324]];
        let displacement = [[f64::NAN, 1.0, 2.0], [3.0, f64::INFINITY, 4.0], [5.0, 6.0, 7.0]];
        let cells = [[0, 1, 2, 0], [2, 1, 0, 1]];
        let frame = Frame {
            points: &points,
            displacement: &displacement,
            fold_angle: &[0.5, -0.25, 0.0],
            cells: &cells,
            strain_energy_density: &[1.0, 2.0],
            membrane_energy: &[3.0, 4.0],
            bending_energy: &[5.0, 6.0],
        };
        let xml = vtu(&frame, 0.125);
        assert!(xml.contains("version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\""));
        assert!(xml.contains("format=\"ascii\">0.125</DataArray>"), "TimeValue");
        let bits = |v: Vec<f64>| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        let written: Vec<f64> = points.iter().flatten().copied().collect();
        assert_eq!(bits(f64s(&decoded(&xml, "Points"))), bits(written), "positions bit for bit");
        // Non-finite values become 0 (ParaView's range would be useless otherwise).
        assert_eq!(f64s(&decoded(&xml, "displacement")), [0.0, 1.0, 2.0, 3.0, 0.0, 4.0, 5.0, 6.0, 7.0]);
        assert_eq!(f64s(&decoded(&xml, "fold_angle")), [0.5, -0.25, 0.0]);
        assert_eq!(f64s(&decoded(&xml, "bending_energy")), [5.0, 6.0]);
        let ints =
            |b: Vec<u8>| b.chunks_exact(8).map(|c| i64::from_le_bytes(c.try_into().unwrap())).collect::<Vec<_>>();
        assert_eq!(ints(decoded(&xml, "connectivity")), [0, 1, 2, 0, 2, 1, 0, 1]);
        assert_eq!(ints(decoded(&xml, "offsets")), [4, 8]);
        assert_eq!(decoded(&xml, "types"), [VTK_QUAD, VTK_QUAD]);
        // Well formed: quick-xml reads it to the end with every element closed.
        let mut reader = quick_xml::Reader::from_str(&xml);
        let mut depth = 0i32;
        loop {
            match reader.read_event().expect("well-formed XML") {
                quick_xml::events::Event::Start(_) => depth += 1,
                quick_xml::events::Event::End(_) => depth -= 1,
                quick_xml::events::Event::Eof => break,
                _ => {}
            }
        }
        assert_eq!(depth, 0);
    }

    #[test]
    fn series_is_complete_after_every_frame() {
        let dir = std::env::temp_dir().join(format!("origami-output-series-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("series.pvd");
        let mut s = Series::create(&path).unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), format!("{PVD_HEAD}{PVD_TAIL}"));
        s.add(0.0, "frames/frame_00000.vtu").unwrap();
        s.add(0.5, "frames/frame_00001.vtu").unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.starts_with(PVD_HEAD) && text.ends_with(PVD_TAIL), "{text}");
        assert_eq!(text.matches("<DataSet").count(), 2);
        assert!(text.contains("timestep=\"0.5\" group=\"\" part=\"0\" file=\"frames/frame_00001.vtu\"/>\n  </"));
        let _ = std::fs::remove_dir_all(&dir);
    }
}
