//! Tests of the FOLD face mesher: the invariants every mesh must keep ([`check`]), small shapes,
//! rejections, the reference FOLD files and random convex polygons.

mod kinematics;
mod properties;
mod reference_files;
mod rejections;
mod rigid_fold;
mod shapes;

use super::geometry::{cross, dot, newell, sub};
use super::{FoldMesh, NodeOrigin};
use fold_format::{Assignment, Fold, Frame};
use std::collections::HashMap;

/// Frame 0 of a FOLD document.
pub(super) fn frame(json: &str) -> Frame {
    Fold::parse(json).unwrap().frame(0).unwrap()
}

/// A 2D FOLD document from vertices and faces (edges derived: B on one face, U on two).
pub(super) fn faces_json(vertices: &[[f64; 2]], faces: &[Vec<usize>]) -> String {
    format!(r#"{{"vertices_coords": {vertices:?}, "faces_vertices": {faces:?}}}"#)
}

/// What [`check`] measured.
#[derive(Debug)]
pub(super) struct Report {
    pub quads: usize,
    pub nodes: usize,
    pub area: f64,
    /// Largest longest/shortest side ratio of a quad.
    pub aspect: f64,
    /// Smallest corner angle of a quad, degrees.
    pub min_angle: f64,
}

/// Check the mesh's invariants against the frame and positions it was built from: quad areas add
/// up to the face areas (1e-9 relative), every mesh edge is used by one or two quads (one only
/// along B/C edges or edges of one face), both sides of an edge carry the same division count (the
/// same nodes unless it is a cut), each edge has at least ceil(length / h) divisions, edge nodes lie
/// on their edge, and no quad is inverted (positive corner Jacobian about the face normal).
pub(super) fn check(frame: &Frame, positions: &[[f64; 3]], mesh: &FoldMesh, h: f64) -> Report {
    let x = |n: usize| mesh.nodes[n].position;
    let face_area: f64 =
        frame.faces().iter().map(|f| half_norm(newell(&f.iter().map(|&v| positions[v]).collect::<Vec<_>>()))).sum();
    let quad_area: f64 = mesh.quads.iter().map(|q| half_norm(newell(&q.nodes.map(x)))).sum();
    assert!((quad_area - face_area).abs() <= 1e-9 * face_area, "area {quad_area} vs faces {face_area}");
    for q in &mesh.quads {
        let normal = mesh.faces[q.face].normal;
        for k in 0..4 {
            let p = x(q.nodes[k]);
            let jac = dot(cross(sub(x(q.nodes[(k + 1) % 4]), p), sub(x(q.nodes[(k + 3) % 4]), p)), normal);
            assert!(jac > 0.0, "quad {q:?} inverted at corner {k}: {jac}");
        }
    }
    check_edges(frame, positions, mesh, h);
    check_mesh_edge_use(frame, mesh);
    let (mut aspect, mut min_angle) = (0.0f64, 180.0f64);
    for q in &mesh.quads {
        let p = q.nodes.map(x);
        let sides = [0, 1, 2, 3].map(|k| super::geometry::distance(p[k], p[(k + 1) % 4]));
        aspect = aspect
            .max(sides.iter().fold(0.0, |a: f64, &b| a.max(b)) / sides.iter().fold(f64::INFINITY, |a, &b| a.min(b)));
        for k in 0..4 {
            let (u, v) = (sub(p[(k + 1) % 4], p[k]), sub(p[(k + 3) % 4], p[k]));
            let angle = dot(cross(u, v), cross(u, v)).sqrt().atan2(dot(u, v)).to_degrees();
            min_angle = min_angle.min(angle);
        }
    }
    Report { quads: mesh.quads.len(), nodes: mesh.nodes.len(), area: quad_area, aspect, min_angle }
}

fn half_norm(v: [f64; 3]) -> f64 {
    0.5 * dot(v, v).sqrt()
}

fn check_edges(frame: &Frame, positions: &[[f64; 3]], mesh: &FoldMesh, h: f64) {
    for (e, edge) in mesh.edges.iter().enumerate() {
        let [a, b] = frame.edges()[e].vertices;
        let length = super::geometry::distance(positions[a], positions[b]);
        assert!(edge.divisions as f64 >= (length / h).ceil(), "edge {e}: {} divisions", edge.divisions);
        assert_eq!(edge.sides.len(), frame.topology().edge_faces(e).len());
        for side in &edge.sides {
            assert_eq!(side.nodes.len(), edge.divisions + 1, "edge {e} face {}", side.face);
            assert_eq!(mesh.nodes[side.nodes[0]].origin, NodeOrigin::Vertex(a));
            assert_eq!(mesh.nodes[side.nodes[edge.divisions]].origin, NodeOrigin::Vertex(b));
            for (i, &n) in side.nodes.iter().enumerate() {
                let want = super::geometry::lerp(positions[a], positions[b], i as f64 / edge.divisions as f64);
                assert!(super::geometry::distance(mesh.nodes[n].position, want) <= 1e-12 * length.max(1.0));
            }
        }
        if edge.assignment != Assignment::Cut && edge.sides.len() == 2 {
            assert_eq!(edge.sides[0].nodes, edge.sides[1].nodes, "edge {e} not shared");
        }
    }
}

/// Every mesh edge is used by one or two quads; once only on a FOLD edge that is B, C or of one face.
fn check_mesh_edge_use(frame: &Frame, mesh: &FoldMesh) {
    let mut uses: HashMap<[usize; 2], usize> = HashMap::new();
    for q in &mesh.quads {
        for k in 0..4 {
            let (a, b) = (q.nodes[k], q.nodes[(k + 1) % 4]);
            *uses.entry([a.min(b), a.max(b)]).or_default() += 1;
        }
    }
    let mut free: HashMap<[usize; 2], usize> = HashMap::new();
    for (e, edge) in mesh.edges.iter().enumerate() {
        let open = edge.assignment == Assignment::Cut || frame.topology().edge_faces(e).len() == 1;
        for side in edge.sides.iter().filter(|_| open) {
            for [a, b] in side.mesh_edges() {
                free.insert([a.min(b), a.max(b)], e);
            }
        }
    }
    for (pair, n) in &uses {
        assert!(*n == 1 || *n == 2, "mesh edge {pair:?} used by {n} quads");
        assert_eq!(*n == 1, free.contains_key(pair), "mesh edge {pair:?} used {n} times");
    }
}
