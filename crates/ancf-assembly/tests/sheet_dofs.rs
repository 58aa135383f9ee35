//! DOF sharing of creases (design note §6, T18): counts, reference consistency, rest angles.
mod common;
use ancf_assembly::{
    mesh_sheet, AssemblyError, CreaseCoefficient, CreaseSegment, CreaseSpec, Distribution, FlatFacet, GvecKind, Model,
    RigidPlacement, SupportKind, System,
};
use ancf_element::{PlateSettings, Vec3};
use approx::assert_relative_eq;
use common::*;
use origami_patterns::{miura_ori, simple_fold, SimpleFoldState};
use tsda::Actuation;

fn spec(k_per_length: f64, distribution: Distribution) -> CreaseSpec {
    CreaseSpec {
        stiffness: CreaseCoefficient::PerLength { value: k_per_length, distribution },
        damping: CreaseCoefficient::PerNode(2e-5),
        actuator: Actuation::None,
    }
}

fn reference_energy(model: &Model) -> f64 {
    let r = model.reference_state();
    model
        .elements()
        .iter()
        .map(|e| {
            let local: Vec<Vec3> = e.slots.iter().map(|s| s.coeff * r[s.gvec]).collect();
            e.element.energy(&local).total()
        })
        .sum()
}

#[test]
fn simple_fold_dof_counts_rest_angles_and_stiffness_split() {
    let pattern = simple_fold(40.0, 20.0, SimpleFoldState::FoldAngle(60f64.to_radians()), [4, 4]).unwrap();
    let pm = pattern.mesh().unwrap();
    assert_eq!(pm.mesh.gvecs.len(), 140);
    assert_eq!(3 * pm.mesh.gvecs.len(), 420);
    assert_eq!(pm.mesh.crease_nodes.len(), 5);
    let top = pm.set("top-edge").unwrap().to_vec();
    assert_eq!(top.len(), 5);
    let mut model = Model::from_sheet(pm.mesh.clone(), pet(), PlateSettings::default()).unwrap();
    assert!(reference_energy(&model) < 1e-20, "stress-free reference");
    let tsdas = model.add_crease_tsdas(&spec(0.188, Distribution::Even)).unwrap();
    assert_eq!(tsdas.len(), 5);
    for &(ci, _) in model.crease_connectors() {
        let con = &model.connectors()[ci];
        let r = model.reference_state();
        let e: Vec<Vec3> = con.slots().iter().map(|s| s.coeff * r[s.gvec]).collect();
        assert_relative_eq!(con.fold_angle(&e).unwrap(), 60f64.to_radians(), epsilon = 1e-12);
    }
    // Stiffness split: even (the seed's 0.752 N·mm/rad) and tributary (0.47 / 0.94).
    for (dist, want) in [(Distribution::Even, [0.752; 5]), (Distribution::Tributary, [0.47, 0.94, 0.94, 0.94, 0.47])] {
        let mut m = Model::from_sheet(pm.mesh.clone(), pet(), PlateSettings::default()).unwrap();
        m.add_crease_tsdas(&spec(0.188, dist)).unwrap();
        let r = m.reference_state();
        // The spring moment per unit of imposed angle: evaluate each connector's potential at ψ=1 rad
        // is awkward; instead use the law's stiffness through the energy of a rotated transverse vector.
        for (n, &(ci, _)) in m.crease_connectors().iter().enumerate() {
            let con = &m.connectors()[ci];
            let mut e: Vec<Vec3> = con.slots().iter().map(|s| s.coeff * r[s.gvec]).collect();
            let t = e[0].normalize();
            let rot = nalgebra::Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(t), 0.1);
            e[2] = rot * e[2];
            let mut f = vec![Vec3::zeros(); 3];
            let out = ancf_assembly::ConnectorOutput { force: &mut f, stiffness: None, damping: None };
            let energy = con.evaluate(&e, &[Vec3::zeros(); 3], 0.0, out).unwrap();
            assert_relative_eq!(energy.potential, 0.5 * want[n] * 0.01, max_relative = 1e-9);
        }
    }
    for n in top {
        model.support(n, SupportKind::Clamped).unwrap();
    }
    let system = System::new(model).unwrap();
    assert_eq!(system.dof_total(), 420);
    assert_eq!(system.dof_free(), 375);
    // Total mass from M: two 40 × 20 facets.
    let total = mass_of_translation(&system);
    assert!(total < 2.0 * 1.384e-9 * 0.127 * 800.0, "clamped nodes carry part of the mass");
    // The flat pattern rests at 0.
    let flat = simple_fold(40.0, 20.0, SimpleFoldState::FoldAngle(0.0), [4, 4]).unwrap().mesh().unwrap();
    let mut m = Model::from_sheet(flat.mesh, pet(), PlateSettings::default()).unwrap();
    m.add_crease_tsdas(&spec(0.188, Distribution::Even)).unwrap();
    let r = m.reference_state();
    for &(ci, _) in m.crease_connectors() {
        let con = &m.connectors()[ci];
        let e: Vec<Vec3> = con.slots().iter().map(|s| s.coeff * r[s.gvec]).collect();
        assert!(con.fold_angle(&e).unwrap().abs() < 1e-12);
    }
    // Dihedral-angle input is the same fold.
    let d = simple_fold(40.0, 20.0, SimpleFoldState::DihedralAngle(120f64.to_radians()), [4, 4]).unwrap();
    for (x, y) in d.facets.iter().zip(&pattern.facets) {
        assert!((x.placement.rotation - y.placement.rotation).amax() < 1e-14);
    }
}

/// uᵀ M u for a unit translation along x of the free DOF.
fn mass_of_translation(system: &System) -> f64 {
    let n = system.dof_free();
    let mut u = vec![0.0; n];
    for (g, gv) in system.model().gvecs().iter().enumerate() {
        if gv.kind == GvecKind::Position {
            if let Some(i) = system.free_index(g, 0) {
                u[i] = 1.0;
            }
        }
    }
    let mut total = 0.0;
    for j in 0..n {
        for p in system.col_ptr()[j]..system.col_ptr()[j + 1] {
            total += u[system.row_idx()[p]] * system.mass()[p] * u[j];
        }
    }
    total
}

#[test]
fn miura_dof_counts_vertex_sharing_and_rest_angles() {
    let coarse = miura_ori(&miura(1)).unwrap().mesh().unwrap();
    assert_eq!(3 * coarse.mesh.gvecs.len(), 315);
    let pm = miura_ori(&miura(3)).unwrap().mesh().unwrap();
    assert_eq!(3 * pm.mesh.gvecs.len(), 1755);
    assert_eq!(pm.mesh.elements.len(), 144);
    assert_eq!(pm.mesh.crease_nodes.len(), 96);
    // DOF per node: 15 at an interior degree-4 vertex, 12 at an interior crease node.
    let per_node = |n: usize| 3 * pm.mesh.gvecs.iter().filter(|g| g.node == Some(n)).count();
    let vertex = origami_patterns::nearest_flat(&pm.mesh, [40.0 + 10.0, 20.0 * 60f64.to_radians().sin()]).unwrap();
    assert_eq!(per_node(vertex), 15);
    let on_crease: Vec<usize> = pm.mesh.crease_nodes.iter().map(|c| c.node).collect();
    let interior_crease_node =
        on_crease.iter().copied().find(|&n| on_crease.iter().filter(|&&m| m == n).count() == 1 && per_node(n) == 12);
    assert!(interior_crease_node.is_some());
    let mut model = Model::from_sheet(pm.mesh.clone(), pet(), PlateSettings::default()).unwrap();
    assert!(reference_energy(&model) < 1e-18);
    model.add_crease_tsdas(&spec(0.188, Distribution::Even)).unwrap();
    let r = model.reference_state();
    let (mut zig, mut straight) = (Vec::new(), Vec::new());
    let zig_segments: Vec<usize> = (0..pm.mesh.segments.len())
        .filter(|&s| {
            let seg = pm.mesh.segments[s];
            ((seg.end[0] - seg.start[0]).hypot(seg.end[1] - seg.start[1]) - 20.0).abs() < 1e-9
                && (seg.end[1] - seg.start[1]).abs() > 1.0
        })
        .collect();
    for &(ci, cn) in model.crease_connectors() {
        let con = &model.connectors()[ci];
        let e: Vec<Vec3> = con.slots().iter().map(|s| s.coeff * r[s.gvec]).collect();
        let th = con.fold_angle(&e).unwrap().to_degrees();
        if zig_segments.contains(&model.crease_nodes()[cn].segment) {
            zig.push(th);
        } else {
            straight.push(th);
        }
    }
    assert!(zig.iter().all(|t| (t.abs() - 80.0).abs() < 1e-3), "zigzag {zig:?}");
    assert!(straight.iter().all(|t| (t.abs() - 45.5210).abs() < 1e-3), "straight {straight:?}");
    assert!(zig.iter().any(|&t| t > 0.0) && zig.iter().any(|&t| t < 0.0), "mountains and valleys alternate");
    let system = System::new(model).unwrap();
    assert_relative_eq!(mass_of_translation(&system), 9.742051e-7, max_relative = 1e-6);
}

fn two_facets(shift: Vec3, reversed: bool) -> (Vec<FlatFacet>, Vec<CreaseSegment>) {
    let (l, w) = (40.0, 20.0);
    let p = origami_patterns::simple_fold(l, w, SimpleFoldState::FoldAngle(60f64.to_radians()), [2, 2]).unwrap();
    let mut facets = p.facets.clone();
    facets[1].placement.translation += shift;
    if reversed {
        // Facet 2 meshed with both local axes reversed: origin at the far corner.
        let f = facets[1];
        facets[1] = FlatFacet { origin: [w, 0.0], edge_a: [-w, 0.0], edge_b: [0.0, -l], ..f };
    }
    (facets, p.segments)
}

#[test]
fn inconsistent_reference_is_rejected() {
    let (facets, segments) = two_facets(Vec3::new(0.0, 1e-3, 0.0), false);
    match mesh_sheet(&facets, &segments) {
        Err(AssemblyError::InconsistentReference { what, .. }) => assert!(what.contains("position"), "{what}"),
        other => panic!("expected an inconsistent-reference error, got {other:?}"),
    }
}

#[test]
fn facets_with_opposite_local_axes_share_the_crease_with_sign() {
    let (facets, segments) = two_facets(Vec3::zeros(), true);
    let mesh = mesh_sheet(&facets, &segments).unwrap();
    let (same, _) = two_facets(Vec3::zeros(), false);
    assert_eq!(mesh.gvecs.len(), mesh_sheet(&same, &segments).unwrap().gvecs.len());
    assert!(mesh.elements.iter().any(|e| e.slots.iter().any(|s| s.coeff < 0.0)));
    let mut model = Model::from_sheet(mesh, pet(), PlateSettings::default()).unwrap();
    assert!(reference_energy(&model) < 1e-20);
    model.add_crease_tsdas(&spec(0.188, Distribution::Even)).unwrap();
    let r = model.reference_state();
    for &(ci, _) in model.crease_connectors() {
        let con = &model.connectors()[ci];
        let e: Vec<Vec3> = con.slots().iter().map(|s| s.coeff * r[s.gvec]).collect();
        assert_relative_eq!(con.fold_angle(&e).unwrap(), 60f64.to_radians(), epsilon = 1e-12);
    }
}

#[test]
fn bad_meshes_are_rejected_with_clear_errors() {
    let (mut facets, segments) = two_facets(Vec3::zeros(), false);
    facets[0].elements = [0, 2];
    assert!(
        matches!(mesh_sheet(&facets, &segments), Err(AssemblyError::InvalidMesh(m)) if m.contains("at least one element"))
    );
    let (mut facets, segments) = two_facets(Vec3::zeros(), false);
    facets[0].edge_a = [-20.0, 0.0];
    assert!(matches!(mesh_sheet(&facets, &segments), Err(AssemblyError::InvalidMesh(m)) if m.contains("right-handed")));
    // A crease whose nodes do not match: facet 2 meshed 3 across the crease, facet 1 meshed 2.
    let (mut facets, segments) = two_facets(Vec3::zeros(), false);
    facets[1].elements = [3, 2];
    assert!(mesh_sheet(&facets, &segments).is_err());
    let (facets, _) = two_facets(Vec3::zeros(), false);
    let nan = [CreaseSegment { start: [0.0, 0.0], end: [f64::NAN, 0.0] }];
    assert!(mesh_sheet(&facets, &nan).is_err());
    let mut huge = facets.clone();
    huge[0].elements = [5000, 5000];
    assert!(matches!(mesh_sheet(&huge, &[]), Err(AssemblyError::InvalidMesh(m)) if m.contains("limit")));
    let mut bad = facets;
    bad[0].placement = RigidPlacement { rotation: nalgebra::Matrix3::identity() * 2.0, ..bad[0].placement };
    assert!(mesh_sheet(&bad, &[]).is_err());
}
