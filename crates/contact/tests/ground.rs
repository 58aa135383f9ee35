//! Ground contact on whole systems: a plate dropped flat comes to rest at the right height, a
//! sliding plate decelerates at μ g, and the energy never grows under the energy-decaying scheme.

mod common;

use common::*;
use contact::add_ground_contact;

/// Penalty stiffness per area: 1000 × the sheet's weight per area per unit length, so the sheet's
/// own weight compresses the penalty by ~ t/1000 (the scene's default).
fn stiffness() -> f64 {
    1000.0 * DENSITY * G
}

/// Critical damping per area of the sheet's areal mass on the penalty spring (linear branch).
fn critical_damping() -> f64 {
    2.0 * (stiffness() * DENSITY * THICKNESS).sqrt()
}

/// The penetration at which the law carries the sheet's weight: `k φ(p) = ρ t g`.
fn static_penetration() -> f64 {
    let law = ground(stiffness(), 0.0, 0.0).law;
    let phi = DENSITY * THICKNESS * G / law.stiffness;
    let p = if phi > 0.5 * law.smoothing { phi + 0.5 * law.smoothing } else { (2.0 * law.smoothing * phi).sqrt() };
    approx::assert_relative_eq!(law.penalty(p).value, phi, max_relative = 1e-12);
    p
}

/// A 20 mm sheet of 2×2 plates released flat 0.3 mm above its resting height falls, bounces on
/// the damped penalty and comes to rest: the mean mid-surface height is t/2 minus a penetration
/// below 1 % of t, the contact force balances m g (the mean acceleration of the last steps is
/// ~0, and the static penetration agrees with φ(p) = ρ t g / k), no step is rejected, and the
/// total energy never grows from one step to the next (tolerance: 1e-9 of the initial energy,
/// the Newton tolerance's size).
#[test]
fn plate_dropped_flat_rests_at_the_right_height() {
    let (mut model, plates) = square_sheet(0.02, 2, 0.5 * THICKNESS + 3e-4);
    model.set_gravity(ancf_element::Vec3::new(0.0, 0.0, -G)).unwrap();
    add_ground_contact(&mut model, &plates, &ground(stiffness(), critical_damping(), 0.3)).unwrap();
    let system = ancf_assembly::System::new(model).unwrap();
    let q0 = system.reference_free();
    let v0 = vec![0.0; q0.len()];
    let h = run(&system, &q0, &v0, 0.1, 1e-4, 0.06);
    assert_eq!(h.stats.rejected_steps, 0);
    let (_, q, v) = h.states.last().unwrap();
    let z = mean_position_component(&system, q, 2);
    let penetration = 0.5 * THICKNESS - z;
    let expected = static_penetration();
    assert!(penetration > 0.0 && penetration < 0.01 * THICKNESS, "penetration {penetration:e}");
    approx::assert_relative_eq!(penetration, expected, max_relative = 1e-3);
    let vz = mean_position_component(&system, v, 2);
    assert!(vz.abs() < 1e-6, "still moving: v_z = {vz:e}");
    let e = energies(&system, &h);
    let scale = e.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    for (i, w) in e.windows(2).enumerate() {
        assert!(w[1] <= w[0] + 1e-9 * scale, "energy grew at step {i}: {} -> {}", w[0], w[1]);
    }
}

/// A sheet resting on the ground (at its static penetration) launched at 0.3 m/s along x slides
/// with the Coulomb deceleration μ g: the slope of a linear fit of the mean x-velocity over the
/// sliding phase matches μ g within 2 % (regularisation ε = 1e-4 m/s changes it by
/// ε²/(2v²) < 1e-5 while v > 0.05 m/s). Energy never grows.
#[test]
fn sliding_plate_decelerates_at_mu_g() {
    let mu = 0.3;
    let p_static = static_penetration();
    let (mut model, plates) = square_sheet(0.02, 1, 0.5 * THICKNESS - p_static);
    model.set_gravity(ancf_element::Vec3::new(0.0, 0.0, -G)).unwrap();
    add_ground_contact(&mut model, &plates, &ground(stiffness(), critical_damping(), mu)).unwrap();
    let system = ancf_assembly::System::new(model).unwrap();
    let q0 = system.reference_free();
    let mut v0 = vec![0.0; q0.len()];
    for n in system.model().nodes() {
        if let Some(i) = system.free_index(n.position, 0) {
            v0[i] = 0.3;
        }
    }
    let h = run(&system, &q0, &v0, 0.0, 2e-4, 0.06);
    assert_eq!(h.stats.rejected_steps, 0);
    let samples: Vec<(f64, f64)> = h
        .states
        .iter()
        .map(|(t, _, v)| (*t, mean_position_component(&system, v, 0)))
        .filter(|(t, vx)| *t > 0.005 && *vx > 0.05)
        .collect();
    assert!(samples.len() > 100, "{} samples", samples.len());
    let n = samples.len() as f64;
    let (mt, mv) = samples.iter().fold((0.0, 0.0), |(a, b), (t, v)| (a + t / n, b + v / n));
    let slope = samples.iter().map(|(t, v)| (t - mt) * (v - mv)).sum::<f64>()
        / samples.iter().map(|(t, _)| (t - mt) * (t - mt)).sum::<f64>();
    approx::assert_relative_eq!(-slope, mu * G, max_relative = 0.02);
    let e = energies(&system, &h);
    let scale = e.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    for (i, w) in e.windows(2).enumerate() {
        assert!(w[1] <= w[0] + 1e-9 * scale, "energy grew at step {i}: {} -> {}", w[0], w[1]);
    }
}
