//! Seed §2.3, Fig. 2a: a rigid pendulum pivoted to ground by a general TSDA (k_t = 1000 N·m/rad)
//! rotating about the global Z axis under gravity.
//!
//! Geometry and mass (SI): a steel-like link, L = 1 m × w = 0.1 m × t = 0.01 m, ρ = 7850 kg/m³
//! (m = 7.85 kg), made stiff with E = 2·10¹⁴ Pa (1000× steel, ν = 0.3), meshed 4 × 2 ANCF plates.
//! It lies along +X in the XY plane, pinned at the middle of its short edge (0, w/2, 0), where a
//! ground TSDA about +Z (rest angle 0) resists rotation; gravity acts along −Y, so the link swings in
//! its own plane. Reference: the one-degree-of-freedom equation of the same rigid body,
//! I φ̈ = −k_t φ − m g (L/2) cos φ with I = m (L²/3 + w²/12), integrated with RK4 at 1e-5 s.
//! Pass: the tip's (point P = (L, w/2)) vertical displacement over 1 s is within 0.5 % of the
//! reference's range.
use ancf_assembly::{Assembled, Model, RevoluteConnector, SupportKind, System};
use ancf_element::{PlateSection, PlateSettings, Vec3};
use solver::integrator::{
    simulate, DriverOptions, GeneralizedAlpha, GeneralizedAlphaForm, Integrator, NewtonOptions, NewtonStrategy,
};
use std::ops::ControlFlow;

const L: f64 = 1.0;
const W: f64 = 0.1;
const T: f64 = 0.01;
const RHO: f64 = 7850.0;
const K: f64 = 1000.0;
const G: f64 = 9.81;

fn reference_tip(times: &[f64]) -> Vec<f64> {
    let m = RHO * L * W * T;
    let inertia = m * (L * L / 3.0 + W * W / 12.0);
    let rhs = |phi: f64, omega: f64| (omega, (-K * phi - m * G * 0.5 * L * phi.cos()) / inertia);
    let (mut phi, mut omega, mut t) = (0.0_f64, 0.0_f64, 0.0_f64);
    let h = 1e-5_f64;
    let mut out = Vec::with_capacity(times.len());
    for &target in times {
        while t < target - 1e-12 {
            let dt = h.min(target - t);
            let (k1p, k1w) = rhs(phi, omega);
            let (k2p, k2w) = rhs(phi + 0.5 * dt * k1p, omega + 0.5 * dt * k1w);
            let (k3p, k3w) = rhs(phi + 0.5 * dt * k2p, omega + 0.5 * dt * k2w);
            let (k4p, k4w) = rhs(phi + dt * k3p, omega + dt * k3w);
            phi += dt / 6.0 * (k1p + 2.0 * k2p + 2.0 * k3p + k4p);
            omega += dt / 6.0 * (k1w + 2.0 * k2w + 2.0 * k3w + k4w);
            t += dt;
        }
        out.push(L * phi.sin());
    }
    out
}

/// Largest tip error against the one-DOF solution and the tip's range, with `options`.
fn tip_error(options: NewtonOptions) -> (f64, f64) {
    let section = PlateSection::new(2e14, 0.3, T, RHO).unwrap();
    let pm = origami_patterns::plate([L, W], [4, 2], 90.0).unwrap().mesh().unwrap();
    let pivot = origami_patterns::nearest_flat(&pm.mesh, [0.0, 0.5 * W]).unwrap();
    let tip = origami_patterns::nearest_flat(&pm.mesh, [L, 0.5 * W]).unwrap();
    let mut model = Model::from_sheet(pm.mesh, section, PlateSettings::default()).unwrap();
    model.support(pivot, SupportKind::Pinned).unwrap();
    model.set_gravity(Vec3::new(0.0, -G, 0.0)).unwrap();
    let slots = {
        let (el, local) =
            model.elements().iter().find_map(|e| e.nodes.iter().position(|&n| n == pivot).map(|l| (e, l))).unwrap();
        [el.slots[3 * local + 1], el.slots[3 * local + 2]]
    };
    let r = model.reference_state();
    let tsda = RevoluteConnector::to_ground(
        tsda::LinearSpringDamper::new(K, 0.0),
        Vec3::z(),
        slots,
        slots.map(|s| s.coeff * r[s.gvec]),
    )
    .unwrap();
    model.add_connector(Box::new(tsda)).unwrap();
    let tip_gvec = model.nodes()[tip].position;
    let system = System::new(model).unwrap();
    let tip_y = system.free_index(tip_gvec, 1).unwrap();
    let mut sys = Assembled::new(system);
    let q0 = sys.system.reference_free();
    let v0 = vec![0.0; q0.len()];
    let mut integrator = GeneralizedAlpha::new(&sys, 0.8, GeneralizedAlphaForm::ArnoldBruls, options).unwrap();
    integrator.initialize(&mut sys, 0.0, &q0, &v0).unwrap();
    let (mut times, mut tip_history) = (Vec::new(), Vec::new());
    let y0 = q0[tip_y];
    simulate(
        &mut integrator,
        &mut sys,
        &DriverOptions::new(1.0, 1e-3),
        |r| {
            times.push(r.t);
            tip_history.push(r.q[tip_y] - y0);
            ControlFlow::Continue(())
        },
        |_| {},
    )
    .unwrap();
    let reference = reference_tip(&times);
    let range = reference.iter().fold(0.0_f64, |m, y| m.max(y.abs()));
    let worst = tip_history.iter().zip(&reference).fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
    (worst, range)
}

#[test]
fn rigid_pendulum_tip_matches_the_one_dof_solution() {
    let (worst, range) = tip_error(NewtonOptions::default());
    eprintln!("rigid pendulum: range {range:.5} m, max tip error {:.3e} m ({:.4} %)", worst, 100.0 * worst / range);
    assert!(range > 0.05, "the pendulum swings (range {range})");
    assert!(worst <= 0.005 * range, "tip error {:.3e} m = {:.3} % of the range", worst, 100.0 * worst / range);
}

/// Modified Newton at the scenes' tolerance on this stiff (E = 2e14 Pa) rotating link: a
/// Jacobi-scaled residual test let it stop with membrane errors of ~1e-7 m whose elastic energy
/// swamped the swing (5.7 % tip error, energy created). The mass-scaled test must not.
#[test]
fn modified_newton_at_the_scene_tolerance_matches_full_newton() {
    let (full, range) = tip_error(NewtonOptions::default());
    for tol in [1e-7, 1e-6] {
        let options = NewtonOptions {
            strategy: NewtonStrategy::Modified { contraction_limit: 0.5, refresh_after: 8 },
            increment_tolerance: tol,
            residual_tolerance: tol,
            ..NewtonOptions::default()
        };
        let (worst, _) = tip_error(options);
        eprintln!(
            "modified Newton at {tol:e}: tip error {:.4} % (full Newton at 1e-10: {:.4} %)",
            100.0 * worst / range,
            100.0 * full / range
        );
        // Full Newton's own error is 0.03 % of the range; 0.01 % more is the bar the scene defaults meet.
        assert!(
            worst <= full + 1e-4 * range,
            "tip error {:.4} % of the range at tolerance {tol:e}",
            100.0 * worst / range
        );
    }
}
