//! `[pattern] rigid_fold = { edge, angle }` with `reference = "fold-angles"`: the ORIPA Miura-ori
//! (no `edges_foldAngle`) builds folded by the kinematics solve, every crease node resting at the
//! solved angle of its edge; misuse and patterns that do not fold rigidly name `pattern.rigid_fold`.

use origami_patterns::fold_mesh::{rigid_fold_angles, NodeOrigin, RigidFoldDriver};
use origami_scene::{build, parse, parse_in, PatternSpec};
use std::path::PathBuf;

mod common;
use common::line_of;

const DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/reference/fold");

fn miura_scene(extra: &str) -> String {
    format!(
        r#"title = "ORIPA Miura-ori, rigidly folded"
{sheet}
[pattern]
kind = "fold"
file = "{DIR}/074_miuraoripa_Miura-ori.fold"
unit = "100 mm"
element_size = "12.5 mm"
{extra}

[creases]
stiffness_per_length = "0.188 N/rad"

[[supports]]
nodes = "vertex-0"
kind = "pinned"

[effects]
crease_springs = true

[integrator]
kind = "generalized-alpha"
time_step = "1 ms"
duration = "10 ms"
"#,
        sheet = common::PET_SHEET
    )
}

#[test]
fn oripa_miura_rests_at_the_solved_angles() {
    if !std::path::Path::new(DIR).exists() {
        return;
    }
    let src = miura_scene("reference = \"fold-angles\"\nrigid_fold = { edge = 18, angle = \"80 deg\" }");
    let scene = parse(&src).unwrap();
    let PatternSpec::Fold(fold) = &scene.pattern else { panic!("not a FOLD pattern") };
    assert!(fold.report().contains("reference fold-angles (rigid fold: edge 18 at 80°)"), "{}", fold.report());
    let angles =
        rigid_fold_angles(&fold.frame, "oripa", RigidFoldDriver { edge: 18, angle: 80f64.to_radians() }).unwrap();
    let built = build(&scene).unwrap();
    let model = built.system.model();
    let mut checked = 0;
    for c in &built.crease_connectors {
        let node = model.crease_nodes()[c.crease_node].node;
        let NodeOrigin::Edge { edge, .. } = fold.mesh.nodes[node].origin else { continue };
        // The rest angle is measured on the meshed reference, whose vertices agree to the
        // solve's closure (1e-11 rad); 1e-9 rad leaves room for the sharing's averaging.
        assert!(
            (c.rest_angle - angles[edge]).abs() < 1e-9,
            "edge {edge}: rests at {}°, solved {}°",
            c.rest_angle.to_degrees(),
            angles[edge].to_degrees()
        );
        checked += 1;
    }
    // Every M and V edge has an inner node (12.5 mm straight edges: 1 division, so only the
    // 2-division diagonals have one).
    assert!(checked >= 64, "{checked} crease nodes checked");
}

#[test]
fn rigid_fold_misuse_and_non_rigid_patterns_name_the_key() {
    let dir = std::env::temp_dir().join(format!("origami-fold-rigid-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // A degree-3 vertex: three triangles round (5, 5); no rigid folding but flat.
    std::fs::write(
        dir.join("three.fold"),
        r#"{"vertices_coords": [[0, 0], [10, 0], [5, 10], [5, 4]], "frame_unit": "mm",
        "edges_vertices": [[0, 1], [1, 2], [2, 0], [0, 3], [1, 3], [2, 3]],
        "edges_assignment": ["B", "B", "B", "V", "M", "M"],
        "faces_vertices": [[0, 1, 3], [1, 2, 3], [2, 0, 3]]}"#,
    )
    .unwrap();
    let scene = |extra: &str| miura_scene(extra).replace(&format!("{DIR}/074_miuraoripa_Miura-ori.fold"), "three.fold");
    let fold_angles = "reference = \"fold-angles\"\n";
    let cases: Vec<(String, &str, &[&str])> = vec![
        (
            "rigid_fold = { edge = 3, angle = \"20 deg\" }".into(),
            "pattern.rigid_fold",
            &["reference = \"fold-angles\""],
        ),
        (format!("{fold_angles}rigid_fold = 3"), "pattern.rigid_fold", &["expected a table"]),
        (
            format!("{fold_angles}rigid_fold = {{ edge = 3, angle = \"20 deg\", side = 1 }}"),
            "pattern.rigid_fold.side",
            &[],
        ),
        (format!("{fold_angles}rigid_fold = {{ edge = 3 }}"), "pattern.rigid_fold.angle", &[]),
        (
            format!("{fold_angles}rigid_fold = {{ edge = 9, angle = \"20 deg\" }}"),
            "pattern.rigid_fold.edge",
            &["0..=5"],
        ),
        (format!("{fold_angles}rigid_fold = {{ edge = 3, angle = \"20 mm\" }}"), "pattern.rigid_fold.angle", &[]),
        (
            format!("{fold_angles}rigid_fold = {{ edge = 0, angle = \"20 deg\" }}"),
            "pattern.rigid_fold",
            &["edge 0 is B"],
        ),
        (
            format!("{fold_angles}rigid_fold = {{ edge = 4, angle = \"20 deg\" }}"),
            "pattern.rigid_fold",
            &["is a mountain"],
        ),
        (
            format!("{fold_angles}rigid_fold = {{ edge = 3, angle = \"20 deg\" }}"),
            "pattern.rigid_fold",
            &["not rigidly foldable", "vertex 3"],
        ),
    ];
    for (extra, key, words) in cases {
        let src = scene(&extra);
        let e = parse_in(&src, &dir).expect_err(&extra);
        let line = line_of(&src, "rigid_fold");
        let text = e.to_string();
        assert!(text.contains(&format!("`{key}`")) && text.contains(&format!("line {line}")), "{extra}: {text}");
        for w in words {
            assert!(text.contains(w), "{extra}: `{w}` not in {text}");
        }
    }
    let _ = std::fs::remove_dir_all(PathBuf::from(&dir));
}
