//! Seed §2.3, Fig. 2b: a soft square plate hinged to ground at two corners by TSDAs, released flat
//! and horizontal under gravity — mesh convergence of the tip history.
//!
//! Plate (SI): 100 mm × 100 mm silicone, E = 1 MPa, ν = 0.47, t = 1 mm, ρ = 1100 kg/m³ (the size
//! and density the seed leaves open; another code with the same element family reports 4×4 vs 8×8
//! ≈ 2 % over the first 0.2 s for this plate). Corners (0, 0, 0) and (0, L, 0) are pinned; at each a
//! ground TSDA about the hinge line (global Y) with k = 0.1 N·mm/rad = 1e-4 N·m/rad and
//! c = 0.001 N·mm·s/rad = 1e-6 N·m·s/rad. Gravity −Z. Probe: midpoint of the free edge (L, L/2).
//! Pass: the difference of each mesh's tip history to the next finer one (max over the first 0.2 s,
//! in % of the history's range) shrinks with every refinement 2×2 → 4×4 → 8×8 → 16×16.
use ancf_assembly::{Assembled, Model, RevoluteConnector, SupportKind, System};
use ancf_element::{PlateSection, PlateSettings, Vec3};
use solver::integrator::{simulate, DriverOptions, GeneralizedAlpha, GeneralizedAlphaForm, Integrator, NewtonOptions};
use std::ops::ControlFlow;

const L: f64 = 0.1;
const DURATION: f64 = 0.2;
const STEP: f64 = 1e-3;

/// Vertical displacement of the free-edge midpoint at every step (t = k·STEP).
fn tip_history(n: usize) -> Vec<f64> {
    let section = PlateSection::new(1e6, 0.47, 1e-3, 1100.0).unwrap();
    let pm = origami_patterns::plate([L, L], [n, n], 90.0).unwrap().mesh().unwrap();
    let hinges = [pm.set("corner-x0y0").unwrap()[0], pm.set("corner-x0y1").unwrap()[0]];
    let tip = origami_patterns::nearest_flat(&pm.mesh, [L, 0.5 * L]).unwrap();
    let mut model = Model::from_sheet(pm.mesh, section, PlateSettings::default()).unwrap();
    model.set_gravity(Vec3::new(0.0, 0.0, -9.81)).unwrap();
    for hinge in hinges {
        model.support(hinge, SupportKind::Pinned).unwrap();
        let (el, local) =
            model.elements().iter().find_map(|e| e.nodes.iter().position(|&m| m == hinge).map(|l| (e, l))).unwrap();
        let slots = [el.slots[3 * local + 1], el.slots[3 * local + 2]];
        let r = model.reference_state();
        let law = tsda::LinearSpringDamper::new(1e-4, 1e-6);
        let tsda = RevoluteConnector::to_ground(law, Vec3::y(), slots, slots.map(|s| s.coeff * r[s.gvec])).unwrap();
        model.add_connector(Box::new(tsda)).unwrap();
    }
    let tip_gvec = model.nodes()[tip].position;
    let system = System::new(model).unwrap();
    let tip_z = system.free_index(tip_gvec, 2).unwrap();
    let mut sys = Assembled::new(system);
    let q0 = sys.system.reference_free();
    let mut integrator = GeneralizedAlpha::new(
        &sys,
        0.8,
        GeneralizedAlphaForm::ArnoldBruls,
        NewtonOptions { strategy: solver::integrator::NewtonStrategy::MODIFIED, ..NewtonOptions::default() },
    )
    .unwrap();
    integrator.initialize(&mut sys, 0.0, &q0, &vec![0.0; q0.len()]).unwrap();
    let mut history = vec![0.0];
    let mut next = STEP;
    let stats = simulate(
        &mut integrator,
        &mut sys,
        &DriverOptions::new(DURATION, STEP),
        |r| {
            // Keep the nominal grid (the driver may sub-step).
            if r.t >= next - 1e-9 {
                history.push(r.q[tip_z] - q0[tip_z]);
                next += STEP;
            }
            ControlFlow::Continue(())
        },
        |_| {},
    )
    .unwrap();
    eprintln!(
        "  {n}x{n}: {} DOF, {} steps ({} rejected), {} Newton iterations, {} factorizations, wall {:.2?} (evaluate {:.2?}, factorize {:.2?}, solve {:.2?})",
        q0.len(), stats.accepted_steps, stats.rejected_steps, stats.newton_iterations, stats.factorizations, stats.wall,
        stats.timing.evaluate, stats.timing.factorize, stats.timing.solve
    );
    history
}

#[test]
fn soft_pendulum_converges_with_mesh_refinement() {
    let meshes = [2, 4, 8, 16];
    let histories: Vec<Vec<f64>> = meshes.iter().map(|&n| tip_history(n)).collect();
    let mut differences = Vec::new();
    for w in histories.windows(2) {
        let range = w[1].iter().fold(0.0_f64, |m, z| m.max(z.abs()));
        let diff = w[0].iter().zip(&w[1]).fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
        differences.push(100.0 * diff / range);
    }
    eprintln!("soft pendulum: tip range 16x16 = {:.4} m", histories[3].iter().fold(0.0_f64, |m, z| m.max(z.abs())));
    for (i, d) in differences.iter().enumerate() {
        eprintln!("  {}x{} vs {}x{}: {:.3} % of range", meshes[i], meshes[i], meshes[i + 1], meshes[i + 1], d);
    }
    for w in differences.windows(2) {
        assert!(w[1] < w[0], "differences must shrink with refinement: {differences:?}");
    }
}
