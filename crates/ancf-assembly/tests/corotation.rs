//! The sheet's corotation groups (`System::corotation`): the held-factorization corotation of
//! modified Newton is exact for rigid motions, `K(R q) = T K(q) Tᵀ`.
mod common;

use ancf_assembly::{Model, System};
use ancf_element::{PlateSettings, Vec3};
use common::{dense, evaluate, free_from_full, pet, rigid, Rng};
use solver::corotation::Corotator;

fn miura_system() -> System {
    let pm = origami_patterns::miura_ori(&common::miura(2)).unwrap().mesh().unwrap();
    System::new(Model::from_sheet(pm.mesh, pet(), PlateSettings::default()).unwrap()).unwrap()
}

/// Every free unknown of the sheet turns, every element has a frame, the map is valid.
#[test]
fn every_free_sheet_unknown_turns_with_its_elements() {
    let system = miura_system();
    let map = system.corotation().expect("a sheet has facet gradients");
    assert_eq!(map.groups, system.model().elements().len());
    assert_eq!(3 * map.vectors.len(), system.dof_free());
    map.validate(system.dof_free()).unwrap();
    for e in 0..map.groups {
        assert!(map.frame.iter().filter(|(g, _, _)| *g == e).count() >= 2, "element {e}");
    }
}

/// A deformed Miura-ori sheet and the same state turned rigidly: the stiffness at the turned
/// state equals the corotated stiffness of the first to rounding (`1e-12` of its norm, 2e-15 observed; the
/// entries are sums of up to a few hundred terms of mixed sign), while the plain held matrix is
/// off by the order of the rotation.
#[test]
fn corotated_stiffness_of_a_rigidly_turned_sheet_is_exact() {
    let system = miura_system();
    let mut rng = Rng(5);
    let deformed: Vec<Vec3> = system.model().reference_state().iter().map(|x| x + 0.02 * rng.vec()).collect();
    let turned = rigid(&system, &deformed, &rng.rotation(), 5.0 * rng.vec());
    let (q0, q1) = (free_from_full(&system, &deformed), free_from_full(&system, &turned));
    let v = vec![0.0; system.dof_free()];
    let (k0, k1) = (
        dense(&system, &evaluate(&system, &q0, &v, 0.0).stiffness),
        dense(&system, &evaluate(&system, &q1, &v, 0.0).stiffness),
    );
    let mut corotator = Corotator::new(system.corotation().unwrap());
    corotator.anchor(&q0);
    corotator.update(&q1);
    let product = |k: &[Vec<f64>], x: &[f64]| -> Vec<f64> {
        k.iter().map(|row| row.iter().zip(x).map(|(a, b)| a * b).sum()).collect()
    };
    let norm = |x: &[f64]| x.iter().fold(0.0_f64, |m, y| m.max(y.abs()));
    for _ in 0..3 {
        let x: Vec<f64> = (0..system.dof_free()).map(|_| rng.next()).collect();
        let exact = product(&k1, &x);
        let mut y = x.clone();
        corotator.apply(&mut y, true);
        let mut corotated = product(&k0, &y);
        corotator.apply(&mut corotated, false);
        let held = product(&k0, &x);
        let error = |a: &[f64]| norm(&a.iter().zip(&exact).map(|(a, b)| a - b).collect::<Vec<_>>()) / norm(&exact);
        assert!(error(&corotated) < 1e-12, "corotated {:e}", error(&corotated));
        assert!(error(&held) > 1e-2, "held {:e}", error(&held));
    }
}
