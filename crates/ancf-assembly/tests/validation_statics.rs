//! Static large-rotation checks of the plate + solver: the roll-up of a cantilever under an end
//! moment, a small-deflection cantilever against beam theory, and the crease pendulum ("Dottie")
//! equilibrium of design note T19.
use ancf_assembly::{Assembled, CreaseCoefficient, CreaseSpec, Distribution, GvecKind, Model, SupportKind, System};
use ancf_element::{PlateSection, PlateSettings, Vec3};
use solver::statics::{StaticOptions, StaticSolver};
use std::ops::ControlFlow;
use std::sync::Arc;

fn solve_static(system: System, load_steps: usize) -> (Assembled, Vec<f64>) {
    let mut sys = Assembled::new(system);
    let mut q = sys.system.reference_free();
    let options = StaticOptions { load_steps, ..StaticOptions::default() };
    let mut solver = StaticSolver::new(&sys, options).unwrap();
    solver.solve(&mut sys, &mut q, |_| ControlFlow::Continue(())).unwrap();
    (sys, q)
}

fn node_position(sys: &mut Assembled, q: &[f64], node: usize) -> Vec3 {
    let v = vec![0.0; q.len()];
    sys.system.expand(&mut sys.workspace, q, &v, 1.0);
    sys.system.full_state(&sys.workspace)[sys.system.model().nodes()[node].position]
}

/// A cantilever strip (ν = 0) under an end moment M = 2π·E·I/L closes into a full circle: the tip
/// returns to the clamp within 1 % of L, with 16 elements along the length, by load stepping.
#[test]
fn cantilever_rolls_up_into_a_circle_under_an_end_moment() {
    let (l, w, t, e) = (1.0, 0.05, 0.01, 1.0e7);
    let section = PlateSection::new(e, 0.0, t, 1000.0).unwrap();
    let pm = origami_patterns::plate([l, w], [16, 1], 90.0).unwrap().mesh().unwrap();
    let mut model = Model::from_sheet(pm.mesh.clone(), section, PlateSettings::default()).unwrap();
    for &n in pm.set("edge-x0").unwrap() {
        model.support(n, SupportKind::Clamped).unwrap();
    }
    let ei = e * w * t.powi(3) / 12.0;
    let end = pm.set("edge-x1").unwrap().to_vec();
    let m_node = -2.0 * std::f64::consts::PI * ei / l / end.len() as f64;
    for &n in &end {
        // Moment about −Y bends the strip towards +Z; λ = t is the load factor of the static solve.
        model.add_nodal_moment(n, Arc::new(move |lambda| Vec3::new(0.0, m_node * lambda, 0.0))).unwrap();
    }
    let (mut sys, q) = solve_static(System::new(model).unwrap(), 16);
    for (&n, &c) in end.iter().zip(pm.set("edge-x0").unwrap()) {
        let tip = node_position(&mut sys, &q, n);
        let clamp = pm.mesh.nodes[c].reference;
        let gap = (tip - clamp).norm();
        eprintln!("roll-up: tip {tip:?}, gap to the clamp {:.4} % of L", 100.0 * gap / l);
        assert!(gap < 0.01 * l, "tip {tip:?} should be back at the clamp {clamp:?} (gap {gap:e})");
    }
}

/// Small-deflection cantilever strip (ν = 0, so E·I with E itself, I = W t³/12) under a tip force:
/// within 1 % of P L³ / (3 E I) with 8 elements along the length.
#[test]
fn small_deflection_cantilever_matches_beam_theory() {
    let (l, w, t, e) = (40.0, 20.0, 0.127, 7090.0); // N-mm units
    let section = PlateSection::new(e, 0.0, t, 1.384e-9).unwrap();
    let pm = origami_patterns::plate([l, w], [8, 1], 90.0).unwrap().mesh().unwrap();
    let mut model = Model::from_sheet(pm.mesh.clone(), section, PlateSettings::default()).unwrap();
    for &n in pm.set("edge-x0").unwrap() {
        model.support(n, SupportKind::Clamped).unwrap();
    }
    let p = 1e-4;
    let end = pm.set("edge-x1").unwrap().to_vec();
    let share = p / end.len() as f64;
    for &n in &end {
        model.add_point_force(n, Arc::new(move |lambda| Vec3::new(0.0, 0.0, -share * lambda))).unwrap();
    }
    let (mut sys, q) = solve_static(System::new(model).unwrap(), 1);
    let deflection: f64 =
        end.iter().map(|&n| pm.mesh.nodes[n].reference.z - node_position(&mut sys, &q, n).z).sum::<f64>()
            / end.len() as f64;
    let beam = p * l.powi(3) / (3.0 * e * w * t.powi(3) / 12.0);
    eprintln!("cantilever: ANCF / beam theory = {:.6}", deflection / beam);
    assert!((deflection / beam - 1.0).abs() < 0.01, "ratio {}", deflection / beam);
}

/// Design note T19 (the "Dottie" test): facet I fixed, facet II hinged to it along a 20 mm crease,
/// flat and stress-free, gravity normal to the sheet, k_total = m_f g l / 2 (trapezoid split): the
/// rigid-facet equilibrium solves φ = cos φ, φ = 0.7390851332; stiff ANCF facets give 0.739085.
#[test]
fn crease_pendulum_static_equilibrium_solves_phi_equals_cos_phi() {
    let (l, w) = (40.0, 20.0);
    let (rho, t, g) = (1.384e-9, 0.127, 9810.0);
    let section = PlateSection::new(7.09e7, 0.187, t, rho).unwrap();
    let pm = origami_patterns::simple_fold(l, w, origami_patterns::SimpleFoldState::FoldAngle(0.0), [2, 2])
        .unwrap()
        .mesh()
        .unwrap();
    let mut model = Model::from_sheet(pm.mesh.clone(), section, PlateSettings::default()).unwrap();
    let m_f = rho * t * l * w;
    let k_total = m_f * g * l / 2.0;
    model
        .add_crease_tsdas(&CreaseSpec {
            stiffness: CreaseCoefficient::PerLength { value: k_total / w, distribution: Distribution::Tributary },
            damping: CreaseCoefficient::PerNode(0.0),
            actuator: tsda::Actuation::None,
        })
        .unwrap();
    // Fix facet I (flat y ≥ 0) including the hinge line; facet II's transverse gradients stay free.
    for (gi, gv) in pm.mesh.gvecs.iter().enumerate() {
        let flat_y = pm.mesh.nodes[gv.node.unwrap()].flat[1];
        let fixed = match gv.kind {
            GvecKind::FacetGradient { facet, .. } => facet == 0,
            _ => flat_y > -1e-9,
        };
        if fixed {
            model.fix_gvec(gi, [true; 3]).unwrap();
        }
    }
    // The flat sheet lies in the plane x = 0 with normal +X: gravity normal to it, stepped with λ.
    model.set_gravity(Vec3::new(-g, 0.0, 0.0)).unwrap();
    model.set_gravity_factor(Arc::new(|lambda| lambda));
    let (mut sys, q) = solve_static(System::new(model).unwrap(), 8);
    let v = vec![0.0; q.len()];
    sys.system.expand(&mut sys.workspace, &q, &v, 1.0);
    let mut angles = Vec::new();
    sys.system.fold_angles(sys.system.full_state(&sys.workspace), &mut angles);
    let tip = node_position(&mut sys, &q, pm.set("bottom-edge-mid").unwrap()[0]);
    let tip_angle = (-tip.x).atan2(-40.0 - tip.z);
    eprintln!("Dottie: crease angles {angles:?}, tip angle {tip_angle}");
    assert!((tip_angle - 0.739_085_69).abs() < 2e-6, "tip angle {tip_angle}");
    for a in angles {
        assert!((a.abs() - 0.739_085).abs() < 1e-5, "crease angle {a}");
        assert!(a < 0.0, "gravity folds facet II away from facet I's normal side: a mountain fold");
    }
}
