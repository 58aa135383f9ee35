//! End-to-end tests of the `origami` binary on small versions of the paper scenes: output files,
//! templates, invalid scenes (exit 2, key and line named) and a diverging run (exit 1, output kept).

mod common;

use common::{origami, read_csv as csv, run_scene_file, simple_fold, stderr, stdout, summary, PET_SHEET};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Output;

fn temp_dir(name: &str) -> PathBuf {
    common::temp_dir("origami-cli-tests", name)
}

/// Write `scene` into `dir/scene.toml` and run it into `dir/out`.
fn run_scene(dir: &Path, scene: &str) -> (Output, PathBuf) {
    let out = dir.join("out");
    (run_scene_file(&dir.join("scene.toml"), scene, &out), out)
}

/// A VTK XML file read with quick-xml, which also checks that it is well formed.
struct Vtk {
    /// Name and attributes of the root element.
    root: (String, BTreeMap<String, String>),
    /// Attributes of the `<Piece>` (empty if none).
    piece: BTreeMap<String, String>,
    /// Every `<DataArray>`: attributes and decoded values.
    arrays: Vec<(BTreeMap<String, String>, Vec<f64>)>,
    /// Attributes of every `<DataSet/>` (a `.pvd` collection).
    datasets: Vec<BTreeMap<String, String>>,
}

fn attributes(e: &quick_xml::events::BytesStart<'_>) -> BTreeMap<String, String> {
    e.attributes()
        .map(|a| {
            let a = a.expect("a well-formed attribute");
            (
                String::from_utf8(a.key.as_ref().to_vec()).unwrap(),
                a.normalized_value(quick_xml::XmlVersion::Explicit1_0).unwrap().into_owned(),
            )
        })
        .collect()
}

/// The values of a `<DataArray>`: ASCII, or inline binary as the frames are written — base64 of
/// one stream of a UInt64 little-endian byte count followed by the little-endian values.
fn decode_array(attrs: &BTreeMap<String, String>, text: &str, header_type: Option<&str>) -> Vec<f64> {
    let name = attrs.get("Name").map_or("?", String::as_str);
    let ty = attrs["type"].as_str();
    match attrs["format"].as_str() {
        "ascii" => text.split_whitespace().map(|v| v.parse().unwrap()).collect(),
        "binary" => {
            assert_eq!(header_type, Some("UInt64"), "{name}: a binary array needs header_type UInt64");
            use base64::Engine as _;
            let bytes = base64::engine::general_purpose::STANDARD.decode(text.trim()).expect("valid base64");
            assert!(bytes.len() >= 8, "{name}: header");
            let count = u64::from_le_bytes(bytes[..8].try_into().unwrap()) as usize;
            let data = &bytes[8..];
            assert_eq!(count, data.len(), "{name}: the header is the byte count of the data");
            match ty {
                "Float64" => data.chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().unwrap())).collect(),
                "Int64" => data.chunks_exact(8).map(|c| i64::from_le_bytes(c.try_into().unwrap()) as f64).collect(),
                "UInt8" => data.iter().map(|&b| b as f64).collect(),
                other => panic!("{name}: unexpected type {other}"),
            }
        }
        other => panic!("{name}: unexpected format {other}"),
    }
}

fn read_vtk(path: &Path) -> Vtk {
    use quick_xml::events::Event;
    let xml = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(xml.starts_with("<?xml"), "XML declaration");
    let mut reader = quick_xml::Reader::from_str(&xml);
    let mut vtk = Vtk { root: Default::default(), piece: BTreeMap::new(), arrays: Vec::new(), datasets: Vec::new() };
    let mut open: Vec<String> = Vec::new();
    let mut array: Option<(BTreeMap<String, String>, String)> = None;
    loop {
        let event = reader
            .read_event()
            .unwrap_or_else(|e| panic!("{}: not well-formed at {}: {e}", path.display(), reader.error_position()));
        match event {
            Event::Decl(_) => assert!(open.is_empty()),
            Event::Start(e) | Event::Empty(e) if open.is_empty() => {
                assert!(vtk.root.0.is_empty(), "one root element");
                vtk.root = (String::from_utf8(e.name().as_ref().to_vec()).unwrap(), attributes(&e));
                open.push(vtk.root.0.clone());
            }
            Event::Start(e) => {
                let name = String::from_utf8(e.name().as_ref().to_vec()).unwrap();
                match name.as_str() {
                    "DataArray" => array = Some((attributes(&e), String::new())),
                    "Piece" => vtk.piece = attributes(&e),
                    _ => {}
                }
                open.push(name);
            }
            Event::Empty(e) => {
                if e.name().as_ref() == b"DataSet" {
                    vtk.datasets.push(attributes(&e));
                }
            }
            Event::Text(t) => match &mut array {
                Some((_, text)) => text.push_str(&t.decode().unwrap()),
                None => assert!(t.decode().unwrap().trim().is_empty(), "no stray text"),
            },
            Event::End(e) => {
                let name = open.pop().expect("an open element");
                assert_eq!(e.name().as_ref(), name.as_bytes());
                if name == "DataArray" {
                    let (attrs, text) = array.take().unwrap();
                    let values = decode_array(&attrs, &text, vtk.root.1.get("header_type").map(String::as_str));
                    vtk.arrays.push((attrs, values));
                }
            }
            Event::Eof => break,
            other => panic!("{}: unexpected {other:?}", path.display()),
        }
    }
    assert!(open.is_empty(), "{}: every element closed: {open:?}", path.display());
    vtk
}

impl Vtk {
    /// The values of the array `Name="name"`, checked against its `NumberOfComponents`.
    fn array(&self, name: &str) -> &[f64] {
        let (attrs, values) = self
            .arrays
            .iter()
            .find(|(a, _)| a.get("Name").is_some_and(|n| n == name))
            .unwrap_or_else(|| panic!("{name}"));
        let components: usize = attrs.get("NumberOfComponents").map_or(1, |c| c.parse().unwrap());
        assert_eq!(values.len() % components, 0, "{name}: whole tuples");
        values
    }
}

/// Checks one `.vtu` frame; returns (points, cells).
fn check_vtu(path: &Path) -> (usize, usize) {
    let vtk = read_vtk(path);
    assert_eq!(vtk.root.0, "VTKFile");
    let root = &vtk.root.1;
    assert_eq!(root["type"], "UnstructuredGrid");
    assert_eq!(root["byte_order"], "LittleEndian");
    assert_eq!(root["version"], "1.0", "header_type needs file version 1.0");
    let points: usize = vtk.piece["NumberOfPoints"].parse().unwrap();
    let cells: usize = vtk.piece["NumberOfCells"].parse().unwrap();
    for (attrs, _) in &vtk.arrays {
        if attrs["Name"] != "TimeValue" {
            assert_eq!(attrs["format"], "binary", "{}: binary frames", attrs["Name"]);
        }
    }
    assert_eq!(vtk.array("TimeValue").len(), 1);
    assert_eq!(vtk.array("Points").len(), 3 * points);
    assert_eq!(vtk.array("displacement").len(), 3 * points);
    assert_eq!(vtk.array("fold_angle").len(), points);
    let conn = vtk.array("connectivity");
    assert_eq!(conn.len(), 4 * cells);
    assert!(conn.iter().all(|&n| n >= 0.0 && (n as usize) < points), "connectivity within the points");
    let offsets = vtk.array("offsets");
    assert_eq!(offsets, (1..=cells).map(|i| (4 * i) as f64).collect::<Vec<_>>());
    let types = vtk.array("types");
    assert!(types.len() == cells && types.iter().all(|&t| t == 9.0), "VTK_QUAD cells");
    for name in ["strain_energy_density", "membrane_energy", "bending_energy"] {
        let v = vtk.array(name);
        assert_eq!(v.len(), cells, "{name}");
        assert!(v.iter().all(|e| e.is_finite() && *e >= 0.0), "{name} finite, non-negative");
    }
    (points, cells)
}

/// Checks the series index and every frame it lists; returns the frames' (time, file).
fn series(out: &Path, points: usize, cells: usize) -> Vec<(f64, String)> {
    let pvd = read_vtk(&out.join("series.pvd"));
    assert_eq!(pvd.root.0, "VTKFile");
    assert_eq!(pvd.root.1["type"], "Collection");
    let frames: Vec<(f64, String)> =
        pvd.datasets.iter().map(|d| (d["timestep"].parse().unwrap(), d["file"].clone())).collect();
    assert!(!frames.is_empty());
    assert!(frames.windows(2).all(|w| w[1].0 > w[0].0), "increasing frame times");
    for (t, f) in &frames {
        assert_eq!(check_vtu(&out.join(f)), (points, cells), "{f}");
        assert_eq!(read_vtk(&out.join(f)).array("TimeValue"), [*t], "{f}: its time");
    }
    let on_disk = std::fs::read_dir(out.join("frames")).unwrap().count();
    assert_eq!(on_disk, frames.len(), "every frame on disk is in the series");
    frames
}

/// Checks the series index and every frame it lists; returns the number of frames.
fn check_series(out: &Path, points: usize, cells: usize) -> usize {
    series(out, points, cells).len()
}

#[test]
fn simple_fold_run_writes_every_output() {
    let dir = temp_dir("simple_fold");
    let (o, out) = run_scene(&dir, &simple_fold("[2, 2]", "0.5 ms", "5 ms", ""));
    assert!(o.status.success(), "run failed: {}", stderr(&o));
    let line = stdout(&o);
    assert!(line.starts_with("completed: 0.005 s simulated in 10 steps (0 rejected)"), "{line}");
    assert!(line.contains("results in"), "{line}");
    assert!(line.contains(" wall time ") && line.contains(" s (output "), "the run prints its wall time: {line}");

    let (header, rows) = csv(&out.join("probes.csv"));
    assert_eq!(header, ["time", "marker.x", "marker.y", "marker.z", "crease.fold_angle"]);
    assert_eq!(rows.len(), 11, "initial state + 10 steps");
    assert_eq!(rows[0][0], 0.0);
    assert!((rows[10][0] - 0.005).abs() < 1e-12);
    // Initial state: the marker at the bottom-edge midpoint of the stress-free fold, 60° crease.
    assert!((rows[0][4] - 60f64.to_radians()).abs() < 1e-9, "rest fold angle {}", rows[0][4]);
    assert!(rows[10][3] < rows[0][3], "the payload falls");

    let (eh, erows) = csv(&out.join("energy.csv"));
    assert_eq!(
        eh,
        ["time", "kinetic", "membrane", "bending", "crease", "gravity", "dissipated", "actuator_work", "total_balance"]
    );
    assert_eq!(erows.len(), 11);
    let last = &erows[10];
    assert!(last[1] > 0.0 && last[5] < 0.0, "kinetic energy from lost potential");
    assert!(last[6] >= 0.0, "dissipation is non-negative");
    let sum = last[1] + last[2] + last[3] + last[4] + last[5] + last[6] - last[7];
    assert!((sum - last[8]).abs() <= 1e-12 * last[5].abs().max(1e-30) + 1e-18);
    // Energy balance: the drift is small against the energy exchanged.
    assert!(last[8].abs() < 0.05 * last[5].abs(), "balance {} vs gravity {}", last[8], last[5]);

    let s = summary(&out);
    assert_eq!(s["status"], "completed");
    assert_eq!(s["title"], "small simple fold");
    assert_eq!(s["accepted_steps"], 10);
    assert_eq!(s["rejected_steps"], 0);
    assert!(s["newton_iterations"].as_u64().unwrap() >= 10);
    assert!(s["factorizations"].as_u64().unwrap() >= 1);
    assert_eq!(s["dof_total"], 144);
    assert_eq!(s["dof_free"], 117);
    assert!((s["final_time"].as_f64().unwrap() - 0.005).abs() < 1e-12);
    let effects: Vec<&str> = s["effects"].as_array().unwrap().iter().map(|e| e.as_str().unwrap()).collect();
    assert_eq!(effects, ["membrane", "bending", "gravity", "masses", "crease_springs", "crease_damping"]);
    assert!(s["notes"].as_array().unwrap().is_empty());
    assert!(s["condition_estimate"].as_f64().unwrap() > 1.0);
    for k in ["assembly", "factorization", "solve", "output", "output_thread", "output_files", "total"] {
        assert!(s["wall_time_s"][k].as_f64().unwrap() >= 0.0, "{k}");
    }
    assert!(s["failure"].is_null());

    // 2 × 2 plates per facet: 15 nodes, 8 cells; frames at 0, 1, …, 5 ms.
    assert_eq!(check_series(&out, 15, 8), 6);
    // The frames hold the positions the probes saw, bit for bit (the marker is one node), and
    // displacement = position − reference (the first frame is the reference state).
    let frames = series(&out, 15, 8);
    let reference = read_vtk(&out.join(&frames[0].1)).array("Points").to_vec();
    assert!(read_vtk(&out.join(&frames[0].1)).array("displacement").iter().all(|&d| d == 0.0));
    for (t, f) in &frames {
        let row = rows.iter().find(|r| r[0] == *t).unwrap_or_else(|| panic!("a probe row at t = {t}"));
        let vtk = read_vtk(&out.join(f));
        let (p, d) = (vtk.array("Points"), vtk.array("displacement"));
        assert!(p.chunks(3).any(|x| x == &row[1..4]), "{f}: the marker at {:?}", &row[1..4]);
        for i in 0..p.len() {
            assert!((p[i] - d[i] - reference[i]).abs() <= 1e-15, "{f}: displacement {i}");
        }
    }
    assert_eq!(s["frames"], 6);
}

#[test]
fn rigid_pendulum_without_vtk() {
    let dir = temp_dir("rigid_pendulum");
    let scene = r#"
[sheet]
youngs_modulus = "2e14 Pa"
poisson_ratio = 0.3
thickness = "0.01 m"
density = "7850 kg/m^3"
[pattern]
kind = "plate"
size = ["1 m", "0.1 m"]
elements = [2, 1]
[[supports]]
nodes = { near = [0, "0.05 m", 0] }
kind = "pinned"
[[connectors]]
kind = "tsda-ground"
nodes = { near = [0, "0.05 m", 0] }
stiffness = "1000 N*m/rad"
axis = [0, 0, 1]
[world]
gravity = [0, -9.81, 0]
[effects]
gravity = true
connectors = true
[integrator]
kind = "generalized-alpha"
time_step = "1 ms"
duration = "20 ms"
[[probes]]
name = 'tip, "end"'          # a comma and quotes: the CSV header quotes them
nodes = { near = ["1 m", "0.05 m", 0] }
[output]
vtk = false
"#;
    let (o, out) = run_scene(&dir, scene);
    assert!(o.status.success(), "{}", stderr(&o));
    let (header, rows) = csv(&out.join("probes.csv"));
    assert_eq!(header, ["time", "tip, \"end\".x", "tip, \"end\".y", "tip, \"end\".z"]);
    let text = std::fs::read_to_string(out.join("probes.csv")).unwrap();
    assert_eq!(text.lines().next(), Some(r#"time,"tip, ""end"".x","tip, ""end"".y","tip, ""end"".z""#));
    assert_eq!(rows.len(), 21);
    assert!(rows[20][2] < 0.05, "the tip swings down");
    assert!(!out.join("frames").exists() && !out.join("series.pvd").exists());
    let s = summary(&out);
    assert_eq!(s["frames"], 0);
    assert_eq!(s["effects"], serde_json::json!(["membrane", "bending", "gravity", "connectors"]));
}

#[test]
fn soft_pendulum_newmark_modified_newton() {
    let dir = temp_dir("soft_pendulum");
    let scene = r#"
[sheet]
youngs_modulus = "1 MPa"
poisson_ratio = 0.47
thickness = "1 mm"
density = "1100 kg/m^3"
[pattern]
kind = "plate"
size = ["100 mm", "100 mm"]
elements = [2, 2]
[[supports]]
nodes = "corner-x0y0"
kind = "pinned"
[[supports]]
nodes = "corner-x0y1"
kind = "pinned"
[[connectors]]
kind = "tsda-ground"
nodes = "corner-x0y0"
stiffness = "0.1 N*mm/rad"
damping = "0.001 N*mm*s/rad"
axis = [0, 1, 0]
[[connectors]]
kind = "tsda-ground"
nodes = "corner-x0y1"
stiffness = "0.1 N*mm/rad"
damping = "0.001 N*mm*s/rad"
axis = [0, 1, 0]
[world]
gravity = [0, 0, -9.81]
[effects]
gravity = true
connectors = true
[integrator]
kind = "newmark"
time_step = "1 ms"
duration = "20 ms"
newton = "modified"
[[probes]]
name = "tip"
nodes = { near = ["100 mm", "50 mm", 0] }
[[probes]]
name = "edge"
nodes = "edge-x1"
[output]
frame_interval = "10 ms"
"#;
    let (o, out) = run_scene(&dir, scene);
    assert!(o.status.success(), "{}", stderr(&o));
    let (header, rows) = csv(&out.join("probes.csv"));
    assert_eq!(header.len(), 7);
    assert_eq!(rows.len(), 21);
    // The edge probe is the mean of its three nodes: its y is the plate's mid-line.
    assert!((rows[0][5] - 0.05).abs() < 1e-12);
    assert!(rows[20][3] < 0.0, "the free edge falls");
    let (_, e) = csv(&out.join("energy.csv"));
    assert!(e[20][6] > 0.0, "connector dampers dissipate");
    let s = summary(&out);
    assert_eq!(s["integrator"]["kind"], "newmark");
    assert_eq!(s["integrator"]["newton"], "modified");
    assert!(s["factorizations"].as_u64().unwrap() < s["newton_iterations"].as_u64().unwrap());
    // Frames at 0, 10, 20 ms.
    assert_eq!(check_series(&out, 9, 4), 3);
}

#[test]
fn miura_small_run() {
    let dir = temp_dir("miura");
    let scene = r#"
[sheet]
youngs_modulus = "7.09 GPa"
poisson_ratio = 0.187
thickness = "0.127 mm"
density = "1384 kg/m^3"
[pattern]
kind = "miura-ori"
cells = [1, 1]
a = "20 mm"
b = "20 mm"
gamma = "60 deg"
zigzag_fold_angle = "80 deg"
elements_per_facet = [1, 1]
[creases]
stiffness_per_length = "0.188 N/rad"
damping_per_node = "2e-5 N*mm*s/rad"
[[supports]]
nodes = "corner-00"
kind = "pinned"
[[supports]]
nodes = "corner-10"
kind = "pinned"
[[masses]]
nodes = "corner-01"
mass = "40.56 g"
[effects]
gravity = true
masses = true
crease_springs = true
crease_damping = true
[integrator]
kind = "generalized-alpha"
time_step = "0.2 ms"
duration = "2 ms"
[[probes]]
name = "payload"
nodes = "corner-01"
[[probes]]
name = "zigzag"
kind = "fold-angle"
nodes = "zigzag-creases"
[output]
frame_interval = "1 ms"
"#;
    let (o, out) = run_scene(&dir, scene);
    assert!(o.status.success(), "{}", stderr(&o));
    let (header, rows) = csv(&out.join("probes.csv"));
    assert_eq!(header, ["time", "payload.x", "payload.y", "payload.z", "zigzag.fold_angle"]);
    assert_eq!(rows.len(), 11);
    assert!((rows[0][4].abs() - 80f64.to_radians()).abs() < 1e-6, "zigzag rest angle {}", rows[0][4]);
    // 1 × 1 cell of 2 × 2 facets, one plate each: 9 nodes, 4 cells; frames at 0, 1, 2 ms.
    assert_eq!(check_series(&out, 9, 4), 3);
}

#[test]
fn static_run_has_one_row_per_load_step() {
    let dir = temp_dir("static");
    let scene = r#"
[sheet]
youngs_modulus = "7.09 GPa"
poisson_ratio = 0.187
thickness = "1 mm"
density = "1384 kg/m^3"
[pattern]
kind = "plate"
size = ["40 mm", "20 mm"]
elements = [2, 1]
[[supports]]
nodes = "edge-x0"
kind = "clamped"
[[loads]]
kind = "force"
nodes = "edge-x1"
force = [0, 0, "-1 mN"]
[effects]
gravity = true
loads = true
[integrator]
kind = "static"
load_steps = 4
[[probes]]
name = "tip"
nodes = "edge-x1"
"#;
    let (o, out) = run_scene(&dir, scene);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).starts_with("completed: 1 load factor in 4 load levels"), "{}", stdout(&o));
    let (_, rows) = csv(&out.join("probes.csv"));
    let times: Vec<f64> = rows.iter().map(|r| r[0]).collect();
    assert_eq!(times, [0.0, 0.25, 0.5, 0.75, 1.0]);
    // Gravity and the load are stepped in with the load factor: the deflection grows with λ,
    // nearly linearly for this small sag.
    let w: Vec<f64> = rows.iter().map(|r| r[3]).collect();
    assert_eq!(w[0], 0.0);
    assert!(w[1] < 0.0 && w[2] < w[1] && w[4] < w[3]);
    assert!((w[1] / w[4] - 0.25).abs() < 0.02, "first level deflects a quarter: {w:?}");
    let s = summary(&out);
    assert_eq!(s["time_is_load_factor"], true);
    assert_eq!(s["accepted_steps"], 4);
    assert!(s["condition_estimate"].as_f64().unwrap() > 1.0);
    assert_eq!(check_series(&out, 6, 2), 5);
}

#[test]
fn templates_pass_check() {
    let dir = temp_dir("templates");
    for kind in ["plate", "simple-fold", "miura-ori", "pendulum"] {
        let o = origami(&["new", kind]);
        assert!(o.status.success(), "new {kind}: {}", stderr(&o));
        let text = stdout(&o);
        assert!(text.lines().next().unwrap().starts_with('#'), "{kind}: documented");
        let path = dir.join(format!("{kind}.toml"));
        std::fs::write(&path, text).unwrap();
        let c = origami(&["check", path.to_str().unwrap()]);
        assert!(c.status.success(), "check {kind}: {}", stderr(&c));
        let report = stdout(&c);
        assert!(report.contains("DOF:") && report.contains("effects on:"), "{report}");
    }
    let o = origami(&["new", "crane"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("plate, simple-fold, miura-ori, pendulum"), "{}", stderr(&o));
}

#[test]
fn paper_scenes_pass_check() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../validation/scenes");
    for (name, dof) in [("rigid-pendulum", 135), ("soft-pendulum", 225), ("simple-fold", 420), ("miura-2x2", 1755)] {
        let path = root.join(format!("{name}.toml"));
        let o = origami(&["check", path.to_str().unwrap()]);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        assert!(stdout(&o).contains(&format!("DOF: {dof} total")), "{name}: {}", stdout(&o));
    }
}

#[test]
fn invalid_scenes_exit_2_naming_key_and_line() {
    let dir = temp_dir("invalid");
    let good = simple_fold("[2, 2]", "0.5 ms", "5 ms", "");
    let cases: Vec<(&str, String, &str, usize)> = vec![
        ("wrong units", good.replace("\"0.127 mm\"", "\"7 kg\""), "sheet.thickness", 6),
        ("unknown key", good.replace("thickness =", "thicknes ="), "sheet.thicknes", 6),
        ("missing value", good.replace("thickness = \"0.127 mm\"\n", ""), "sheet.thickness", 3),
        ("unknown node set", good.replace("\"top-edge\"", "\"top-edgee\""), "supports[0].nodes", 18),
        ("NaN", good.replace("0.187", "nan"), "sheet.poisson_ratio", 5),
        ("out of range", good.replace("0.187", "0.7"), "sheet.poisson_ratio", 5),
        (
            "key of another kind",
            good.replace("kind = \"generalized-alpha\"", "kind = \"generalized-alpha\"\nload_steps = 3"),
            "integrator.load_steps",
            30,
        ),
        ("negative step", good.replace("\"0.5 ms\"", "\"-0.5 ms\""), "integrator.time_step", 30),
        ("huge mesh", good.replace("[2, 2]", "[10000, 10000]"), "pattern.elements_per_facet", 13),
    ];
    for (what, scene, key, line) in cases {
        let (o, out) = run_scene(&dir, &scene);
        let msg = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{what}: {msg}");
        assert!(msg.contains(&format!("`{key}`")), "{what}: key `{key}` in {msg}");
        assert!(msg.contains(&format!("line {line}")), "{what}: line {line} in {msg}");
        assert!(!out.join("summary.json").exists(), "{what}: no run");
        let c = origami(&["check", dir.join("scene.toml").to_str().unwrap()]);
        assert_eq!(c.status.code(), Some(2), "check, {what}");
        assert!(stderr(&c).contains(&format!("`{key}`")), "check, {what}");
    }
    // TOML syntax error: the line is named.
    let (o, _) = run_scene(&dir, &good.replace("density = \"1384 kg/m^3\"", "density = "));
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("line 7"), "{}", stderr(&o));
    // Unreadable file, bad usage, empty and binary input: exit 2, no panic.
    for args in [
        vec!["run", "/nonexistent/scene.toml"],
        vec!["check"],
        vec!["run"],
        vec!["frobnicate"],
        vec![],
        vec!["run", "x.toml", "--bogus"],
    ] {
        let o = origami(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(!stderr(&o).contains("panicked"));
    }
    for junk in ["", "\u{0}\u{1}\u{2}", "[[[", "sheet = 3", "[sheet]\nyoungs_modulus = \"1e400 Pa\""] {
        let (o, _) = run_scene(&dir, junk);
        assert_eq!(o.status.code(), Some(2), "{junk:?}: {}", stderr(&o));
        assert!(!stderr(&o).contains("panicked"));
    }
}

#[test]
fn diverging_run_exits_1_and_keeps_its_output() {
    let dir = temp_dir("diverging");
    // A 10 ms step is far too coarse for the falling payload; no halvings allowed.
    let (o, out) = run_scene(&dir, &simple_fold("[2, 2]", "10 ms", "0.5 s", "max_step_halvings = 0"));
    let msg = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{msg}");
    assert!(msg.contains("failed: time step failed at t = "), "{msg}");
    assert!(msg.contains("residual") && msg.contains("worst DOF"), "{msg}");
    assert!(!msg.contains("panicked"));
    let s = summary(&out);
    assert_eq!(s["status"], "failed");
    let reason = s["failure"].as_str().unwrap();
    assert!(reason.contains("worst DOF"), "{reason}");
    let accepted = s["accepted_steps"].as_u64().unwrap() as usize;
    assert!(accepted >= 1, "some good steps before the failure");
    assert!(s["rejected_steps"].as_u64().unwrap() >= 1);
    // The rejected attempt is listed, and it is the failure itself (no halvings allowed).
    let log = s["rejections"].as_array().unwrap();
    assert_eq!(log.len() as u64, s["rejected_steps"].as_u64().unwrap());
    assert!(reason.contains(log[0]["worst_dof_description"].as_str().unwrap()), "{reason} vs {}", log[0]);
    let (header, rows) = csv(&out.join("probes.csv"));
    assert_eq!(header.len(), 5);
    assert_eq!(rows.len(), accepted + 1, "initial state + every accepted step");
    let t_last = rows.last().unwrap()[0];
    assert!((t_last - s["final_time"].as_f64().unwrap()).abs() < 1e-12);
    assert!(msg.contains(&format!("t = {t_last}")), "fails at the step after the last good one: {msg}");
    let (_, e) = csv(&out.join("energy.csv"));
    assert_eq!(e.len(), rows.len());
    // The last good state is a frame too, and the series is valid.
    let frames = check_series(&out, 15, 8);
    assert_eq!(frames, rows.len());
}

#[test]
fn no_progress_bar_when_stderr_is_not_a_terminal_and_reruns_replace_frames() {
    let dir = temp_dir("no_progress");
    let path = dir.join("scene.toml");
    let out = dir.join("out");
    std::fs::write(&path, simple_fold("[1, 1]", "1 ms", "4 ms", "")).unwrap();
    // A stale frame from an earlier, longer run must not survive into this series.
    std::fs::create_dir_all(out.join("frames")).unwrap();
    std::fs::write(out.join("frames/frame_00099.vtu"), "stale").unwrap();
    let o = origami(&["run", path.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!stderr(&o).contains('\r'), "no progress bar on a pipe: {:?}", stderr(&o));
    assert!(stderr(&o).contains("DOF"), "the build summary is shown without --quiet");
    assert_eq!(check_series(&out, 6, 2), 5);
}

/// A FOLD square 10 × 10 mm (file unit mm) with one diagonal valley of fold angle `angle` (degrees).
fn fold_square(angle: &str) -> String {
    format!(
        r#"{{"file_spec": 1.2, "frame_unit": "mm",
  "vertices_coords": [[0, 0], [10, 0], [10, 10], [0, 10]],
  "edges_vertices": [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]],
  "edges_assignment": ["B", "B", "B", "B", "V"],
  "edges_foldAngle": [null, null, null, null, {angle}],
  "faces_vertices": [[0, 1, 2], [0, 2, 3]]}}"#
    )
}

/// FOLD reader warnings (here a valley written at −90°) reach the user: `origami check` lists them
/// as `warning:` lines and `summary.json` keeps them in `warnings`; a clean file has none.
#[test]
fn fold_warnings_are_printed_and_kept_in_the_summary() {
    let dir = temp_dir("fold_warnings");
    std::fs::write(dir.join("odd.fold"), fold_square("-90")).unwrap();
    std::fs::write(dir.join("clean.fold"), fold_square("90")).unwrap();
    let scene = |file: &str| {
        format!(
            r#"{PET_SHEET}[pattern]
kind = "fold"
file = "{file}"
element_size = "5 mm"
[creases]
stiffness_per_length = "2e-3 N*m/rad/m"
[[supports]]
nodes = "vertex-0"
kind = "clamped"
[effects]
gravity = true
crease_springs = true
[integrator]
kind = "generalized-alpha"
time_step = "1 ms"
duration = "2 ms"
"#
        )
    };
    for (file, warned) in [("odd.fold", true), ("clean.fold", false)] {
        let path = dir.join(format!("{file}.toml"));
        std::fs::write(&path, scene(file)).unwrap();
        let o = origami(&["check", path.to_str().unwrap()]);
        assert!(o.status.success(), "{}", stderr(&o));
        let text = stdout(&o);
        let line = text.lines().find(|l| l.starts_with("warning: pattern.file:"));
        assert_eq!(line.is_some(), warned, "{text}");
        if warned {
            assert!(line.unwrap().contains("edges_foldAngle[4]"), "{text}");
        }
        let out = dir.join(format!("{file}-out"));
        let o = run_scene_file(&path, &scene(file), &out);
        assert!(o.status.success(), "{}", stderr(&o));
        let warnings = summary(&out)["warnings"].as_array().expect("a warnings list").clone();
        assert_eq!(warnings.is_empty(), !warned, "{warnings:?}");
    }
}

/// A FOLD crease driven statically from flat through closure to 200° and back: the fold-angle
/// probe keeps counting past 180° (200°, not −160°) and moves by one level's 10° at a time.
#[test]
fn fold_angle_probe_counts_past_closure() {
    let dir = temp_dir("past_closure");
    std::fs::write(dir.join("square.fold"), fold_square("90")).unwrap();
    // k = 1 N·mm/rad per crease node; an actuator moment −k·θ holds the crease at θ.
    let peak = -200f64.to_radians();
    let scene = format!(
        r#"{PET_SHEET}[pattern]
kind = "fold"
file = "square.fold"
element_size = "5 mm"
[creases]
stiffness_per_node = "1 N*mm/rad"
actuator = {{ kind = "table", points = [[0, 0], [0.5, "{peak} N*mm"], [1, 0]] }}
[[supports]]
nodes = "vertex-1"
kind = "clamped"
[effects]
crease_springs = true
crease_actuation = true
[integrator]
kind = "static"
load_steps = 40
[[probes]]
name = "crease"
kind = "fold-angle"
nodes = "creases"
[output]
vtk = false
"#
    );
    let (o, out) = run_scene(&dir, &scene);
    assert!(o.status.success(), "{}", stderr(&o));
    let (header, rows) = csv(&out.join("probes.csv"));
    let col = header.iter().position(|h| h == "crease.fold_angle").expect("a fold-angle column");
    let angles: Vec<f64> = rows.iter().map(|r| r[col]).collect();
    let peak_seen = angles.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    assert!((peak_seen - 200f64.to_radians()).abs() < 1e-6, "peak {}°", peak_seen.to_degrees());
    assert!(angles.windows(2).all(|w| (w[1] - w[0]).abs() < 11f64.to_radians()), "{angles:?}");
}

/// `integrator.corotate` (default on): the small simple fold with held factorizations
/// corotated and not — the same probe histories to the Newton tolerance's effect (1e-6 scaled
/// per step over 300 steps: 1e-4 of each range), fewer factorizations with it, and
/// `summary.json` saying which ran.
#[test]
fn corotation_changes_the_factorizations_not_the_answer() {
    let mut runs = vec![];
    for corotate in ["true", "false"] {
        let dir = temp_dir(&format!("corotate_{corotate}"));
        let scene = simple_fold("[2, 2]", "0.1 ms", "30 ms", &format!("corotate = {corotate}"));
        let (o, out) = run_scene(&dir, &scene);
        assert!(o.status.success(), "{}", stderr(&o));
        let s = summary(&out);
        assert_eq!(s["integrator"]["corotate"], serde_json::json!(corotate == "true"));
        runs.push((csv(&out.join("probes.csv")).1, s["factorizations"].as_u64().unwrap()));
    }
    let ((with, with_f), (without, without_f)) = (&runs[0], &runs[1]);
    assert_eq!(with.len(), without.len());
    for col in 1..with[0].len() {
        let (lo, hi) =
            without.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), r| (l.min(r[col]), h.max(r[col])));
        let range = hi - lo;
        if range < 1e-9 {
            continue; // the marker's y: on the symmetry plane, constant to rounding
        }
        let worst = with.iter().zip(without).map(|(a, b)| (a[col] - b[col]).abs()).fold(0.0, f64::max);
        assert!(worst <= 1e-4 * range, "column {col}: {worst:e} of range {range:e}");
    }
    println!("factorizations {with_f} vs {without_f}");
    assert!(with_f < without_f, "{with_f} vs {without_f} factorizations");
}
