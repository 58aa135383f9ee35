//! Issue 12: the scene read a slot's reference value from its first term only
//! (`coeff · q[gvec]`), while general facets have slots that combine up to three unknowns. A
//! square folded 90° along its diagonal (two triangles, each split into three non-parallelogram
//! quads) must rest at 90° at every crease node, and its stress-free state — crease springs and
//! ground TSDAs on — must build and carry no force (before the fix the ground TSDAs on the split
//! triangle's nodes failed to build: their first-term gradients came out parallel).

use ancf_assembly::Output;
use origami_scene::{build, parse_in, BuiltScene};
use std::path::PathBuf;

mod common;

/// The square 10 × 10 mm folded along the diagonal (0,0)–(10,10): the second triangle rotated 90°
/// valley about it, so vertex 3 = (0, 10) goes to (5, 5, 5√2).
fn folded_square() -> String {
    let z = 50f64.sqrt();
    format!(
        r#"{{"file_spec": 1.2, "frame_unit": "mm", "frame_classes": ["foldedForm"],
  "vertices_coords": [[0, 0, 0], [10, 0, 0], [10, 10, 0], [5, 5, {z}]],
  "edges_vertices": [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]],
  "edges_assignment": ["B", "B", "B", "B", "V"],
  "edges_foldAngle": [null, null, null, null, 90],
  "faces_vertices": [[0, 1, 2], [0, 2, 3]]}}"#
    )
}

fn scene(connectors: bool) -> String {
    let connector = if connectors {
        r#"
[[connectors]]
kind = "tsda-ground"
nodes = "face-1"
stiffness = "0.1 N*mm/rad"
axis = [1, 0, 0]
"#
    } else {
        ""
    };
    format!(
        r#"{sheet}
[pattern]
kind = "fold"
file = "square.fold"
reference = "folded"
element_size = "2.5 mm"

[creases]
stiffness_per_length = "0.188 N/rad"

[[supports]]
nodes = "vertex-1"
kind = "clamped"
{connector}
[effects]
crease_springs = true
connectors = {connectors}

[integrator]
kind = "static"
"#,
        sheet = common::PET_SHEET
    )
}

fn built(connectors: bool) -> BuiltScene {
    let dir = std::env::temp_dir().join(format!("origami-issue-12-slots-{}-{connectors}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("square.fold"), folded_square()).unwrap();
    let built = build(&parse_in(&scene(connectors), &dir).unwrap()).unwrap();
    let _ = std::fs::remove_dir_all(PathBuf::from(&dir));
    built
}

#[test]
fn crease_nodes_rest_at_the_folded_angle() {
    let built = built(false);
    let model = built.system.model();
    // (The crease nodes' slots are single ray tangents or transverse unknowns; their first term
    // is their value. The element slots a ground TSDA reads are not: see the next test.)
    assert!(built.crease_connectors.len() > 2);
    for c in &built.crease_connectors {
        let node = &model.crease_nodes()[c.crease_node];
        assert!(
            (c.rest_angle - std::f64::consts::FRAC_PI_2).abs() < 1e-9,
            "crease node {} (sheet node {}): rest angle {}°, expected 90°",
            c.crease_node,
            node.node,
            c.rest_angle.to_degrees()
        );
    }
}

#[test]
fn the_stress_free_state_carries_no_force() {
    let built = built(true);
    let sys = &built.system;
    assert!(sys.effects().iter().any(|e| e.contains("connector")), "{:?}", sys.effects());
    // The ground TSDAs read the gradient slots of face 1's nodes, combinations `J₁ r_X + J₂ r_Y`
    // inside the split triangle's non-parallelogram quads: their first term alone is not the
    // reference gradient (read that way, r_x and r_y came out parallel and the build failed).
    let model = sys.model();
    let gv = model.gvecs();
    let differs = model
        .elements()
        .iter()
        .flat_map(|e| e.slots.iter())
        .any(|s| s.len() > 1 && (s.coeff * gv[s.gvec].reference - s.reference_value(gv)).norm() > 1e-3);
    assert!(differs, "the test needs an element slot whose first term is not its value");
    let mut ws = sys.workspace();
    let q = sys.reference_free();
    let v = vec![0.0; q.len()];
    let mut f = vec![0.0; sys.dof_free()];
    sys.evaluate(&mut ws, &q, &v, 0.0, Output { force: &mut f, stiffness: None, damping: None }).unwrap();
    // Scale: the moment of one crease spring turned by 1 rad, over the sheet size (N).
    let scale = 0.188 * 0.01 / 0.01;
    let worst = f.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    assert!(worst < 1e-9 * scale, "largest force at the stress-free state: {worst:e} N");
}
