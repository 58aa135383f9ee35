//! Extensibility: an axial bar (the building block of bar-and-hinge models) written outside
//! `ancf-element`, against the public `Element` trait only, assembled next to ANCF plates.
mod common;
use ancf_assembly::{Model, SlotRef, System};
use ancf_element::{ElasticEnergy, Element, PlateSettings, SlotKind, Vec3};
use approx::assert_relative_eq;
use common::*;

/// Linear-elastic bar between two node positions: U = ½ (EA/L₀) (L − L₀)², lumped mass.
struct Bar {
    rest_length: f64,
    axial_stiffness: f64,
    mass: f64,
}

impl Element for Bar {
    fn slot_count(&self) -> usize {
        2
    }
    fn slot_kind(&self, slot: usize) -> SlotKind {
        SlotKind::Position { node: slot }
    }
    fn mass_matrix(&self, m: &mut [f64]) {
        m.copy_from_slice(&[0.5 * self.mass, 0.0, 0.0, 0.5 * self.mass]);
    }
    fn energy(&self, e: &[Vec3]) -> ElasticEnergy {
        let s = (e[1] - e[0]).norm() - self.rest_length;
        ElasticEnergy { membrane: 0.5 * self.axial_stiffness / self.rest_length * s * s, bending: 0.0 }
    }
    fn internal_force(&self, e: &[Vec3], f: &mut [Vec3]) {
        let d = e[1] - e[0];
        let l = d.norm();
        let g = self.axial_stiffness / self.rest_length * (l - self.rest_length) * d / l;
        f[0] = -g;
        f[1] = g;
    }
    fn position(&self, e: &[Vec3], local: [f64; 2]) -> Vec3 {
        e[0] * (1.0 - local[0]) + e[1] * local[0]
    }
}

fn plate_with_bar(with_bar: bool) -> (System, usize, usize) {
    let pm = origami_patterns::plate([10.0, 10.0], [2, 2], 90.0).unwrap().mesh().unwrap();
    let (a, c) = (pm.set("corner-x0y0").unwrap()[0], pm.set("corner-x1y1").unwrap()[0]);
    let mut model = Model::from_sheet(pm.mesh, pet(), PlateSettings::default()).unwrap();
    let (ga, gc) = (model.nodes()[a].position, model.nodes()[c].position);
    if with_bar {
        let bar = Bar { rest_length: 200f64.sqrt(), axial_stiffness: 50.0, mass: 1e-9 };
        model.add_element(Box::new(bar), vec![SlotRef::plain(ga), SlotRef::plain(gc)], vec![a, c]).unwrap();
    }
    (System::new(model).unwrap(), ga, gc)
}

#[test]
fn a_bar_element_from_outside_assembles_next_to_plates() {
    let (with, ga, gc) = plate_with_bar(true);
    let (without, _, _) = plate_with_bar(false);
    assert_eq!(with.dof_free(), without.dof_free());
    let (q, v) = {
        let mut rng = Rng(21);
        let q: Vec<f64> = with.reference_free().iter().map(|x| x + 0.05 * rng.next()).collect();
        (q, vec![0.0; with.dof_free()])
    };
    let fw = force_only(&with, &q, &v, 0.0);
    let fo = force_only(&without, &q, &v, 0.0);
    // The difference is exactly the bar's force at its two nodes.
    let mut ws = with.workspace();
    with.expand(&mut ws, &q, &v, 0.0);
    let full = with.full_state(&ws).to_vec();
    let bar = Bar { rest_length: 200f64.sqrt(), axial_stiffness: 50.0, mass: 1e-9 };
    let mut fb = [Vec3::zeros(); 2];
    bar.internal_force(&[full[ga], full[gc]], &mut fb);
    for i in 0..q.len() {
        let mut expected = 0.0;
        for (g, f) in [(ga, fb[0]), (gc, fb[1])] {
            for c in 0..3 {
                if with.free_index(g, c) == Some(i) {
                    expected -= f[c];
                }
            }
        }
        assert_relative_eq!(fw[i] - fo[i], expected, epsilon = 1e-9);
    }
    // The bar's default (finite-difference) tangent assembles consistently with the plates'.
    let e = evaluate(&with, &q, &v, 0.0);
    assert!(tangent_error(&with, &q, &v, 0.0, &e.stiffness, false, 1e-6) < 1e-6);
    let energy = with.energy(&mut ws, &q, &v, 0.0).unwrap();
    let plain = without.energy(&mut without.workspace(), &q, &v, 0.0).unwrap();
    assert_relative_eq!(
        energy.membrane - plain.membrane,
        bar.energy(&[full[ga], full[gc]]).membrane,
        max_relative = 1e-9
    );
}
