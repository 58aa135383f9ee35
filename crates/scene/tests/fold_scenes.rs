//! `[pattern] kind = "fold"`: every third-party FOLD file in `../shared/reference/fold/` (read in
//! place, never copied: the scene text is written to a temporary folder and names the file by its
//! absolute path) parses, meshes and builds with `reference = "flat"` (the 3D-only
//! `squaretwist.fold` with `"folded"`); broken FOLD scenes name the key and line.

use fold_format::Fold;
use origami_patterns::fold_mesh::NodeOrigin;
use origami_scene::{build, fold_template, parse, parse_in, BuiltScene, FoldReference, PatternSpec, Scene, SceneError};
use std::path::{Path, PathBuf};

mod common;
use common::line_of;

const DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/reference/fold");

fn reference_files() -> Vec<String> {
    let Ok(dir) = std::fs::read_dir(DIR) else {
        return Vec::new();
    };
    let mut names: Vec<String> = dir
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".fold"))
        .collect();
    names.sort();
    names
}

/// A fresh temporary folder for one test.
fn temp_dir(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("origami-fold-scenes-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A scene around a `[pattern]` table body.
fn scene_text(pattern: &str) -> String {
    format!(
        r#"title = "FOLD scene"
{sheet}
[pattern]
kind = "fold"
{pattern}

[creases]
stiffness_per_length = "2e-3 N*m/rad/m"
damping_per_node = "1e-7 N*m*s/rad"

[[supports]]
nodes = "vertex-0"
kind = "clamped"

[[masses]]
nodes = "boundary"
mass = "1 g"

[[probes]]
name = "creases"
nodes = "creases"
kind = "fold-angle"

[effects]
gravity = true
masses = true
crease_springs = true
crease_damping = true

[integrator]
kind = "generalized-alpha"
time_step = "1 ms"
duration = "10 ms"
"#,
        sheet = common::PET_SHEET
    )
}

/// Parse (in `base`) and build; the error must name `key` and `line`.
fn expect_error(src: &str, base: &Path, key: &str, line: usize) -> SceneError {
    common::expect_error_in(src, base, key, line)
}

/// The error of the scene around `pattern` (relative files in `base`): it names `key` at the
/// line of `needle`.
fn pattern_error(pattern: &str, base: &Path, key: &str, needle: &str) -> SceneError {
    let src = scene_text(pattern);
    expect_error(&src, base, key, line_of(&src, needle))
}

fn fold_of(scene: &Scene) -> &origami_scene::FoldPattern {
    match &scene.pattern {
        PatternSpec::Fold(f) => f,
        other => panic!("not a FOLD pattern: {other:?}"),
    }
}

/// The scene of a reference file at element size diagonal / 20 (one file unit = 1 mm unless the
/// file says otherwise).
fn reference_scene(name: &str) -> String {
    let path = format!("{DIR}/{name}");
    let frame = Fold::from_path(&path).unwrap().frame(0).unwrap();
    let unit = frame.metres_per_unit();
    let size = frame.diagonal() * unit.unwrap_or(1e-3) / 20.0;
    let reference = if name == "squaretwist.fold" { "folded" } else { "flat" };
    let unit_line = if unit.is_none() { "unit = \"1 mm\"\n" } else { "" };
    scene_text(&format!(
        "file = {path:?}\nframe = 0\nreference = \"{reference}\"\nelement_size = \"{size} m\"\n{unit_line}"
    ))
}

#[test]
fn every_reference_file_builds() {
    let names = reference_files();
    if names.is_empty() {
        eprintln!("no reference files at {DIR}: skipped");
        return;
    }
    assert_eq!(names.len(), 10, "{names:?}");
    let dir = temp_dir("reference");
    for name in &names {
        let src = reference_scene(name);
        let path = dir.join(name.replace(".fold", ".toml"));
        std::fs::write(&path, &src).unwrap();
        let scene = Scene::from_file(&path).unwrap_or_else(|e| panic!("{name}: {e}"));
        let fold = fold_of(&scene);
        let expected = if name == "squaretwist.fold" { FoldReference::Folded } else { FoldReference::Flat };
        assert_eq!(fold.reference, expected);
        let built: BuiltScene = build(&scene).unwrap_or_else(|e| panic!("{name}: {e}"));
        let model = built.system.model();
        assert_eq!(model.elements().len(), fold.mesh.quads.len(), "{name}");
        assert_eq!(model.nodes().len(), fold.mesh.nodes.len(), "{name}");
        assert_eq!(built.crease_connectors.len(), model.crease_nodes().len(), "{name}");
        assert!(!built.crease_connectors.is_empty(), "{name}: no creases");
        if expected == FoldReference::Flat {
            let worst = built.crease_connectors.iter().map(|c| c.rest_angle.abs()).fold(0.0, f64::max);
            assert!(worst < 1e-6, "{name}: a flat reference rests at 0, got {worst}");
        } else {
            let most = built.crease_connectors.iter().map(|c| c.rest_angle.abs()).fold(0.0, f64::max);
            assert!(most > 0.1, "{name}: the folded form rests folded, got {most} rad");
        }
        assert!(built.system.dof_free() < built.system.dof_total(), "{name}: the support removes DOF");
        assert_eq!(built.node_sets.get("creases"), fold.mesh.sets.get("creases"));
        let report = built.fold.as_ref().expect("the FOLD pattern is kept").report();
        for word in ["faces:", "creases:", "vertex degree: max", "plate elements"] {
            assert!(report.contains(word), "{name}: {report}");
        }
        let s = fold.summary();
        println!(
            "{name}: {} faces {:?}, creases M {} V {} F {} U {}, B {} C {} J {}, max degree {}; {} elements, {} nodes, \
             {} DOF ({} free), {} crease TSDAs",
            s.faces,
            s.faces_by_size,
            s.edges_assigned(fold_format::Assignment::Mountain),
            s.edges_assigned(fold_format::Assignment::Valley),
            s.edges_assigned(fold_format::Assignment::Flat),
            s.edges_assigned(fold_format::Assignment::Unassigned),
            s.edges_assigned(fold_format::Assignment::Boundary),
            s.edges_assigned(fold_format::Assignment::Cut),
            s.edges_assigned(fold_format::Assignment::Join),
            s.max_vertex_degree,
            model.elements().len(),
            model.nodes().len(),
            built.system.dof_total(),
            built.system.dof_free(),
            built.crease_connectors.len()
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A small FOLD file: two triangles of 10 × 10 file units joined by a valley, with `extra` keys.
fn two_triangles(extra: &str) -> String {
    format!(
        r#"{{"file_spec": 1.2, {extra}
  "vertices_coords": [[0, 0], [10, 0], [10, 10], [0, 10]],
  "edges_vertices": [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]],
  "edges_assignment": ["B", "B", "B", "B", "V"],
  "edges_foldAngle": [null, null, null, null, 90],
  "faces_vertices": [[0, 1, 2], [0, 2, 3]]}}"#
    )
}

#[test]
fn relative_file_units_and_sets() {
    let dir = temp_dir("relative");
    std::fs::write(dir.join("two.fold"), two_triangles(r#""frame_unit": "mm","#)).unwrap();
    let src = scene_text("file = \"two.fold\"\nelement_size = \"2.5 mm\"");
    let scene_path = dir.join("two.toml");
    std::fs::write(&scene_path, &src).unwrap();
    let scene = Scene::from_file(&scene_path).unwrap();
    let fold = fold_of(&scene);
    assert_eq!((fold.frame_index, fold.reference, fold.metres_per_unit), (0, FoldReference::Flat, 1e-3));
    // Every edge has ≥ ceil(length / size) divisions (10 mm / 2.5 mm = 4; the diagonal 14.1 → 6).
    assert!(fold.mesh.edges[..4].iter().all(|e| e.divisions >= 4));
    assert!(fold.mesh.edges[4].divisions >= 6);
    let extent = fold.mesh.nodes.iter().map(|n| n.position[0].max(n.position[1])).fold(0.0, f64::max);
    assert!((extent - 0.01).abs() < 1e-12, "metres: {extent}");
    let built = build(&scene).unwrap();
    // One crease segment along the diagonal, its TSDAs at every crease node, stiffness by length.
    let total: f64 = built.crease_connectors.iter().map(|c| c.stiffness.unwrap()).sum();
    let length = 0.01 * 2f64.sqrt();
    assert!((total - 2e-3 * length).abs() < 1e-12 * total.max(1.0), "{total}");
    for set in ["vertex-0", "edge-4", "face-1", "boundary", "creases", "valleys", "mountains"] {
        assert!(built.node_sets.contains_key(set), "{set}");
    }
    assert!(built.node_sets["mountains"].is_empty());
    // Relative to the current directory with `parse`, so the text alone does not find it ...
    let err = parse(&src).unwrap_err();
    assert_eq!(err.key(), Some("pattern.file"));
    // ... and `unit` overrides a frame_unit.
    let scaled = parse_in(&src.replace("kind = \"fold\"", "kind = \"fold\"\nunit = \"1 cm\""), &dir).unwrap();
    assert_eq!(fold_of(&scaled).metres_per_unit, 1e-2);
    // A J edge makes the two triangles one facet: no crease.
    let joined = two_triangles("").replace(r#""V"]"#, r#""J"]"#).replace("90]", "0]");
    std::fs::write(dir.join("joined.fold"), joined).unwrap();
    let scene = parse_in(&scene_text("file = \"joined.fold\"\nelement_size = \"5 mm\"\nunit = \"1 mm\""), &dir);
    let scene = scene.unwrap();
    assert_eq!(fold_of(&scene).facets(), vec![0, 0]);
    let src = scene_text("file = \"joined.fold\"\nelement_size = \"5 mm\"\nunit = \"1 mm\"")
        .replace("[[probes]]\nname = \"creases\"\nnodes = \"creases\"\nkind = \"fold-angle\"\n", "");
    let built = build(&parse_in(&src, &dir).unwrap()).unwrap();
    assert!(built.crease_connectors.is_empty());
    assert!(built.system.model().crease_nodes().is_empty());
    let _ = std::fs::remove_dir_all(&dir);
}

/// The square split at its centre into four triangles, every diagonal a valley at 90°: a
/// degree-4 vertex that no rigid fold closes.
fn four_valleys() -> String {
    r#"{"file_spec": 1.2,
  "vertices_coords": [[0, 0], [10, 0], [10, 10], [0, 10], [5, 5]],
  "edges_vertices": [[0, 1], [1, 2], [2, 3], [3, 0], [0, 4], [1, 4], [2, 4], [3, 4]],
  "edges_assignment": ["B", "B", "B", "B", "V", "V", "V", "V"],
  "edges_foldAngle": [null, null, null, null, 90, 90, 90, 90],
  "faces_vertices": [[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]]}"#
        .to_string()
}

#[test]
fn broken_fold_scenes_name_the_key() {
    let dir = temp_dir("errors");
    std::fs::write(dir.join("two.fold"), two_triangles("")).unwrap();
    // An out-of-range index in a FOLD file, and a file that is not JSON.
    std::fs::write(dir.join("bad.fold"), two_triangles("").replace("[0, 2, 3]]", "[0, 2, 7]]")).unwrap();
    std::fs::write(dir.join("junk.fold"), "{ not json").unwrap();
    std::fs::write(dir.join("open.fold"), four_valleys()).unwrap();
    std::fs::write(dir.join("folded.fold"), two_triangles("").replace("[0, 10]]", "[0, 10, 3]]")).unwrap();
    let ok = "element_size = \"5 mm\"\nunit = \"1 mm\"";
    let two = |extra: &str| format!("file = \"two.fold\"\n{extra}");
    // (pattern keys, key named, text at the line named, words in the message)
    let cases: Vec<(String, &str, &str, &[&str])> = vec![
        (format!("file = \"missing.fold\"\n{ok}"), "pattern.file", "file = \"missing", &["missing.fold"]),
        (ok.to_string(), "pattern.file", "[pattern]", &[]),
        (format!("file = \"bad.fold\"\n{ok}"), "pattern.file", "file = \"bad", &["faces_vertices[1]", "out of range"]),
        (format!("file = \"junk.fold\"\n{ok}"), "pattern.file", "file = \"junk", &["junk.fold"]),
        (two(&format!("frame = 3\n{ok}")), "pattern.frame", "frame = 3", &["frame 3 does not exist"]),
        (two("element_size = \"5 mm\""), "pattern.unit", "[pattern]", &["unit = "]),
        (two("element_size = \"5 mm\"\nunit = \"1 s\""), "pattern.unit", "unit = \"1 s\"", &[]),
        (two("element_size = \"-5 mm\"\nunit = \"1 mm\""), "pattern.element_size", "element_size", &[]),
        (two("unit = \"1 mm\""), "pattern.element_size", "[pattern]", &[]),
        // Far too small for MAX_ELEMENTS: refused before meshing.
        (two("element_size = \"1 um\"\nunit = \"1 mm\""), "pattern.element_size", "element_size", &["at most"]),
        (two(&format!("{ok}\ncells = [2, 2]")), "pattern.cells", "cells", &["fold"]),
        (two(&format!("{ok}\nreference = \"bent\"")), "pattern.reference", "reference", &["flat"]),
        // Four valleys at 90° around one vertex do not close (fold_angle_reference).
        (
            format!("file = \"open.fold\"\n{ok}\nreference = \"fold-angles\""),
            "pattern.reference",
            "reference",
            &["do not close at vertex", "open.fold"],
        ),
        // A folded form is no crease pattern to fold.
        (
            format!("file = \"folded.fold\"\n{ok}\nreference = \"fold-angles\""),
            "pattern.reference",
            "reference",
            &["not flat", "folds a flat crease pattern"],
        ),
    ];
    for (pattern, key, needle, words) in cases {
        let e = pattern_error(&pattern, &dir, key, needle);
        for w in words {
            assert!(e.to_string().contains(w), "`{w}` not in: {e}");
        }
    }
    // A node set the pattern does not have.
    let src = scene_text(&two(ok)).replace("nodes = \"vertex-0\"", "nodes = \"vertex-9\"");
    expect_error(&src, &dir, "supports[0].nodes", line_of(&src, "vertex-9"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// `origami new fold FILE`: the CLI's skeleton filled for a file is a scene that builds, with the
/// reference, unit line and element size chosen for it.
#[test]
fn fold_templates_build() {
    let names = reference_files();
    if names.is_empty() {
        return;
    }
    let skeleton = include_str!("../../origami-cli/templates/fold.toml");
    for name in ["waterbombBase.fold", "squaretwist.fold", "strip-weave-concave.fold", "panels-6x2-90deg.fold"] {
        let path = PathBuf::from(format!("{DIR}/{name}"));
        let text = fold_template(skeleton, &path).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(!text.contains("{{"), "{name}: a placeholder is left:\n{text}");
        let scene = parse(&text).unwrap_or_else(|e| panic!("{name}: {e}\n{text}"));
        let fold = fold_of(&scene);
        let folded = name == "squaretwist.fold";
        assert_eq!(fold.reference == FoldReference::Folded, folded, "{name}");
        assert!(fold.mesh.quads.len() as u64 <= origami_scene::MAX_ELEMENTS);
        let built = build(&scene).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(built.system.dof_free() < built.system.dof_total());
        assert!(!built.crease_connectors.is_empty());
    }
    let missing = fold_template(skeleton, Path::new("/nonexistent/x.fold")).unwrap_err();
    assert!(missing.to_string().contains("x.fold"), "{missing}");
}

/// What the FOLD reader warns about reaches the built scene (and its summary), naming the scene
/// key, the file and the FOLD key with its index; a clean file has none.
#[test]
fn fold_warnings_reach_the_built_scene() {
    let dir = temp_dir("warnings");
    // A valley at −90° (wrong sign) and a repeated diagonal (merged).
    let odd = two_triangles("")
        .replace("[0, 2]],", "[0, 2], [2, 0]],")
        .replace(r#""V"]"#, r#""V", "V"]"#)
        .replace("90]", "-90, null]");
    std::fs::write(dir.join("odd.fold"), odd).unwrap();
    std::fs::write(dir.join("two.fold"), two_triangles("")).unwrap();
    let keys = "element_size = \"5 mm\"\nunit = \"1 mm\"";
    let built = build(&parse_in(&scene_text(&format!("file = \"odd.fold\"\n{keys}")), &dir).unwrap()).unwrap();
    assert_eq!(built.warnings.len(), 2, "{:?}", built.warnings);
    let file = dir.join("odd.fold").display().to_string();
    let sign = format!("pattern.file: {file}: edges_foldAngle[4]: fold angle -90° has the wrong sign for assignment V");
    assert!(built.warnings.contains(&sign), "{:?}", built.warnings);
    let merged = built.warnings.iter().find(|w| w.contains("edges_vertices[5]") && w.contains("merged"));
    assert!(merged.is_some(), "{:?}", built.warnings);
    let summary = built.summary();
    for w in &built.warnings {
        assert!(summary.contains(&format!("warning: {w}\n")), "{summary}");
    }
    let clean = build(&parse_in(&scene_text(&format!("file = \"two.fold\"\n{keys}")), &dir).unwrap()).unwrap();
    assert!(clean.warnings.is_empty(), "{:?}", clean.warnings);
    assert!(!clean.summary().contains("warning:"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// `reference = "fold-angles"` on the two triangles (a valley at 90°): the same stress-free state
/// as the square folded by hand with `reference = "folded"` — positions, 90° rest angles at every
/// crease node — with the flat pattern's labels.
#[test]
fn fold_angles_reference_folds_the_crease_pattern() {
    let dir = temp_dir("fold-angles");
    std::fs::write(dir.join("two.fold"), two_triangles(r#""frame_unit": "mm","#)).unwrap();
    let z = 50f64.sqrt();
    let by_hand = two_triangles(r#""frame_unit": "mm","#).replace("[0, 10]]", &format!("[5, 5, {z}]]"));
    std::fs::write(dir.join("by-hand.fold"), by_hand).unwrap();
    let scene = |file: &str, reference: &str| {
        let src = scene_text(&format!("file = \"{file}\"\nelement_size = \"2.5 mm\"\nreference = \"{reference}\""));
        parse_in(&src, &dir).unwrap()
    };
    let angles = scene("two.fold", "fold-angles");
    let fold = fold_of(&angles);
    assert_eq!(fold.reference, FoldReference::FoldAngles);
    assert!(fold.report().contains("reference fold-angles"), "{}", fold.report());
    let (a, b) = (build(&angles).unwrap(), build(&scene("by-hand.fold", "folded")).unwrap());
    let (ma, mb) = (a.system.model(), b.system.model());
    assert_eq!(ma.nodes().len(), mb.nodes().len());
    assert_eq!(a.system.dof_total(), b.system.dof_total());
    for (p, q) in ma.nodes().iter().zip(mb.nodes()) {
        assert!((p.reference - q.reference).norm() < 1e-15, "{:?} vs {:?}", p.reference, q.reference);
        // Labels: the flat pattern's, inside the 10 mm square.
        let label = p.flat.expect("a sheet node has a flat label");
        assert!(label.iter().all(|x| (-1e-15..=0.01 + 1e-15).contains(x)), "{label:?}");
    }
    let vertex3 = a.node_sets["vertex-3"][0];
    let label = ma.nodes()[vertex3].flat.unwrap();
    assert!(label[0].abs() < 1e-15 && (label[1] - 0.01).abs() < 1e-15, "{label:?}");
    assert!((ma.nodes()[vertex3].reference.z - z * 1e-3).abs() < 1e-15);
    assert_eq!(a.crease_connectors.len(), b.crease_connectors.len());
    for (c, d) in a.crease_connectors.iter().zip(&b.crease_connectors) {
        assert!((c.rest_angle - std::f64::consts::FRAC_PI_2).abs() < 1e-12, "{}°", c.rest_angle.to_degrees());
        assert!((c.rest_angle - d.rest_angle).abs() < 1e-12);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The reference files whose `edges_foldAngle` describe one rigid state build with
/// `reference = "fold-angles"`, every crease resting at its file angle (±180° ones at ±π).
#[test]
fn reference_files_fold_to_their_angles() {
    if reference_files().is_empty() {
        return;
    }
    for name in ["panels-6x2-90deg.fold", "waterbombBase.fold"] {
        let src = reference_scene(name).replace("reference = \"flat\"", "reference = \"fold-angles\"");
        let scene = parse(&src).unwrap_or_else(|e| panic!("{name}: {e}"));
        let fold = fold_of(&scene).clone();
        let built = build(&scene).unwrap_or_else(|e| panic!("{name}: {e}"));
        let model = built.system.model();
        let mut checked = 0;
        for c in &built.crease_connectors {
            // Crease nodes inside a FOLD edge (at a vertex several edges meet).
            let node = model.crease_nodes()[c.crease_node].node;
            let NodeOrigin::Edge { edge, .. } = fold.mesh.nodes[node].origin else {
                continue;
            };
            let want = fold.frame.edges()[edge].fold_angle.unwrap_or(0.0).to_radians();
            let diff = tsda::wrap_angle(c.rest_angle - want);
            let (rest, file) = (c.rest_angle.to_degrees(), want.to_degrees());
            assert!(
                diff.abs() < 1e-6,
                "{name}: crease node {} on edge {edge} rests at {rest}°, the file says {file}°",
                c.crease_node
            );
            checked += 1;
        }
        assert!(checked > 0, "{name}");
        println!("{name}: fold-angles reference, {} crease TSDAs at their file angles", checked);
    }
}
