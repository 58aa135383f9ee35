//! Self-contact on whole systems: two stacked plates pressed together by the upper one's weight.

mod common;

use ancf_assembly::{mesh_sheet, FlatFacet, Model, RigidPlacement, SupportKind, System};
use ancf_element::{GaussOrder, PlateSettings, Vec3};
use common::*;
use contact::{add_self_contact, NormalLaw, PlateSurface, SelfContactSpec};

/// Two 10 mm plates of one element each, unconnected, the upper one a thickness above the lower one
/// (just touching). The lower one is clamped; gravity presses the upper one onto it.
fn stacked() -> (Model, Vec<PlateSurface>, usize) {
    let facet = |origin: [f64; 2], z: f64, shift: f64| FlatFacet {
        origin,
        edge_a: [0.01, 0.0],
        edge_b: [0.0, 0.01],
        elements: [1, 1],
        placement: RigidPlacement { translation: Vec3::new(shift, 0.0, z), ..RigidPlacement::identity() },
    };
    let mesh = mesh_sheet(&[facet([0.0, 0.0], 0.0, 0.0), facet([1.0, 0.0], THICKNESS, -1.0)], &[]).unwrap();
    let plates = PlateSurface::of_sheet(&mesh);
    let lower: Vec<usize> = (0..mesh.nodes.len()).filter(|&n| mesh.nodes[n].reference[2].abs() < 1e-12).collect();
    let mut model = Model::from_sheet(mesh, section(), PlateSettings::default()).unwrap();
    for &n in &lower {
        model.support(n, SupportKind::Clamped).unwrap();
    }
    (model, plates, lower.len())
}

/// The upper plate settles a thickness minus the law's static penetration above the lower one
/// (`k φ(p) = ρ t g`, two half passes counting the pressure once: within 1e-3 — self-contact is
/// undamped, so this also says the scheme's decay has taken the bounce out), no step is rejected
/// and the energy never grows.
#[test]
fn stacked_plates_pressed_together_rest_a_thickness_apart() {
    let (mut model, plates, lower_nodes) = stacked();
    assert_eq!(lower_nodes, 4);
    model.set_gravity(Vec3::new(0.0, 0.0, -G)).unwrap();
    let k = 1000.0 * DENSITY * G;
    let law = NormalLaw::new(k, 0.0, 0.01 * THICKNESS).unwrap();
    let spec = SelfContactSpec { law, order: GaussOrder::G4, thickness: THICKNESS, exclusion_radius: None };
    let pairs = add_self_contact(&mut model, &plates, &spec).unwrap();
    assert_eq!(pairs.len(), 1);
    let system = System::new(model).unwrap();
    let q0 = system.reference_free();
    let v0 = vec![0.0; q0.len()];
    let h = run(&system, &q0, &v0, 0.1, 1e-4, 0.05);
    assert_eq!(h.stats.rejected_steps, 0);
    let (_, q, _) = h.states.last().unwrap();
    let z = mean_position_component(&system, q, 2);
    let phi = DENSITY * THICKNESS * G / k;
    let expected = (2.0 * law.smoothing * phi).sqrt();
    assert!(phi < 0.5 * law.smoothing);
    approx::assert_relative_eq!(THICKNESS - z, expected, max_relative = 1e-3);
    let e = energies(&system, &h);
    let scale = e.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    assert!(e.windows(2).all(|w| w[1] <= w[0] + 1e-9 * scale), "the energy grew");
}
