//! Faces and inputs the mesher refuses, with their messages.

use super::{faces_json, frame};
use crate::fold_mesh::{flat_reference, mesh_frame, FaceProblem, FoldMeshError};

/// The error meshing a 2D pattern (taken as its own flat reference) at element size `h`.
fn reject(vertices: &[[f64; 2]], faces: &[Vec<usize>], h: f64) -> FoldMeshError {
    let f = frame(&faces_json(vertices, faces));
    mesh_frame(&f, f.vertices(), h, "bad.fold").unwrap_err()
}

fn problem(e: &FoldMeshError) -> &FaceProblem {
    match e {
        FoldMeshError::Face { problem, .. } => problem,
        other => panic!("not a face error: {other}"),
    }
}

#[test]
fn degenerate_faces() {
    let e = reject(&[[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [0.0, 1.0]], &[vec![0, 1, 2, 3]], 0.5);
    assert_eq!(
        e.to_string(),
        "pattern.file = \"bad.fold\": face 0 (vertices [0, 1, 2, 3]): degenerate: side 1 (vertex 1 → 2) has \
         length 0.000e0, at most 1e-9 × the face diagonal = 1.414e-9"
    );
    let e = reject(&[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]], &[vec![0, 1, 2]], 0.5);
    assert_eq!(problem(&e), &FaceProblem::Collinear);
    assert!(e.to_string().ends_with("degenerate: its vertices are collinear (zero area)"), "{e}");
}

#[test]
fn sliver_faces_name_the_limit() {
    // A right triangle 1 × 0.03: quad 0 (at the right angle) has a 3.43° corner at the midpoint of
    // the long side, between it and the spoke to the centroid.
    let e = reject(&[[0.0, 0.0], [1.0, 0.0], [0.0, 0.03]], &[vec![0, 1, 2]], 0.1);
    assert!(matches!(problem(&e), FaceProblem::CornerAngle { quad: 0, .. }), "{e}");
    assert!(
        e.to_string().contains(
            "face 0 (vertices [0, 1, 2]): sliver: quad 0 of its split has a 3.43° corner (allowed 5° to 175°"
        ),
        "{e}"
    );
    // A strip 1 × 0.004: 5 × 1 elements 0.2 long and 0.004 wide.
    let e = reject(&[[0.0, 0.0], [1.0, 0.0], [1.0, 0.004], [0.0, 0.004]], &[vec![0, 1, 2, 3]], 0.2);
    assert!(e.to_string().contains("sliver: quad 0 of its split gives elements of aspect 50.0"), "{e}");
    assert!(e.to_string().contains("limit 20"), "{e}");
    // The same strip meshes at a fine enough element size.
    let f = frame(&faces_json(&[[0.0, 0.0], [1.0, 0.0], [1.0, 0.004], [0.0, 0.004]], &[vec![0, 1, 2, 3]]));
    assert!(mesh_frame(&f, f.vertices(), 0.004, "ok.fold").is_ok());
}

#[test]
fn self_intersecting_boundary() {
    let e = reject(&[[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]], &[vec![0, 1, 2, 3]], 0.5);
    assert_eq!(problem(&e), &FaceProblem::SelfIntersecting { side_a: 0, side_b: 2 });
    assert!(e.to_string().contains("self-intersecting boundary"), "{e}");
    // A pinched outline: corner 4 touches side 1 (a "hole" drawn as one boundary).
    let v = [[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0], [4.0, 2.0], [1.0, 1.0]];
    let e = reject(&v, &[vec![0, 1, 2, 3, 4, 5]], 0.5);
    assert!(matches!(problem(&e), FaceProblem::SelfIntersecting { .. }), "{e}");
}

#[test]
fn non_planar_face() {
    let json = r#"{"vertices_coords": [[0,0,0],[1,0,0],[1,1,0.01],[0,1,0]], "faces_vertices": [[0,1,2,3]]}"#;
    let f = frame(json);
    let e = mesh_frame(&f, f.vertices(), 0.5, "warped.fold").unwrap_err();
    assert!(matches!(problem(&e), FaceProblem::NonPlanar { .. }), "{e}");
    assert!(
        e.to_string().contains("non-planar: vertex 0 is 2.500e-3 from the face's best-fit plane, above 1e-4"),
        "{e}"
    );
    let e = flat_reference(&f, "warped.fold").unwrap_err();
    assert!(e.to_string().starts_with("pattern.file = \"warped.fold\": not flat: vertex 0 is 2.500e-3"), "{e}");
}

#[test]
fn bad_inputs() {
    let f = frame(&faces_json(&[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]], &[vec![0, 1, 2]]));
    for h in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(mesh_frame(&f, f.vertices(), h, "x"), Err(FoldMeshError::ElementSize { .. })));
    }
    assert!(matches!(mesh_frame(&f, &f.vertices()[..2], 0.5, "x"), Err(FoldMeshError::PositionCount { .. })));
    let nan = [[0.0, 0.0, 0.0], [f64::NAN, 0.0, 0.0], [0.0, 1.0, 0.0]];
    assert!(matches!(mesh_frame(&f, &nan, 0.5, "x"), Err(FoldMeshError::NonFinite { vertex: 1, .. })));
    let e = mesh_frame(&f, f.vertices(), 1e-5, "x").unwrap_err();
    assert!(matches!(e, FoldMeshError::TooManyNodes { .. }), "{e}");
    let e = mesh_frame(&f, f.vertices(), 1e-300, "x").unwrap_err();
    assert!(matches!(e, FoldMeshError::TooManyNodes { .. }), "{e}");
    // Three triangles on one edge.
    let v = [[0.0, 0.0], [1.0, 0.0], [0.5, 1.0], [0.5, -1.0], [0.6, 0.8]];
    let f = frame(&faces_json(&v, &[vec![0, 1, 2], vec![1, 0, 3], vec![0, 1, 4]]));
    let e = mesh_frame(&f, f.vertices(), 0.5, "x").unwrap_err();
    assert_eq!(e.to_string(), "pattern.file = \"x\": edge 0: 3 faces meet along it; a sheet's edge has one or two");
}
