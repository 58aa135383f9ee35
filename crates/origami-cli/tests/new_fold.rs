//! `origami new fold FILE.fold` and `origami check` on the ten third-party FOLD files of
//! `../shared/reference/fold/` (read in place, never copied; `$ORIGAMI_REFERENCE_FOLD` names the
//! folder for checkouts that are not beside `shared/`, such as git worktrees). The expected counts
//! come from the files' JSON read here with serde_json, not from the reader under test.
//!
//! * every printed scene is documented (the file's counts as comments, the keys explained), has a
//!   flat reference (folded for the 3D-only `squaretwist.fold`), node sets, an element size
//!   between 1/60 and 1/2 of the sheet diagonal and a step well below the duration, and passes
//!   `origami check`, whose report gives the file's face, crease and vertex counts, its largest
//!   vertex degree, the elements and the DOF;
//! * issue 12, acceptance 1: every file passes `origami check` with `reference = "flat"` (the 3D
//!   square twist with `"folded"`, and `"flat"` is refused for it, naming `pattern.reference`).

mod common;
use common::{origami, stderr, stdout, temp_dir, PET_SHEET};
use serde_json::Value;
use std::path::{Path, PathBuf};

fn reference_dir() -> PathBuf {
    let beside = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/reference/fold"));
    let env = std::env::var_os("ORIGAMI_REFERENCE_FOLD").map(PathBuf::from);
    let dir = [Some(beside.clone()), env].into_iter().flatten().find(|d| d.join("waterbombBase.fold").is_file());
    dir.unwrap_or_else(|| {
        panic!("the reference FOLD files are not at {} (set ORIGAMI_REFERENCE_FOLD to their folder)", beside.display())
    })
}

fn reference_files() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(reference_dir())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "fold"))
        .collect();
    v.sort();
    assert_eq!(v.len(), 10, "{v:?}");
    v
}

/// What the file's JSON says (top-level frame).
struct Expected {
    vertices: usize,
    faces: usize,
    /// M, V, F and U edges.
    creases: usize,
    max_degree: usize,
    /// Bounding-box diagonal in file units.
    diagonal: f64,
    /// Largest bounding-box side in file units.
    extent: f64,
    /// Metres per file unit from `frame_unit` (`None`: absent or `"unit"`, the scene needs `unit`).
    unit: Option<f64>,
}

fn expected(path: &Path) -> Expected {
    let v: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let coords = v["vertices_coords"].as_array().unwrap();
    let edges = v["edges_vertices"].as_array().unwrap();
    let letters = v["edges_assignment"].as_array().unwrap();
    let creases = letters.iter().filter(|a| "MVFU".contains(&a.as_str().unwrap().to_uppercase())).count();
    let mut degree = vec![0usize; coords.len()];
    for e in edges {
        for end in e.as_array().unwrap() {
            degree[end.as_u64().unwrap() as usize] += 1;
        }
    }
    let dims = coords[0].as_array().unwrap().len();
    let extent = |k: usize| {
        let x = coords.iter().map(|p| p[k].as_f64().unwrap());
        x.clone().fold(f64::MIN, f64::max) - x.fold(f64::MAX, f64::min)
    };
    let diagonal = (0..dims).map(|k| extent(k).powi(2)).sum::<f64>().sqrt();
    let largest = (0..dims).map(extent).fold(0.0, f64::max);
    let unit = match v.get("frame_unit").and_then(Value::as_str) {
        Some("m") => Some(1.0),
        Some("cm") => Some(1e-2),
        Some("mm") => Some(1e-3),
        Some("in") => Some(0.0254),
        _ => None,
    };
    Expected {
        vertices: coords.len(),
        faces: v["faces_vertices"].as_array().unwrap().len(),
        creases,
        max_degree: degree.into_iter().max().unwrap(),
        diagonal,
        extent: largest,
        unit,
    }
}

/// The numbers after `prefix` on the report's line that starts with it (`"faces: 72 (…)"` → [72]).
fn numbers(report: &str, prefix: &str) -> Vec<f64> {
    let line = report.lines().find(|l| l.starts_with(prefix)).unwrap_or_else(|| panic!("no `{prefix}` in:\n{report}"));
    line[prefix.len()..]
        .split(|c: char| !(c.is_ascii_digit() || c == '.' || c == 'e' || c == '-'))
        .filter_map(|t| t.parse().ok())
        .collect()
}

/// Run `origami check` on `scene` (written to `dir/name`); its report.
fn check(dir: &Path, name: &str, scene: &str) -> String {
    let path = dir.join(name);
    std::fs::write(&path, scene).unwrap();
    let o = origami(&["check", path.to_str().unwrap()]);
    assert!(o.status.success(), "{name}: origami check failed:\n{}\n{scene}", stderr(&o));
    stdout(&o)
}

/// The report's counts agree with the file's, and the mesh and DOF are plausible.
fn assert_report(name: &str, report: &str, e: &Expected, reference: &str) {
    let pattern = report.lines().find(|l| l.starts_with("pattern: FOLD")).unwrap_or("");
    assert!(pattern.contains(&format!("reference {reference}")), "{name}:\n{report}");
    assert_eq!(numbers(report, "faces: ")[0] as usize, e.faces, "{name}: faces\n{report}");
    assert_eq!(numbers(report, "creases: ")[0] as usize, e.creases, "{name}: creases\n{report}");
    let degree = numbers(report, "vertex degree: max ");
    assert_eq!(degree[0] as usize, e.max_degree, "{name}: degree\n{report}");
    assert_eq!(degree[2] as usize, e.vertices, "{name}: vertices\n{report}");
    let mesh = numbers(report, "mesh: ");
    let (elements, nodes) = (mesh[0] as usize, mesh[1] as usize);
    // Every face is at least one quad (a triangle three); at most the scene crate's limit.
    assert!(elements >= e.faces && elements <= 20_000, "{name}: {elements} elements\n{report}");
    assert!(nodes >= e.vertices, "{name}: {nodes} nodes\n{report}");
    let dof = numbers(report, "DOF: ");
    let (total, free, dof_elements, tsdas) = (dof[0], dof[1], dof[2] as usize, dof[3]);
    assert_eq!(dof_elements, elements, "{name}\n{report}");
    // Each node carries at least its position and two gradients (9 DOF); the support holds some.
    assert!(total >= 9.0 * nodes as f64 && free < total && free > 0.0, "{name}: DOF\n{report}");
    assert!(tsdas > 0.0, "{name}: no crease TSDA for {} creases\n{report}", e.creases);
}

#[test]
fn new_fold_prints_a_documented_scene_that_passes_check() {
    let dir = temp_dir("new_fold", "templates");
    for path in reference_files() {
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let e = expected(&path);
        let o = origami(&["new", "fold", path.to_str().unwrap()]);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        let text = stdout(&o);
        // Documented: the file's counts as comments, and the keys explained.
        let summary = format!("{} vertices", e.vertices);
        let faces = format!("{} faces", e.faces);
        for needle in [&summary, &faces, "# frame 0:", "# faces:", "# vertex degree: max", "# node sets: vertex-<i>"] {
            assert!(text.contains(needle), "{name}: `{needle}` not in:\n{text}");
        }
        let scene: toml::Table = toml::from_str(&text).unwrap_or_else(|err| panic!("{name}: {err}\n{text}"));
        let pattern = scene["pattern"].as_table().unwrap();
        let folded = name == "squaretwist.fold";
        let reference = if folded { "folded" } else { "flat" };
        assert_eq!(pattern["reference"].as_str(), Some(reference), "{name}");
        assert_eq!(pattern["file"].as_str(), path.to_str(), "{name}");
        assert_eq!(pattern.contains_key("unit"), e.unit.is_none(), "{name}: `unit` only without a frame_unit");
        // Sets: the support and the probes name the pattern's node sets.
        let support = scene["supports"][0]["nodes"].as_str().unwrap();
        assert!(support.starts_with("face-"), "{name}: {support}");
        let f: usize = support["face-".len()..].parse().unwrap();
        assert!(f < e.faces, "{name}: {support}");
        let probes: Vec<&str> =
            scene["probes"].as_array().unwrap().iter().map(|p| p["nodes"].as_str().unwrap()).collect();
        assert!(probes.contains(&"creases") && probes.contains(&"boundary"), "{name}: {probes:?}");
        // A sensible element size: between 1/60 and 1/2 of the sheet diagonal.
        let size = pattern["element_size"].as_str().unwrap();
        let size_mm: f64 = size.strip_suffix(" mm").unwrap_or_else(|| panic!("{name}: {size}")).parse().unwrap();
        let unit = e.unit.unwrap_or_else(|| assumed_unit(&name, &text, pattern, &e));
        let diagonal_mm = e.diagonal * unit * 1e3;
        let ratio = diagonal_mm / size_mm;
        assert!((2.0..=60.0).contains(&ratio), "{name}: element size {size} for a {diagonal_mm} mm diagonal");
        // A step well below the duration.
        let integrator = scene["integrator"].as_table().unwrap();
        let step = integrator["time_step"].as_str().unwrap();
        let duration = integrator["duration"].as_str().unwrap();
        let seconds = |s: &str| -> f64 {
            let (v, u) = s.split_once(' ').unwrap();
            v.parse::<f64>().unwrap() * if u == "ms" { 1e-3 } else { 1.0 }
        };
        assert!(seconds(step) > 0.0 && seconds(step) * 20.0 <= seconds(duration), "{name}: step {step}, {duration}");
        let report = check(&dir, &name.replace(".fold", ".toml"), &text);
        assert_report(&name, &report, &e, reference);
        println!("{name}: element size {size}, {}", report.lines().find(|l| l.starts_with("DOF")).unwrap_or(""));
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A file without a length unit: `unit` makes the sheet's largest extent about 100 mm (71 to 141
/// mm: the nearest of 1, 2, 2.5, 5 × 10^k), says so in a CHECK comment; metres per file unit.
fn assumed_unit(name: &str, text: &str, pattern: &toml::Table, e: &Expected) -> f64 {
    let given = pattern["unit"].as_str().unwrap();
    let mm: f64 = given.strip_suffix(" mm").unwrap_or_else(|| panic!("{name}: unit {given}")).parse().unwrap();
    let mantissa = mm / 10f64.powf(mm.log10().floor());
    assert!([1.0, 2.0, 2.5, 5.0].iter().any(|m| (mantissa - m).abs() < 1e-9), "{name}: unit {given} is not readable");
    let size_mm = e.extent * mm;
    assert!((70.0..=142.0).contains(&size_mm), "{name}: unit {given} makes the sheet {size_mm} mm");
    let line = text.lines().find(|l| l.starts_with("unit = ")).unwrap();
    assert!(line.contains("CHECK") && line.contains("largest extent"), "{name}: {line}");
    mm * 1e-3
}

/// A minimal scene for `path` with `reference`, at element size diagonal / 20.
fn scene(path: &Path, e: &Expected, reference: &str) -> String {
    let unit = if e.unit.is_some() { String::new() } else { "unit = \"1 mm\"\n".into() };
    let size = e.diagonal * e.unit.unwrap_or(1e-3) / 20.0;
    format!(
        r#"{PET_SHEET}
[pattern]
kind = "fold"
file = {file:?}
reference = "{reference}"
element_size = "{size} m"
{unit}
[creases]
stiffness_per_length = "0.188 N/rad"

[[supports]]
nodes = "vertex-0"
kind = "clamped"

[effects]
gravity = true
crease_springs = true

[integrator]
kind = "static"
"#,
        file = path.to_str().unwrap()
    )
}

/// Issue 12, acceptance 1.
#[test]
fn every_reference_file_passes_check_with_a_flat_reference() {
    let dir = temp_dir("new_fold", "flat");
    for path in reference_files() {
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let e = expected(&path);
        let reference = if name == "squaretwist.fold" { "folded" } else { "flat" };
        let report = check(&dir, &name.replace(".fold", ".toml"), &scene(&path, &e, reference));
        assert_report(&name, &report, &e, reference);
    }
    // The 3D-only square twist is not flat: "flat" is refused, naming the key.
    let path = reference_dir().join("squaretwist.fold");
    let file = dir.join("squaretwist-flat.toml");
    std::fs::write(&file, scene(&path, &expected(&path), "flat")).unwrap();
    let o = origami(&["check", file.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("pattern.reference") && stderr(&o).contains("not flat"), "{}", stderr(&o));
    let _ = std::fs::remove_dir_all(&dir);
}
