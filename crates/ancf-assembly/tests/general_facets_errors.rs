//! `QuadSheet::build` on degenerate or unmatched meshes: typed errors naming the element or node;
//! and today's folded Miura-ori re-shared by the general rules (same DOF, rest angles, zero
//! reference energy).
mod common;
#[path = "common/quads.rs"]
mod quads;

use ancf_assembly::{GeneralMeshError, QuadSheet, SharingOptions};
use ancf_element::Vec3;
use origami_patterns::miura_ori;
use quads::Quads;

fn build(q: &Quads) -> Result<ancf_assembly::SheetMesh, GeneralMeshError> {
    q.sheet.build(&SharingOptions::default())
}

#[test]
fn degenerate_meshes_are_rejected_naming_the_element_or_node() {
    // Zero-area (collapsed) element.
    let mut q = Quads::flat();
    q.quad([[0.0, 0.0], [10.0, 0.0], [10.0, 5.0], [0.0, 5.0]], 0, 1, 1);
    let a = q.node([20.0, 0.0]);
    let b = q.node([30.0, 0.0]);
    let (c1, c2) = (q.node([10.0, 0.0]), q.node([10.0, 5.0]));
    q.sheet.add_element([c1, a, b, c2], 1);
    assert!(matches!(build(&q), Err(GeneralMeshError::DegenerateElement { element: 1, .. })), "{:?}", build(&q));
    // An element clockwise about its facet's normal (the facet's larger element sets the normal).
    let mut q = Quads::flat();
    q.quad([[0.0, 0.0], [20.0, 0.0], [20.0, 10.0], [0.0, 10.0]], 0, 1, 1);
    q.quad([[20.0, 0.0], [20.0, 5.0], [25.0, 5.0], [25.0, 0.0]], 0, 1, 1);
    assert!(matches!(build(&q), Err(GeneralMeshError::DegenerateElement { element: 1, .. })), "{:?}", build(&q));
    // Hanging node: one element on the left, two on the right sharing only the ends of its edge.
    let mut q = Quads::flat();
    q.quad([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]], 0, 1, 1);
    q.quad([[10.0, 0.0], [20.0, 0.0], [20.0, 10.0], [10.0, 10.0]], 0, 1, 2);
    let mid = q.node([10.0, 5.0]);
    assert_eq!(build(&q), Err(GeneralMeshError::HangingNode { node: mid, edge: [1, 2] }));
    // Non-planar facet.
    let mut q = Quads::flat();
    q.quad([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]], 0, 2, 1);
    let lifted = q.node([10.0, 10.0]);
    q.sheet.nodes[lifted].reference.z = 0.5;
    assert!(matches!(build(&q), Err(GeneralMeshError::NonPlanarFacet { facet: 0, .. })));
    // Three elements on one edge.
    let mut s = QuadSheet::new();
    let n: Vec<usize> =
        [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [2.0, 0.0], [2.0, 1.0], [1.0, 2.0], [0.0, 2.0]]
            .iter()
            .map(|p| s.add_node(*p, Vec3::new(p[0], p[1], 0.0)))
            .collect();
    s.add_element([n[0], n[1], n[2], n[3]], 0);
    s.add_element([n[1], n[4], n[5], n[2]], 1);
    let mut s3 = s.clone();
    let up = [s3.add_node([1.0, 0.0], Vec3::new(1.0, 0.0, 1.0)), s3.add_node([1.0, 1.0], Vec3::new(1.0, 1.0, 1.0))];
    s3.add_element([n[1], up[0], up[1], n[2]], 2);
    assert_eq!(
        s3.build(&SharingOptions::default()),
        Err(GeneralMeshError::NonManifoldEdge { nodes: [n[1], n[2]], count: 3 })
    );
    let nan = SharingOptions { tolerance: f64::NAN, ..Default::default() };
    assert!(matches!(s.build(&nan), Err(GeneralMeshError::InvalidOptions(_))));
    assert_eq!(QuadSheet::new().build(&SharingOptions::default()), Err(GeneralMeshError::Empty));
    // A corner index out of range.
    let mut bad = s.clone();
    bad.add_element([n[0], n[1], 99, n[3]], 0);
    assert_eq!(
        bad.build(&SharingOptions::default()),
        Err(GeneralMeshError::BadCorner { element: 2, corner: 2, node: 99 })
    );
}

#[test]
fn sliver_and_nearly_straight_sectors_are_refused_with_their_angle() {
    // Two facets meeting at a crease that bends by 1° at node (10, 0): the sector above it is
    // 179°, within 2° of straight.
    let mut q = Quads::flat();
    let bend = 10.0 * 1f64.to_radians().tan();
    q.quad([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]], 0, 1, 1);
    q.quad([[10.0, 0.0], [20.0, bend], [20.0, 10.0], [10.0, 10.0]], 0, 1, 1);
    q.quad([[0.0, -10.0], [10.0, -10.0], [10.0, 0.0], [0.0, 0.0]], 1, 1, 1);
    q.quad([[10.0, -10.0], [20.0, -10.0], [20.0, bend], [10.0, 0.0]], 1, 1, 1);
    match build(&q) {
        Err(GeneralMeshError::SliverSector { angle_degrees, .. }) => {
            assert!((angle_degrees - 179.0).abs() < 1e-6 || (angle_degrees - 181.0).abs() < 1e-6, "{angle_degrees}")
        }
        other => panic!("expected a sliver sector, got {other:?}"),
    }
}

#[test]
fn folded_miura_shared_by_the_general_rules_matches_the_parallelogram_mesher() {
    let p = common::miura(3);
    let today = miura_ori(&p).unwrap().mesh().unwrap().mesh;
    let mut sheet = QuadSheet::new();
    for n in &today.nodes {
        sheet.add_node(n.flat, n.reference);
    }
    for e in &today.elements {
        sheet.add_element(e.nodes, e.facet);
    }
    let general = sheet.build(&SharingOptions::default()).unwrap();
    assert_eq!(3 * general.gvecs.len(), 1755, "same DOF as the parallelogram mesher");
    assert_eq!(general.crease_nodes.len(), today.crease_nodes.len());
    let angles = |m: &ancf_assembly::SheetMesh| {
        let r: Vec<Vec3> = m.gvecs.iter().map(|g| g.reference).collect();
        let mut a: Vec<(usize, i64)> = m
            .crease_nodes
            .iter()
            .map(|c| {
                let th = tsda::fold_angle(&c.tangent.value(&r), &c.transverse_a.value(&r), &c.transverse_b.value(&r));
                (c.node, (th.unwrap().to_degrees() * 1e6).round() as i64)
            })
            .collect();
        a.sort_unstable();
        a
    };
    assert_eq!(angles(&general), angles(&today), "rest fold angles (with sign) per crease node");
    let model = ancf_assembly::Model::from_sheet(general, common::pet(), Default::default()).unwrap();
    let r = model.reference_state();
    let energy: f64 = model
        .elements()
        .iter()
        .map(|e| e.element.energy(&e.slots.iter().map(|s| s.value(&r)).collect::<Vec<_>>()).total())
        .sum();
    assert!(energy < 1e-18, "reference energy {energy:e}");
}
