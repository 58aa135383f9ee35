//! Reading the CLI's result files (CSV, summary.json, VTU frames) and editing scene TOML.

use std::path::Path;

/// A CSV table of numbers with a header.
#[derive(Clone, Debug, Default)]
pub struct Table {
    pub header: Vec<String>,
    pub columns: Vec<Vec<f64>>,
}

impl Table {
    /// Parse CSV text (numbers only after the header; empty cells and `NaN` read as NaN; quoted
    /// header fields, e.g. a probe name with a comma, as the CLI writes them).
    pub fn parse(text: &str) -> Result<Table, String> {
        let mut reader = csv::ReaderBuilder::new().trim(csv::Trim::All).flexible(true).from_reader(text.as_bytes());
        let header: Vec<String> = reader.headers().map_err(|e| e.to_string())?.iter().map(str::to_string).collect();
        if header.is_empty() || header.iter().all(String::is_empty) {
            return Err("empty CSV".into());
        }
        let mut columns = vec![Vec::new(); header.len()];
        for (i, record) in reader.records().enumerate() {
            let record = record.map_err(|e| format!("row {}: {e}", i + 1))?;
            if record.len() != header.len() {
                return Err(format!("row {} has {} cells, header has {}", i + 1, record.len(), header.len()));
            }
            for (c, cell) in record.iter().enumerate() {
                let v = if cell.is_empty() {
                    f64::NAN
                } else {
                    cell.parse::<f64>().map_err(|e| format!("row {}, column {}: {e}", i + 1, header[c]))?
                };
                columns[c].push(v);
            }
        }
        Ok(Table { header, columns })
    }

    pub fn read(path: &Path) -> Result<Table, String> {
        let text = std::fs::read_to_string(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        Table::parse(&text).map_err(|e| format!("{}: {e}", path.display()))
    }

    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.header.iter().position(|h| h == name).map(|i| self.columns[i].as_slice())
    }

    /// CSV text with shortest round-trip number formatting (header fields quoted where needed).
    pub fn to_csv(&self) -> String {
        let rows = self.columns.iter().map(|c| c.len()).max().unwrap_or(0);
        let records = (0..rows)
            .map(|r| self.columns.iter().map(|c| c.get(r).map_or(String::new(), |v| format!("{v}"))).collect());
        csv_text(&self.header, records)
    }
}

/// CSV text of a header and rows of fields (quoted where CSV needs it).
pub fn csv_text(header: &[String], rows: impl IntoIterator<Item = Vec<String>>) -> String {
    let mut w = csv::Writer::from_writer(Vec::new());
    // Writing into memory cannot fail.
    let _ = w.write_record(header);
    for row in rows {
        let _ = w.write_record(&row);
    }
    String::from_utf8(w.into_inner().unwrap_or_default()).unwrap_or_default()
}

/// The summary.json of a run: the CLI's own serde type.
pub use origami_run::RunSummary as Summary;

/// Points (current positions) and quad cells of one VTU frame written by the CLI.
#[derive(Clone, Debug, Default)]
pub struct Frame {
    pub time: f64,
    pub points: Vec<[f64; 3]>,
    pub cells: Vec<[usize; 4]>,
}

/// The opening tag and the body of the `<DataArray … Name="name" …>` element.
fn data_array<'a>(xml: &'a str, name: &str) -> Option<(&'a str, &'a str)> {
    let key = format!("Name=\"{name}\"");
    let at = xml.find(&key)?;
    let tag_start = xml[..at].rfind('<')?;
    let open_end = at + xml[at..].find('>')? + 1;
    let close = open_end + xml[open_end..].find("</DataArray>")?;
    Some((&xml[tag_start..open_end], &xml[open_end..close]))
}

/// The numbers of a `<DataArray>`: ASCII, or inline binary as the CLI writes its frames (base64 of
/// a UInt64 little-endian byte count, then the little-endian Float64 / Int64 values).
fn array_values(tag: &str, body: &str) -> Result<Vec<f64>, String> {
    if !tag.contains("format=\"binary\"") {
        return body.split_whitespace().map(|x| x.parse::<f64>().map_err(|e| e.to_string())).collect();
    }
    use base64::Engine as _;
    let bytes = base64::engine::general_purpose::STANDARD.decode(body.trim()).map_err(|e| e.to_string())?;
    let data = bytes.get(8..).ok_or("binary array without its header")?;
    let count = u64::from_le_bytes(bytes[..8].try_into().map_err(|_| "header")?) as usize;
    if count != data.len() || data.len() % 8 != 0 {
        return Err(format!("binary array of {} bytes, header says {count}", data.len()));
    }
    let words = data.chunks_exact(8).map(|c| <[u8; 8]>::try_from(c).expect("8 bytes"));
    Ok(if tag.contains("type=\"Int64\"") {
        words.map(|w| i64::from_le_bytes(w) as f64).collect()
    } else if tag.contains("type=\"Float64\"") {
        words.map(f64::from_le_bytes).collect()
    } else {
        return Err(format!("unsupported binary array {tag}"));
    })
}

/// Parse a VTU frame the CLI writes (`Points`, `connectivity`, `TimeValue`; binary or ASCII arrays).
pub fn parse_vtu(xml: &str) -> Result<Frame, String> {
    let values = |name: &str| {
        let (tag, body) = data_array(xml, name).ok_or(format!("no {name} array"))?;
        array_values(tag, body).map_err(|e| format!("{name}: {e}"))
    };
    let pts = values("Points")?;
    let conn: Vec<usize> = values("connectivity")?.iter().map(|&c| c as usize).collect();
    let time = values("TimeValue").ok().and_then(|t| t.first().copied()).unwrap_or(f64::NAN);
    if pts.len() % 3 != 0 || conn.len() % 4 != 0 {
        return Err("points or cells of the wrong size".into());
    }
    let points: Vec<[f64; 3]> = pts.chunks(3).map(|c| [c[0], c[1], c[2]]).collect();
    let cells: Vec<[usize; 4]> = conn.chunks(4).map(|c| [c[0], c[1], c[2], c[3]]).collect();
    if cells.iter().flatten().any(|&n| n >= points.len()) {
        return Err("cell refers to a missing point".into());
    }
    Ok(Frame { time, points, cells })
}

/// Set `dotted.key` in a TOML table, creating intermediate tables.
pub fn set_key(table: &mut toml::Table, dotted: &str, value: toml::Value) {
    let mut parts: Vec<&str> = dotted.split('.').collect();
    let last = parts.pop().unwrap_or(dotted);
    let mut t = table;
    for p in parts {
        let entry = t.entry(p.to_string()).or_insert_with(|| toml::Value::Table(toml::Table::new()));
        if !entry.is_table() {
            *entry = toml::Value::Table(toml::Table::new());
        }
        t = entry.as_table_mut().expect("table");
    }
    t.insert(last.to_string(), value);
}

/// Remove `dotted.key` if present.
pub fn remove_key(table: &mut toml::Table, dotted: &str) {
    let mut parts: Vec<&str> = dotted.split('.').collect();
    let last = parts.pop().unwrap_or(dotted);
    let mut t = table;
    for p in parts {
        match t.get_mut(p).and_then(|v| v.as_table_mut()) {
            Some(x) => t = x,
            None => return,
        }
    }
    t.remove(last);
}

/// Read a quantity from a scene value: a number, or a string "number [units]" converted to SI by
/// the scene crate's units parser (the one the CLI reads scenes with).
pub fn quantity(v: &toml::Value) -> Option<f64> {
    match v {
        toml::Value::Float(f) => Some(*f),
        toml::Value::Integer(i) => Some(*i as f64),
        toml::Value::String(s) => origami_scene::units::parse_quantity(s).ok().map(|q| q.value),
        _ => None,
    }
}

/// Look up a dotted key.
pub fn get<'a>(table: &'a toml::Table, dotted: &str) -> Option<&'a toml::Value> {
    let mut parts = dotted.split('.').peekable();
    let mut t = table;
    while let Some(p) = parts.next() {
        let v = t.get(p)?;
        if parts.peek().is_none() {
            return Some(v);
        }
        t = v.as_table()?;
    }
    None
}

/// The component (0, 1, 2) along which gravity acts most strongly (−Z when absent).
pub fn vertical_axis(scene: &toml::Table) -> usize {
    let g = get(scene, "world.gravity")
        .and_then(|v| v.as_array())
        .map(|a| a.iter().map(|c| quantity(c).unwrap_or(0.0)).collect::<Vec<f64>>());
    match g {
        Some(g) if g.len() == 3 && g.iter().any(|c| *c != 0.0) => {
            (0..3).max_by(|&i, &j| g[i].abs().partial_cmp(&g[j].abs()).unwrap()).unwrap_or(2)
        }
        _ => 2,
    }
}

/// The probe to follow: a position probe named `tip` or `marker`, else the first position probe.
pub fn position_probe(scene: &toml::Table) -> Option<String> {
    let probes = scene.get("probes")?.as_array()?;
    let names: Vec<String> = probes
        .iter()
        .filter_map(|p| p.as_table())
        .filter(|p| p.get("kind").and_then(|k| k.as_str()).unwrap_or("position") == "position")
        .filter_map(|p| p.get("name").and_then(|n| n.as_str()).map(str::to_string))
        .collect();
    for pref in ["tip", "marker"] {
        if names.iter().any(|n| n == pref) {
            return Some(pref.to_string());
        }
    }
    names.into_iter().next()
}

/// Vertical displacement history of `probe` (position minus its first recorded position).
pub fn vertical_history(probes: &Table, probe: &str, axis: usize) -> Result<(Vec<f64>, Vec<f64>), String> {
    let comp = ["x", "y", "z"][axis];
    let t = probes.column("time").ok_or("probes.csv has no time column")?;
    let y = probes
        .column(&format!("{probe}.{comp}"))
        .ok_or_else(|| format!("probes.csv has no column {probe}.{comp} (header {:?})", probes.header))?;
    let y0 = *y.first().ok_or("probes.csv has no rows")?;
    // Keep one sample per time (sub-steps after a rejected step could repeat a time).
    let mut ts = Vec::with_capacity(t.len());
    let mut ys = Vec::with_capacity(t.len());
    for (&ti, &yi) in t.iter().zip(y) {
        if ts.last().is_some_and(|&l: &f64| ti <= l) {
            continue;
        }
        ts.push(ti);
        ys.push(yi - y0);
    }
    Ok((ts, ys))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_and_history() {
        let csv = "time,tip.x,tip.y,tip.z,crease.fold_angle\n0,1,0.5,0,1.0\n0.1,1,0.4,0,1.1\n0.2,0.9,0.2,0,\n";
        let t = Table::parse(csv).unwrap();
        assert_eq!(t.header.len(), 5);
        assert!(t.column("crease.fold_angle").unwrap()[2].is_nan());
        let (ts, ys) = vertical_history(&t, "tip", 1).unwrap();
        assert_eq!(ts, vec![0.0, 0.1, 0.2]);
        assert!((ys[2] + 0.3).abs() < 1e-15);
        assert!(vertical_history(&t, "nope", 1).is_err());
        let back = Table::parse(&t.to_csv()).unwrap();
        assert_eq!(back.columns[1], t.columns[1]);
        assert!(Table::parse("a,b\n1\n").is_err());
    }

    #[test]
    fn quoted_header_fields_and_units() {
        let t = Table::parse("time,\"a,b.x\"\n0,1\n0.5,\n").unwrap();
        assert_eq!(t.header, ["time", "a,b.x"]);
        assert_eq!(t.column("a,b.x").unwrap()[0], 1.0);
        assert!(t.column("a,b.x").unwrap()[1].is_nan());
        assert_eq!(Table::parse(&t.to_csv()).unwrap().header, t.header);
        let q = |s: &str| quantity(&toml::Value::String(s.into()));
        assert_eq!((q("2 ms"), q("5 mm"), q("3")), (Some(2e-3), Some(5e-3), Some(3.0)));
        assert_eq!(q("1 GPa"), Some(1e9), "every unit of the scene format");
        assert_eq!(q("1 furlong"), None);
    }

    #[test]
    fn vtu_frame() {
        let xml = r#"<VTKFile><UnstructuredGrid><FieldData>
      <DataArray type="Float64" Name="TimeValue" NumberOfTuples="1" format="ascii">0.25</DataArray>
    </FieldData><Piece NumberOfPoints="4" NumberOfCells="1"><Points>
        <DataArray type="Float64" Name="Points" NumberOfComponents="3" format="ascii">
          0 0 0 1 0 0 1 1 0 0 1 0.5
        </DataArray></Points><Cells>
        <DataArray type="Int64" Name="connectivity" format="ascii">
          0 1 2 3
        </DataArray></Cells></Piece></UnstructuredGrid></VTKFile>"#;
        let f = parse_vtu(xml).unwrap();
        assert_eq!(f.time, 0.25);
        assert_eq!(f.points.len(), 4);
        assert_eq!(f.points[3], [0.0, 1.0, 0.5]);
        assert_eq!(f.cells, vec![[0, 1, 2, 3]]);
    }

    #[test]
    fn binary_vtu_frame() {
        use base64::Engine as _;
        let b64 = |bytes: Vec<u8>| {
            let mut all = (bytes.len() as u64).to_le_bytes().to_vec();
            all.extend(bytes);
            base64::engine::general_purpose::STANDARD.encode(all)
        };
        let pts = b64([0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0, 0.5f64]
            .iter()
            .flat_map(|v| v.to_le_bytes())
            .collect());
        let conn = b64([0i64, 1, 2, 3].iter().flat_map(|v| v.to_le_bytes()).collect());
        let xml = format!(
            r#"<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian" header_type="UInt64">
      <DataArray type="Float64" Name="TimeValue" NumberOfTuples="1" format="ascii">0.25</DataArray>
        <DataArray type="Float64" Name="Points" NumberOfComponents="3" format="binary">
          {pts}
        </DataArray>
        <DataArray type="Int64" Name="connectivity" format="binary">
          {conn}
        </DataArray></VTKFile>"#
        );
        let f = parse_vtu(&xml).unwrap();
        assert_eq!(f.time, 0.25);
        assert_eq!(f.points[3], [0.0, 1.0, 0.5]);
        assert_eq!(f.cells, vec![[0, 1, 2, 3]]);
    }

    #[test]
    fn scene_editing() {
        let mut t: toml::Table = toml::from_str(
            "[world]\ngravity = [0, \"-9.81 m/s^2\", 0]\n[integrator]\nkind='newmark'\ntime_step='0.5 ms'\n\
             [[probes]]\nname='angle'\nkind='fold-angle'\nnodes='crease'\n[[probes]]\nname='marker'\nnodes='x'\n",
        )
        .unwrap();
        assert_eq!(vertical_axis(&t), 1);
        assert_eq!(position_probe(&t).as_deref(), Some("marker"));
        assert_eq!(quantity(get(&t, "integrator.time_step").unwrap()), Some(0.5e-3));
        set_key(&mut t, "integrator.rho_inf", toml::Value::Float(0.5));
        set_key(&mut t, "sheet.gauss_order", toml::Value::Integer(5));
        remove_key(&mut t, "integrator.kind");
        let text = toml::to_string(&t).unwrap();
        let back: toml::Table = toml::from_str(&text).unwrap();
        assert_eq!(get(&back, "sheet.gauss_order").unwrap().as_integer(), Some(5));
        assert!(get(&back, "integrator.kind").is_none());
        assert_eq!(vertical_axis(&toml::Table::new()), 2);
    }
}
