//! Small shapes with counts worked out by hand from the tying rule.

use super::{check, faces_json, frame};
use crate::fold_mesh::{flat_reference, mesh_frame, FaceSplit, FoldMesh, NodeOrigin};

fn mesh(vertices: &[[f64; 2]], faces: &[Vec<usize>], h: f64) -> (FoldMesh, super::Report) {
    let f = frame(&faces_json(vertices, faces));
    let x = flat_reference(&f, "test.fold").unwrap();
    let m = mesh_frame(&f, &x, h, "test.fold").unwrap();
    let report = check(&f, &x, &m, h);
    (m, report)
}

#[test]
fn unit_square_is_one_grid() {
    let (m, r) = mesh(&[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]], &[vec![0, 1, 2, 3]], 0.3);
    assert_eq!((r.quads, r.nodes), (16, 25));
    assert_eq!(m.faces[0].split, FaceSplit::Quad);
    assert!(m.edges.iter().all(|e| e.divisions == 4));
    assert_eq!(m.set("vertex-2").unwrap().len(), 1);
    assert_eq!(m.set("edge-0").unwrap().len(), 5);
    assert_eq!(m.set("boundary").unwrap().len(), 16);
    assert_eq!(m.set("face-0").unwrap().len(), 25);
    assert!(m.set("creases").unwrap().is_empty());
    let (_, r) = mesh(&[[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]], &[vec![0, 1, 2, 3]], 0.5);
    assert_eq!((r.quads, r.nodes), (8, 15));
}

#[test]
fn two_quads_tie_the_shared_edge_to_the_longer_opposite_side() {
    // A: unit square; B: trapezoid whose side opposite the shared edge is 3 long.
    let v = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [3.0, 0.0], [3.0, 3.0]];
    let (m, r) = mesh(&v, &[vec![0, 1, 2, 3], vec![1, 4, 5, 2]], 0.5);
    let shared = m.edges.iter().position(|e| e.sides.len() == 2).unwrap();
    assert_eq!(m.edges[shared].divisions, 6, "tied to B's 3-long side, 6 divisions");
    // A: 2 × 6; B: 6 × 6 (bottom 2 → 4 tied to top 2.83 → 6).
    assert_eq!(r.quads, 12 + 36);
    assert_eq!(r.nodes, 21 + 49 - 7);
    assert_eq!(m.set("creases").unwrap().len(), 7, "a U crease between the faces");
}

#[test]
fn triangle_gives_three_conforming_quads_with_even_counts() {
    let (m, r) = mesh(&[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]], &[vec![0, 1, 2]], 0.3);
    assert_eq!(m.faces[0].split, FaceSplit::Centroid { sides: 3 });
    // Requests 4, 4, 5 (hypotenuse) and 2 × 2 (longest spoke, 0.37): all tied → 5 → even 6.
    assert!(m.edges.iter().all(|e| e.divisions == 6));
    assert_eq!(r.quads, 3 * 3 * 3);
    assert_eq!(r.nodes, 3 + 3 * 5 + 1 + 3 * 2 + 3 * 4);
    let centre = m.nodes.iter().filter(|n| n.origin == NodeOrigin::Face(0)).count();
    assert_eq!(centre, 1 + 3 * 2 + 3 * 4);
}

#[test]
fn pentagon_gives_five_quads() {
    let v: Vec<[f64; 2]> = (0..5)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / 5.0;
            [a.cos(), a.sin()]
        })
        .collect();
    let (m, r) = mesh(&v, &[vec![0, 1, 2, 3, 4]], 0.5);
    assert_eq!(m.faces[0].split, FaceSplit::Centroid { sides: 5 });
    // Side 1.18 → 3, spoke (apothem 0.81) → 2 × 2: → 4 everywhere, each quad 2 × 2.
    assert!(m.edges.iter().all(|e| e.divisions == 4));
    assert_eq!(r.quads, 5 * 4);
    assert!((r.area - 2.5 * (std::f64::consts::TAU / 5.0).sin()).abs() < 1e-12);
}

#[test]
fn l_shaped_hexagon_is_ear_clipped() {
    let v = [[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [1.0, 1.0], [1.0, 2.0], [0.0, 2.0]];
    let (m, r) = mesh(&v, &[vec![0, 1, 2, 3, 4, 5]], 0.25);
    assert_eq!(m.faces[0].split, FaceSplit::EarClipped { triangles: 4 });
    assert!((r.area - 3.0).abs() < 1e-12);
    // One group (triangles chain through their diagonals): every edge the same even count.
    let n = m.edges[0].divisions;
    assert!(n % 2 == 0 && m.edges.iter().all(|e| e.divisions == n), "{:?}", m.edges);
    assert_eq!(r.quads, 4 * 3 * (n / 2) * (n / 2));
    // Diagonal nodes are face nodes, not edge nodes: only the six FOLD edges are boundary.
    assert_eq!(m.set("boundary").unwrap().len(), 6 * n);
}

#[test]
fn even_sided_polygon_ties_alternate_sides() {
    // A triangle of side 4 with its corners cut 0.5 deep: long sides 0, 2, 4 (3), short 1, 3, 5 (0.5).
    let (l, s) = (3.0, 0.5);
    let dirs = [0.0f64, 60.0, 120.0, 180.0, 240.0, 300.0].map(|d| [d.to_radians().cos(), d.to_radians().sin()]);
    let mut v = vec![[0.5, 0.0]];
    for k in 0..5 {
        let len = if k % 2 == 0 { l } else { s };
        let p = v[k];
        v.push([p[0] + len * dirs[k][0], p[1] + len * dirs[k][1]]);
    }
    assert!((v[5][0] + s * dirs[5][0] - 0.5).abs() < 1e-12 && (v[5][1] + s * dirs[5][1]).abs() < 1e-12);
    let (m, r) = mesh(&v, &[(0..6).collect()], 0.5);
    assert_eq!(m.faces[0].split, FaceSplit::Centroid { sides: 6 });
    let d: Vec<usize> = m.edges.iter().map(|e| e.divisions).collect();
    // Even group: sides 6, spokes to the short sides' midpoints (≈ 1.8) ask 2 × 4 = 8.
    // Odd group: sides 1, spokes to the long sides' midpoints (4 / (2√3) = 1.15) ask 2 × 3 = 6.
    assert_eq!(d, vec![8, 6, 8, 6, 8, 6]);
    assert_eq!(r.quads, 6 * 4 * 3);
}

#[test]
fn non_convex_quad_is_ear_clipped_and_conforms_with_a_neighbour() {
    // A dart (reflex corner 2) next to a triangle along edge 0–1.
    let v = [[0.0, 0.0], [2.0, 0.0], [1.0, 0.5], [0.0, 2.0], [1.0, -1.0]];
    let (m, r) = mesh(&v, &[vec![0, 1, 2, 3], vec![1, 0, 4]], 0.25);
    assert_eq!(m.faces[0].split, FaceSplit::EarClipped { triangles: 2 });
    assert_eq!(m.faces[1].split, FaceSplit::Centroid { sides: 3 });
    assert!((r.area - (1.5 + 1.0)).abs() < 1e-12, "{}", r.area);
}

#[test]
fn straight_corner_is_ear_clipped() {
    // A unit square with a vertex in the middle of its bottom side (a 180° corner).
    let v = [[0.0, 0.0], [0.5, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
    let (m, r) = mesh(&v, &[vec![0, 1, 2, 3, 4]], 0.25);
    assert_eq!(m.faces[0].split, FaceSplit::EarClipped { triangles: 3 });
    assert!((r.area - 1.0).abs() < 1e-12);
    assert!(r.min_angle > 15.0, "{}", r.min_angle);
}

#[test]
fn cut_duplicates_nodes_except_at_a_slit_tip() {
    // 2 × 2 squares around vertex 4; the edge 1–4 (bottom middle to centre) is a cut.
    let json = r#"{
        "vertices_coords": [[0,0],[1,0],[2,0],[0,1],[1,1],[2,1],[0,2],[1,2],[2,2]],
        "edges_vertices": [[0,1],[1,2],[2,5],[5,8],[8,7],[7,6],[6,3],[3,0],[1,4],[3,4],[4,5],[4,7]],
        "edges_assignment": ["B","B","B","B","B","B","B","B","C","V","M","V"],
        "faces_vertices": [[0,1,4,3],[1,2,5,4],[3,4,7,6],[4,5,8,7]]
    }"#;
    let f = frame(json);
    let x = flat_reference(&f, "slit.fold").unwrap();
    let m = mesh_frame(&f, &x, 0.25, "slit.fold").unwrap();
    let r = check(&f, &x, &m, 0.25);
    assert_eq!(m.set("vertex-4").unwrap().len(), 1, "slit tip stays joined");
    assert_eq!(m.set("vertex-1").unwrap().len(), 2, "slit end on the border opens");
    let cut = &m.edges[8];
    assert_eq!(cut.sides.len(), 2);
    assert_ne!(cut.sides[0].nodes[1], cut.sides[1].nodes[1]);
    assert_eq!(cut.sides[0].nodes[4], cut.sides[1].nodes[4]);
    assert_eq!(m.set("edge-8").unwrap().len(), 2 * 5 - 1);
    assert_eq!(r.nodes, 81 + 4);
    assert_eq!(m.set("mountains").unwrap().len(), 5);
    assert_eq!(m.set("valleys").unwrap().len(), 9);
    // The border (vertex 1 twice) and both sides of the cut (vertex 4 once).
    assert_eq!(m.set("boundary").unwrap().len(), 32 + 1 + 2 * 3 + 1);
}
