//! Assembled residual and tangents: rigid motions, crease energy, finite differences, parallel parity.
mod common;
use ancf_assembly::{CreaseCoefficient, CreaseSpec, Distribution, GvecKind, Model, SupportKind, System};
use ancf_element::{PlateSettings, PlateTerms, Vec3};
use approx::assert_relative_eq;
use common::*;
use nalgebra::{Rotation3, Unit};
use origami_patterns::{miura_ori, simple_fold, MiuraFoldState, MiuraParameters, SimpleFoldState};
use std::sync::Arc;
use tsda::Actuation;

fn springs(damping: f64, actuator: Actuation) -> CreaseSpec {
    CreaseSpec {
        stiffness: CreaseCoefficient::PerLength { value: 0.188, distribution: Distribution::Even },
        damping: CreaseCoefficient::PerNode(damping),
        actuator,
    }
}

fn fold_model(angle_deg: f64, elements: [usize; 2], settings: PlateSettings) -> (Model, origami_patterns::PatternMesh) {
    let pm =
        simple_fold(40.0, 20.0, SimpleFoldState::FoldAngle(angle_deg.to_radians()), elements).unwrap().mesh().unwrap();
    let model = Model::from_sheet(pm.mesh.clone(), pet(), settings).unwrap();
    (model, pm)
}

fn miura_model(elements: usize) -> Model {
    let p = MiuraParameters {
        cells: [2, 2],
        a: 20.0,
        b: 20.0,
        gamma: 60f64.to_radians(),
        state: MiuraFoldState::ZigzagFoldAngle(80f64.to_radians()),
        invert: false,
        elements_per_facet: [elements, elements],
    };
    let pm = miura_ori(&p).unwrap().mesh().unwrap();
    let mut model = Model::from_sheet(pm.mesh, pet(), PlateSettings::default()).unwrap();
    model.add_crease_tsdas(&springs(2e-5, Actuation::None)).unwrap();
    model
}

/// Every rigid motion of a free folded sheet (simple fold; Miura with degree-4 vertices) gives
/// zero generalized force.
#[test]
fn rigid_motions_of_folded_sheets_give_zero_force() {
    let (mut fold, _) = fold_model(60.0, [2, 2], PlateSettings::default());
    fold.add_crease_tsdas(&springs(2e-5, Actuation::None)).unwrap();
    let mut rng = Rng(17);
    for model in [fold, miura_model(1)] {
        let system = System::new(model).unwrap();
        let reference = system.model().reference_state();
        // Force scale: a 1 % stretch of every position.
        // Uniform 1 % dilation: positions and gradients scale together.
        let stretched: Vec<Vec3> = reference.iter().map(|x| 1.01 * x).collect();
        let zero = vec![0.0; system.dof_free()];
        let scale = force_only(&system, &free_from_full(&system, &stretched), &zero, 0.0)
            .iter()
            .fold(0.0_f64, |m, f| m.max(f.abs()))
            / 0.01;
        for _ in 0..4 {
            let moved = rigid(&system, &reference, &rng.rotation(), 30.0 * rng.vec());
            let f = force_only(&system, &free_from_full(&system, &moved), &zero, 0.0);
            let worst = f.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
            assert!(worst <= 1e-10 * scale, "rigid motion force {worst:e} vs scale {scale:e}");
        }
    }
}

/// Folding one facet rigidly by Δθ about the crease stores exactly ½·k_total·Δθ² in the springs
/// and nothing in the plates.
#[test]
fn folding_one_facet_stores_half_k_total_dtheta_squared() {
    let (mut model, pm) = fold_model(0.0, [2, 2], PlateSettings::default());
    model.add_crease_tsdas(&springs(0.0, Actuation::None)).unwrap();
    let system = System::new(model).unwrap();
    let reference = system.model().reference_state();
    let k_total = 0.188 * 20.0;
    for dtheta in [0.3_f64, -0.7, 1.5] {
        // Facet 2 (flat y < 0) rotates about the crease line (global Y axis through z = −40).
        let rot = *Rotation3::from_axis_angle(&Unit::new_normalize(Vec3::y()), -dtheta).matrix();
        let pivot = Vec3::new(0.0, 0.0, -40.0);
        let moved: Vec<Vec3> = reference
            .iter()
            .zip(system.model().gvecs())
            .map(|(x, g)| {
                let on_facet_2 = match (&g.kind, g.node) {
                    (GvecKind::FacetGradient { facet, .. }, _) => *facet == 1,
                    (GvecKind::Position, Some(n)) => pm.mesh.nodes[n].flat[1] < -1e-9,
                    _ => false,
                };
                match (&g.kind, on_facet_2) {
                    (GvecKind::Position, true) => rot * (x - pivot) + pivot,
                    (_, true) => rot * x,
                    _ => *x,
                }
            })
            .collect();
        let q = free_from_full(&system, &moved);
        let v = vec![0.0; q.len()];
        let mut ws = system.workspace();
        let e = system.energy(&mut ws, &q, &v, 0.0).unwrap();
        assert_relative_eq!(e.connector_potential, 0.5 * k_total * dtheta * dtheta, max_relative = 1e-12);
        assert!(e.membrane + e.bending < 1e-18, "rigid facet rotation strains nothing: {e:?}");
        let mut angles = Vec::new();
        system.fold_angles(system.full_state(&ws), &mut angles);
        for a in angles {
            assert_relative_eq!(a, dtheta, epsilon = 1e-12);
        }
    }
}

struct Ramp;
impl ancf_assembly::PrescribedMotion for Ramp {
    fn position(&self, t: f64) -> Vec3 {
        Vec3::new(0.0, 20.0 + 0.5 * t * t, 0.0)
    }
    fn velocity(&self, t: f64) -> Vec3 {
        Vec3::new(0.0, t, 0.0)
    }
    fn acceleration(&self, _t: f64) -> Vec3 {
        Vec3::new(0.0, 1.0, 0.0)
    }
}

/// A small folded sheet with every kind of contribution: clamped and pinned supports, point
/// masses, gravity, crease springs + dampers + actuator, a point force and a nodal moment.
fn loaded_fold(terms: PlateTerms) -> System {
    loaded_fold_mesh(terms, [2, 2])
}

fn loaded_fold_mesh(terms: PlateTerms, elements: [usize; 2]) -> System {
    let settings = PlateSettings { terms, ..Default::default() };
    let (mut model, pm) = fold_model(60.0, elements, settings);
    model.add_crease_tsdas(&springs(0.3, Actuation::Constant(-0.05))).unwrap();
    for &n in pm.set("top-edge").unwrap() {
        model.support(n, SupportKind::Clamped).unwrap();
    }
    let bottom = pm.set("bottom-edge").unwrap().to_vec();
    for &n in &bottom {
        model.add_point_mass(n, 5.43e-6 / bottom.len() as f64).unwrap();
    }
    model.set_gravity(Vec3::new(0.0, 0.0, -9810.0)).unwrap();
    model.add_point_force(bottom[0], Arc::new(|t| Vec3::new(1e-3 * t, 0.0, -2e-3))).unwrap();
    model.add_nodal_moment(bottom[1], Arc::new(|_| Vec3::new(0.0, 0.02, 0.01))).unwrap();
    System::new(model).unwrap()
}

fn perturbed(system: &System, seed: u64, amplitude: f64) -> (Vec<f64>, Vec<f64>) {
    let mut rng = Rng(seed);
    let mut q = system.reference_free();
    for (i, x) in q.iter_mut().enumerate() {
        *x += amplitude * rng.next() * if system.dof_scale(i) > 1.0 { 5.0 } else { 0.2 };
    }
    let v: Vec<f64> = (0..q.len()).map(|_| 10.0 * rng.next()).collect();
    (q, v)
}

#[test]
fn assembled_tangents_match_finite_differences() {
    // Whole system: plates dominate the scale.
    let system = loaded_fold(PlateTerms::default());
    let (q, v) = perturbed(&system, 5, 0.05);
    let e = evaluate(&system, &q, &v, 0.3);
    let ek = tangent_error(&system, &q, &v, 0.3, &e.stiffness, false, 1e-6);
    assert!(ek < 1e-6, "K vs FD: {ek:e}");
    // Connectors and loads alone (plates switched off), so that their small tangents are tested
    // at their own scale.
    let system = loaded_fold(PlateTerms { membrane: false, bending: false });
    let e = evaluate(&system, &q, &v, 0.3);
    let ek = tangent_error(&system, &q, &v, 0.3, &e.stiffness, false, 1e-6);
    let ec = tangent_error(&system, &q, &v, 0.3, &e.damping, true, 1e-4);
    assert!(ek < 1e-6, "connector K vs FD: {ek:e}");
    assert!(ec < 1e-8, "connector C vs FD: {ec:e}");
}

#[test]
fn stress_free_reference_has_zero_generalized_force_without_loads() {
    let (mut model, _) = fold_model(60.0, [4, 4], PlateSettings::default());
    model.add_crease_tsdas(&springs(2e-5, Actuation::None)).unwrap();
    let system = System::new(model).unwrap();
    let q = system.reference_free();
    let f = force_only(&system, &q, &vec![0.0; q.len()], 0.0);
    // Relative to the force of a unit membrane strain across the sheet, E·t·w ≈ 1.8e4 N.
    let worst = f.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    assert!(worst < 1e-12 * 7090.0 * 0.127 * 20.0, "max {worst:e}");
    assert_eq!(system.effects().len(), 2);
}

#[test]
fn parallel_assembly_equals_serial_assembly() {
    // 2 × 4×4 = 32 elements: large enough for the parallel path (small chunks run serially).
    let system = loaded_fold_mesh(PlateTerms::default(), [4, 4]);
    assert_eq!(system.model().elements().len(), 32);
    let (q, v) = perturbed(&system, 9, 0.05);
    let results = serial_and_parallel(&system, &q, &v, 0.1);
    assert_eq!(results[0], results[1], "serial and parallel assembly must agree exactly");
}

#[test]
fn mass_matrix_is_symmetric_and_gravity_is_consistent() {
    let system = loaded_fold(PlateTerms::default());
    let d = dense(&system, system.mass());
    let n = system.dof_free();
    let largest = system.mass().iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    for i in 0..n {
        for j in 0..n {
            assert!((d[i][j] - d[j][i]).abs() <= 1e-14 * largest, "M[{i}][{j}]");
        }
    }
    // Gravity potential of a rigid lift by 1 mm of a free (unsupported) sheet = total weight × 1 mm.
    let (mut model, pm) = fold_model(60.0, [2, 2], PlateSettings::default());
    let bottom = pm.set("bottom-edge").unwrap().to_vec();
    for &n in &bottom {
        model.add_point_mass(n, 5.43e-6 / bottom.len() as f64).unwrap();
    }
    model.set_gravity(Vec3::new(0.0, 0.0, -9810.0)).unwrap();
    let system = System::new(model).unwrap();
    let lifted: Vec<Vec3> = system
        .model()
        .reference_state()
        .iter()
        .zip(system.model().gvecs())
        .map(|(x, g)| if g.kind == GvecKind::Position { x + Vec3::z() } else { *x })
        .collect();
    let q = free_from_full(&system, &lifted);
    let zero = vec![0.0; q.len()];
    let mut ws = system.workspace();
    let e = system.energy(&mut ws, &q, &zero, 0.0).unwrap();
    let total_mass = 2.0 * 1.384e-9 * 0.127 * 800.0 + 5.43e-6;
    assert_relative_eq!(e.gravity_potential, total_mass * 9810.0, max_relative = 1e-12);
    assert_eq!(e.kinetic, 0.0);
    assert!(system.effects().iter().any(|s| s == "gravity"));
}

#[test]
fn prescribed_motion_enters_positions_velocities_and_inertia() {
    let (mut model, pm) = fold_model(30.0, [2, 2], PlateSettings::default());
    let corner = origami_patterns::nearest_flat(&pm.mesh, [20.0, 40.0]).unwrap();
    model.prescribe_position(corner, Arc::new(Ramp)).unwrap();
    let system = System::new(model).unwrap();
    let q = system.reference_free();
    let v = vec![0.0; q.len()];
    let mut ws = system.workspace();
    system.expand(&mut ws, &q, &v, 2.0);
    let g = system.model().nodes()[corner].position;
    assert_relative_eq!(system.full_state(&ws)[g].y, 22.0);
    // Inertia coupling: the prescribed acceleration pulls on neighbouring free DOF.
    let f = force_only(&system, &q, &v, 2.0);
    assert!(f.iter().any(|x| x.abs() > 0.0));
    assert!(system.effects().iter().any(|s| s == "prescribed motion"));
}

#[test]
fn pinned_support_fixes_only_the_position() {
    let (mut model, pm) = fold_model(30.0, [2, 2], PlateSettings::default());
    let n = pm.set("bottom-edge-mid").unwrap()[0];
    let before = model.dof_total();
    model.support(n, SupportKind::Pinned).unwrap();
    let system = System::new(model).unwrap();
    assert_eq!(system.dof_free(), before - 3);
    assert!(system.describe_dof(0).contains("node"));
}

/// A 100 × 20 mm plate pinned at one corner and hinged to ground there by a general TSDA about
/// global Z (the seed's rigid pendulum setup).
fn plate_hinged_to_ground(law: tsda::LinearSpringDamper) -> System {
    let pm = origami_patterns::plate([0.1, 0.02], [2, 1], 90.0).unwrap().mesh().unwrap();
    let pivot = pm.set("corner-x0y0").unwrap()[0];
    let mut model = Model::from_sheet(pm.mesh.clone(), pet(), PlateSettings::default()).unwrap();
    model.support(pivot, SupportKind::Pinned).unwrap();
    let corner_slots = {
        let el = model.elements().iter().find(|e| e.nodes[0] == pivot).unwrap();
        [el.slots[1], el.slots[2]]
    };
    let r = model.reference_state();
    let reference = corner_slots.map(|s| s.coeff * r[s.gvec]);
    let tsda = ancf_assembly::RevoluteConnector::to_ground(law, Vec3::z(), corner_slots, reference).unwrap();
    assert_eq!(tsda.rest_angle(), 0.0);
    model.add_connector(Box::new(tsda)).unwrap();
    System::new(model).unwrap()
}

/// The hinged plate: a rigid rotation by φ about Z through the pivot stores ½kφ², and the
/// assembled tangent matches finite differences.
#[test]
fn ground_tsda_restores_rotation_about_its_axis() {
    let system = plate_hinged_to_ground(tsda::LinearSpringDamper::new(1000.0, 0.5));
    let reference = system.model().reference_state();
    for phi in [0.2_f64, -1.1, 2.5] {
        let rot = *Rotation3::from_axis_angle(&Unit::new_normalize(Vec3::z()), phi).matrix();
        let moved = rigid(&system, &reference, &rot, Vec3::zeros());
        let q = free_from_full(&system, &moved);
        let zero = vec![0.0; q.len()];
        let e = system.energy(&mut system.workspace(), &q, &zero, 0.0).unwrap();
        assert_relative_eq!(e.connector_potential, 500.0 * phi * phi, max_relative = 1e-12);
    }
    let (q, v) = perturbed(&system, 3, 0.001);
    let e = evaluate(&system, &q, &v, 0.0);
    assert!(tangent_error(&system, &q, &v, 0.0, &e.stiffness, false, 1e-7) < 1e-6);
    assert!(tangent_error(&system, &q, &v, 0.0, &e.damping, true, 1e-4) < 1e-6);
}

#[test]
fn conservative_part_is_minus_the_gradient_of_the_potential() {
    // Every contribution present (plates, crease springs with dampers and actuator, gravity, point
    // force, nodal moment): V is the sum the energy report gives, and Q_c = −∂V/∂q.
    for terms in [PlateTerms::default(), PlateTerms { membrane: false, bending: false }] {
        let system = loaded_fold(terms);
        let (q, v) = perturbed(&system, 11, 0.05);
        let mut ws = system.workspace();
        let mut qc = vec![0.0; q.len()];
        let pot = system.potential(&mut ws, &q, &mut qc).unwrap();
        let e = system.energy(&mut ws, &q, &v, 0.3).unwrap();
        let sum = e.membrane + e.bending + e.connector_potential + e.gravity_potential;
        assert_relative_eq!(pot, sum, max_relative = 1e-12, epsilon = 1e-300);
        let err = potential_gradient_error(&system, &q);
        assert!(err < 1e-6, "{terms:?}: Q_c vs −∂V/∂q {err:e}");
    }
    // Without damper, actuator and applied loads the conservative part is the whole force at rest.
    let (mut model, _) = fold_model(60.0, [2, 2], PlateSettings::default());
    model.add_crease_tsdas(&springs(0.0, Actuation::None)).unwrap();
    model.set_gravity(Vec3::new(0.0, 0.0, -9810.0)).unwrap();
    let system = System::new(model).unwrap();
    let (q, _) = perturbed(&system, 13, 0.05);
    let zero = vec![0.0; q.len()];
    let full = force_only(&system, &q, &zero, 0.7);
    let mut qc = vec![0.0; q.len()];
    system.potential(&mut system.workspace(), &q, &mut qc).unwrap();
    let scale = full.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    for (a, b) in qc.iter().zip(&full) {
        assert!((a - b).abs() <= 1e-13 * scale, "{a} vs {b}");
    }
}

#[test]
fn potential_of_a_ground_tsda_and_refusal_of_non_autonomous_models() {
    let law = tsda::LinearSpringDamper::new(1000.0, 0.5).with_actuator(Actuation::Constant(0.2));
    let system = plate_hinged_to_ground(law);
    let (q, _) = perturbed(&system, 17, 0.001);
    let err = potential_gradient_error(&system, &q);
    assert!(err < 1e-6, "ground TSDA: Q_c vs −∂V/∂q {err:e}");
    // A prescribed motion makes the potential time-dependent: refused with a reason.
    let (mut model, pm) = fold_model(30.0, [2, 2], PlateSettings::default());
    let corner = origami_patterns::nearest_flat(&pm.mesh, [20.0, 40.0]).unwrap();
    model.prescribe_position(corner, Arc::new(Ramp)).unwrap();
    let system = System::new(model).unwrap();
    let q = system.reference_free();
    let err = system.potential(&mut system.workspace(), &q, &mut vec![0.0; q.len()]).unwrap_err();
    assert!(err.to_string().contains("prescribed motion"), "{err}");
    // So does a gravity factor history (the static solver's load factor).
    let (mut model, _) = fold_model(30.0, [2, 2], PlateSettings::default());
    model.set_gravity(Vec3::new(0.0, 0.0, -9810.0)).unwrap();
    model.set_gravity_factor(Arc::new(|t| t));
    let system = System::new(model).unwrap();
    let q = system.reference_free();
    assert!(system.potential(&mut system.workspace(), &q, &mut vec![0.0; q.len()]).is_err());
}
