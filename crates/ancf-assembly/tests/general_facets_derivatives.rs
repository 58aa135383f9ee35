//! Finite-difference checks of the generalised gather/scatter (slots that combine two unknowns):
//! the assembled force against central differences of the potential, and the assembled tangents
//! `K`, `C` against central differences of the force, on distorted meshes with creases.
//!
//! Tolerances: a central difference with step `h` errs by `O(h²·|U'''|)` plus round-off
//! `O(ε·|U|/h)`; with `h = 1e-6` of each DOF's scale both stay near 1e-9 relative to the largest
//! entry, so 1e-6 (the tolerance of the parallelogram tests in `assembly.rs`) leaves three orders
//! of margin while a wrong coefficient or a missing term would show at O(1).
mod common;
#[path = "common/quads.rs"]
mod quads;

use ancf_assembly::{CreaseCoefficient, CreaseSpec, Model, System};
use ancf_element::{PlateSettings, Vec3};
use common::*;
use quads::*;
use std::sync::Arc;
use tsda::Actuation;

fn creased_system(build: &dyn Fn(&mut Quads)) -> System {
    let mut rng = Rng(3);
    let mut q = Quads::new(rng.rotation(), Vec3::new(1.0, 2.0, 3.0));
    build(&mut q);
    let mesh = q.build();
    let centre = mesh.elements[0].nodes[2];
    let mut model = Model::from_sheet(mesh, pet(), PlateSettings::default()).unwrap();
    let spec = CreaseSpec {
        stiffness: CreaseCoefficient::PerNode(0.7),
        damping: CreaseCoefficient::PerNode(0.05),
        actuator: Actuation::None,
    };
    model.add_crease_tsdas(&spec).unwrap();
    model.set_gravity(Vec3::new(0.0, 0.0, -9810.0)).unwrap();
    // A moment through one element's gradient slots: a connector on combined slots.
    model.add_nodal_moment(centre, Arc::new(|_t| Vec3::new(0.01, -0.02, 0.005))).unwrap();
    System::new(model).unwrap()
}

fn perturbed(system: &System, seed: u64) -> (Vec<f64>, Vec<f64>) {
    let mut rng = Rng(seed);
    let mut q = system.reference_free();
    for (i, x) in q.iter_mut().enumerate() {
        *x += 0.05 * rng.next() * if system.dof_scale(i) > 1.0 { 5.0 } else { 0.2 };
    }
    let v = (0..q.len()).map(|_| 10.0 * rng.next()).collect();
    (q, v)
}

fn meshes() -> [(&'static str, System); 4] {
    [
        ("degree-6 vertex", creased_system(&|q| degree_six(q, 1))),
        ("T-junction", creased_system(&|q| t_junction(q, 1))),
        ("creased split triangles", creased_system(&|q| creased_triangles(q, 1))),
        ("kites", creased_system(&kites)),
    ]
}

#[test]
fn force_of_combined_slots_is_minus_the_gradient_of_the_potential() {
    for (name, system) in meshes() {
        let (q, _) = perturbed(&system, 17);
        // The nodal moment has no potential: the conservative part leaves it out.
        let err = potential_gradient_error(&system, &q);
        assert!(err < 1e-6, "{name}: Q_c vs −∂V/∂q {err:e}");
    }
}

#[test]
fn tangents_of_combined_slots_match_finite_differences() {
    for (name, system) in meshes() {
        let (q, v) = perturbed(&system, 23);
        let e = evaluate(&system, &q, &v, 0.2);
        let ek = tangent_error(&system, &q, &v, 0.2, &e.stiffness, false, 1e-6);
        assert!(ek < 1e-6, "{name}: K vs FD {ek:e}");
        if system.model().crease_connectors().is_empty() {
            assert!(e.damping.iter().all(|&c| c == 0.0), "{name}: no dampers, C must vanish");
        } else {
            let ec = tangent_error(&system, &q, &v, 0.2, &e.damping, true, 1e-4);
            assert!(ec < 1e-8, "{name}: C vs FD {ec:e}");
        }
    }
}

#[test]
fn serial_and_parallel_assembly_agree_bitwise_on_combined_slots() {
    let system = creased_system(&|q| degree_six(q, 4));
    let (q, v) = perturbed(&system, 29);
    assert!(system.model().elements().len() >= 96);
    let results = serial_and_parallel(&system, &q, &v, 0.1);
    assert!(results[0] == results[1], "serial and parallel differ");
}
