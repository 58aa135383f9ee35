//! Whole-model dynamics of bodies assembled through `ancf-assembly` and stepped by `solver`:
//! a physical pendulum on a ball joint to ground (periods against the exact elliptic-integral
//! value) and a torque-free asymmetric box (energy, angular momentum, the intermediate-axis flip),
//! with the rigidity error checked at every step.
use ancf_assembly::{Assembled, Model, System};
use ancf_element::Vec3;
use rigid_body::{add_body, Attachment, BodyDefinition, MassProperties, PlacedBody, RigidBody, Shape};
use solver::integrator::{simulate, DriverOptions, GeneralizedAlpha, GeneralizedAlphaForm, Integrator, Newmark};
use solver::integrator::{NewtonOptions, NewtonStrategy};
use std::f64::consts::PI;
use std::ops::ControlFlow;

const G: f64 = 9.81;

/// Reads a body's slots from free-DOF vectors (fixed components: their reference values).
struct Reader {
    index: [[Option<usize>; 3]; 4],
    reference: [Vec3; 4],
}

impl Reader {
    fn new(system: &System, body: &PlacedBody) -> Self {
        let index = body.gvecs.map(|g| [0, 1, 2].map(|c| system.free_index(g, c)));
        let reference = body.gvecs.map(|g| system.model().gvecs()[g].reference);
        Reader { index, reference }
    }
    fn slots(&self, q: &[f64]) -> [Vec3; 4] {
        std::array::from_fn(|s| Vec3::from_fn(|c, _| self.index[s][c].map_or(self.reference[s][c], |i| q[i])))
    }
    fn velocities(&self, v: &[f64]) -> [Vec3; 4] {
        std::array::from_fn(|s| Vec3::from_fn(|c, _| self.index[s][c].map_or(0.0, |i| v[i])))
    }
}

/// Complete elliptic integral of the first kind K(k) by the arithmetic–geometric mean.
fn elliptic_k(k: f64) -> f64 {
    let (mut a, mut b) = (1.0_f64, (1.0 - k * k).sqrt());
    for _ in 0..40 {
        (a, b) = (0.5 * (a + b), (a * b).sqrt());
    }
    PI / (2.0 * a)
}

/// A box pendulum (0.1 × 0.06 × 0.04 m, 1.2 kg) on a ball joint at the origin, its centre at
/// distance `length` at angle `theta0` from the downward vertical in the XZ plane; returns the
/// measured period (mean of full periods from upward zero crossings of the centre's x) and the
/// worst rigidity error.
/// A box on a ball joint to ground, its centre `length` below the pivot turned by `theta0`
/// about y: the system, the body and the exact period.
fn pendulum(theta0: f64, length: f64) -> (System, PlacedBody, f64) {
    let shape = Shape::Box { size: [0.1, 0.06, 0.04] };
    let props = MassProperties::of_shape(&shape, 1.2).unwrap();
    let center = Vec3::new(length * theta0.sin(), 0.0, -length * theta0.cos());
    let mut model = Model::new();
    let def = BodyDefinition {
        properties: props,
        center,
        shape: Some(shape),
        attachment: Attachment::GroundBall(Vec3::zeros()),
        penalty_frequency: 2.0 * PI * 3000.0,
    };
    let body = add_body(&mut model, &def).unwrap();
    model.set_gravity(Vec3::new(0.0, 0.0, -G)).unwrap();
    // The exact period of the physical pendulum about the pivot (rotation about y).
    let pivot_inertia = props.inertia[(1, 1)] + 1.2 * length * length;
    let t0 = 2.0 * PI * (pivot_inertia / (1.2 * G * length)).sqrt();
    let exact = t0 * 2.0 / PI * elliptic_k((0.5 * theta0).sin());
    (System::new(model).unwrap(), body, exact)
}

fn pendulum_period(theta0: f64, length: f64, periods: f64) -> (f64, f64, f64) {
    let (system, body, exact) = pendulum(theta0, length);
    let mut sys = Assembled::new(system);
    let q0 = sys.system.reference_free();
    let v0 = vec![0.0; q0.len()];
    let h = exact / 1000.0;
    let mut integrator =
        GeneralizedAlpha::new(&sys, 0.9, GeneralizedAlphaForm::ArnoldBruls, NewtonOptions::default()).unwrap();
    integrator.initialize(&mut sys, 0.0, &q0, &v0).unwrap();
    let (mut crossings, mut last, mut worst) = (Vec::new(), None::<(f64, f64)>, 0.0_f64);
    let reader = Reader::new(&sys.system, &body);
    simulate(
        &mut integrator,
        &mut sys,
        &DriverOptions::new(periods * exact, h),
        |r| {
            let e = reader.slots(r.q);
            worst = worst.max(RigidBody::rigidity_error(&e));
            let x = body.body.center(&e).x;
            if let Some((tp, xp)) = last {
                if xp < 0.0 && x >= 0.0 {
                    crossings.push(tp + (r.t - tp) * (-xp) / (x - xp));
                }
            }
            last = Some((r.t, x));
            ControlFlow::Continue(())
        },
        |_| {},
    )
    .unwrap();
    assert!(crossings.len() >= 2, "the pendulum swings: {} crossings", crossings.len());
    let measured = (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64;
    (measured, exact, worst)
}

/// Small angle (2°, where the elliptic factor is 1 + θ²/16 = 1.000076) and large (120°, 1.373):
/// both within 0.1 % of the exact period; the step (T/1000) makes generalized-α's period error
/// ~(ωh)²/12 ≈ 3e-6 and the penalty's strain (ω/ω_p)² ≈ 1e-8, so 0.1 % tests the model.
#[test]
fn physical_pendulum_periods_match_the_elliptic_integral() {
    for (theta0, name) in [(2f64.to_radians(), "small"), (120f64.to_radians(), "large")] {
        let (measured, exact, worst) = pendulum_period(theta0, 0.3, 2.2);
        let error = (measured - exact).abs() / exact;
        eprintln!(
            "{name} amplitude: period {measured:.6} s, exact {exact:.6} s, error {error:.2e}, rigidity {worst:.1e}"
        );
        assert!(error < 1e-3, "{name}-amplitude period off by {:.3} %", 100.0 * error);
        assert!(worst < 1e-6, "rigidity error {worst:e}");
    }
}

/// Body-frame angular velocity `Rᵀ ω`, `ω = ½ Σ uᵢ × u̇ᵢ` (exact for orthonormal axes).
fn body_angular_velocity(e: &[Vec3; 4], v: &[Vec3; 4]) -> Vec3 {
    let w = (1..4).fold(Vec3::zeros(), |w, i| w + e[i].cross(&v[i])) * 0.5;
    RigidBody::rotation(e).transpose() * w
}

/// A free 0.3 × 0.2 × 0.1 m box (principal moments 1 : 2 : 2.6) spun at 1 rev/s about its
/// intermediate axis y with a 1e-3 perturbation, no gravity, stepped for 6 s by the
/// energy-conserving mean-value Newmark scheme at step `h`: returns the worst relative drifts of
/// the total energy (kinetic + penalty) and of the angular momentum, the worst rigidity error and
/// the lowest body-frame ω_y / Ω.
fn torque_free_box(h: f64) -> (f64, f64, f64, f64) {
    let shape = Shape::Box { size: [0.3, 0.2, 0.1] };
    let props = MassProperties::of_shape(&shape, 1.0).unwrap();
    let mut model = Model::new();
    let def = BodyDefinition {
        properties: props,
        center: Vec3::new(0.1, -0.2, 0.5),
        shape: Some(shape),
        attachment: Attachment::Free,
        penalty_frequency: 2.0 * PI * 3000.0,
    };
    let body = add_body(&mut model, &def).unwrap();
    let system = System::new(model).unwrap();
    let reader = Reader::new(&system, &body);
    let spin = 2.0 * PI;
    let omega = Vec3::new(1e-3 * spin, spin, 0.5e-3 * spin);
    let q0 = system.reference_free();
    let mut v0 = vec![0.0; q0.len()];
    for &g in &body.gvecs[1..] {
        let rate = omega.cross(&system.model().gvecs()[g].reference);
        for c in 0..3 {
            v0[system.free_index(g, c).unwrap()] = rate[c];
        }
    }
    let mut sys = Assembled::new(system);
    let energy = |e: &[Vec3; 4], v: &[Vec3; 4]| {
        use ancf_element::Element;
        body.body.kinetic_energy(v) + body.body.energy(e).membrane
    };
    let (e0, w0) = (reader.slots(&q0), reader.velocities(&v0));
    let (energy0, momentum0) = (energy(&e0, &w0), body.body.angular_momentum(&e0, &w0));
    let mut integrator = Newmark::energy_conserving(&sys, NewtonOptions::default()).unwrap();
    integrator.initialize(&mut sys, 0.0, &q0, &v0).unwrap();
    let mut worst = (0.0_f64, 0.0_f64, 0.0_f64, 1.0_f64);
    simulate(
        &mut integrator,
        &mut sys,
        &DriverOptions::new(6.0, h),
        |r| {
            let (e, w) = (reader.slots(r.q), reader.velocities(r.v));
            worst.0 = worst.0.max((energy(&e, &w) - energy0).abs() / energy0);
            worst.1 = worst.1.max((body.body.angular_momentum(&e, &w) - momentum0).norm() / momentum0.norm());
            worst.2 = worst.2.max(RigidBody::rigidity_error(&e));
            worst.3 = worst.3.min(body_angular_velocity(&e, &w).y / spin);
            ControlFlow::Continue(())
        },
        |_| {},
    )
    .unwrap();
    worst
}

/// The Dzhanibekov flip (growth rate Ω √((I₂−I₁)(I₃−I₂)/(I₁I₃)) = 0.48 Ω: ~2.3 s from 1e-3 to
/// O(1)) turns ω_y from +Ω to below −0.9 Ω. The mean-value scheme keeps the energy to 1e-10 (its
/// Newton tolerance); it balances the step with the *average* of the end forces, which is not
/// exactly torque-free along a rotating step, so the angular momentum is kept to second order in
/// h: below 1e-4 at 2 ms, and halving the step divides the drift by more than 3.
#[test]
fn torque_free_box_keeps_energy_and_momentum_and_flips_about_its_intermediate_axis() {
    let coarse = torque_free_box(2e-3);
    let fine = torque_free_box(1e-3);
    for (h, (energy, momentum, rigidity, lowest)) in [(2e-3, coarse), (1e-3, fine)] {
        eprintln!(
            "torque-free box, h = {h}: energy drift {energy:.1e}, momentum drift {momentum:.1e}, \
             rigidity {rigidity:.1e}, lowest ω_y {lowest:.3} Ω"
        );
        assert!(energy < 1e-10, "energy drift {energy:e}");
        assert!(momentum < 1e-4, "angular momentum drift {momentum:e}");
        assert!(rigidity < 1e-6, "rigidity error {rigidity:e}");
        assert!(lowest < -0.9, "no flip: ω_y stays above {lowest:.3} Ω");
    }
    assert!(fine.1 < coarse.1 / 3.0, "momentum drift {:e} at h/2 against {:e} at h", fine.1, coarse.1);
}

/// A sphere welded 10 mm below the tip corner of a cantilever plate (40 × 20 × 1 mm PET-like)
/// under gravity: after 30 ms the tip has turned (the node frame is off its start by > 1e-3 rad)
/// and the body axes turned with it, `U = F F₀ᵀ` to 1e-6 (the weld penalty's error), while the
/// body point stayed on the node (it is the node's unknown).
#[test]
fn a_welded_body_turns_with_the_node_frame() {
    use ancf_element::{PlateSection, PlateSettings};
    let section = PlateSection::new(7.09e9, 0.187, 1e-3, 1384.0).unwrap();
    let pm = origami_patterns::plate([0.04, 0.02], [2, 1], 90.0).unwrap().mesh().unwrap();
    let tip = pm.set("corner-x1y0").unwrap()[0];
    let clamped = pm.set("edge-x0").unwrap().to_vec();
    let mut model = Model::from_sheet(pm.mesh, section, PlateSettings::default()).unwrap();
    for n in clamped {
        model.support(n, ancf_assembly::SupportKind::Clamped).unwrap();
    }
    model.set_gravity(Vec3::new(0.0, 0.0, -G)).unwrap();
    let node = model.nodes()[tip].reference;
    let shape = Shape::Sphere { radius: 0.005 };
    let def = BodyDefinition {
        properties: MassProperties::of_shape(&shape, 0.005).unwrap(),
        center: node - Vec3::new(0.0, 0.0, 0.01),
        shape: Some(shape),
        attachment: Attachment::Weld(tip),
        penalty_frequency: 2.0 * PI * 30_000.0,
    };
    let body = add_body(&mut model, &def).unwrap();
    let gradients = model.gradient_slots(tip).unwrap();
    let system = System::new(model).unwrap();
    let frame = |full: &[Vec3]| {
        let [rx, ry] = gradients.map(|s| s.value(full));
        let d1 = rx.normalize();
        let d3 = rx.cross(&ry).normalize();
        nalgebra::Matrix3::from_columns(&[d1, d3.cross(&d1), d3])
    };
    let mut ws = system.workspace();
    let q0 = system.reference_free();
    let v0 = vec![0.0; q0.len()];
    system.expand(&mut ws, &q0, &v0, 0.0);
    let f0 = frame(system.full_state(&ws));
    let mut sys = Assembled::new(system);
    let mut integrator =
        GeneralizedAlpha::new(&sys, 0.8, GeneralizedAlphaForm::ArnoldBruls, NewtonOptions::default()).unwrap();
    integrator.initialize(&mut sys, 0.0, &q0, &v0).unwrap();
    let mut last = q0.clone();
    simulate(
        &mut integrator,
        &mut sys,
        &DriverOptions::new(0.03, 5e-4),
        |r| {
            last.copy_from_slice(r.q);
            ControlFlow::Continue(())
        },
        |_| {},
    )
    .unwrap();
    sys.system.expand(&mut ws, &last, &v0, 0.03);
    let full = sys.system.full_state(&ws).to_vec();
    let target = frame(&full) * f0.transpose();
    let e = body.slots(&full);
    let axes = nalgebra::Matrix3::from_columns(&[e[1], e[2], e[3]]);
    let turned = (target - nalgebra::Matrix3::identity()).abs().max();
    let mismatch = (axes - target).abs().max();
    eprintln!("welded body: node frame turned by {turned:.2e}, axes off it by {mismatch:.1e}");
    assert!(turned > 1e-3, "the tip turned by {turned:e} only");
    assert!(mismatch < 1e-6, "body axes off the node frame by {mismatch:e}");
    assert!(RigidBody::rigidity_error(&e) < 1e-6);
    assert_eq!(e[0], full[sys.system.model().nodes()[tip].position]);
}

/// Modified Newton corotates its held factorization with the body (the assembly's corotation map
/// takes a body's `u₁`, `u₂` as its frame, `solver::corotation`): the stiff rigidity penalty
/// turns with the body, so on the 120° pendulum a held factorization stays good. The same
/// history to the Newton tolerance, with far fewer factorizations.
#[test]
fn modified_newton_corotates_its_factorization_with_the_body() {
    let mut runs = vec![];
    for corotate in [false, true] {
        let (system, _, exact) = pendulum(120f64.to_radians(), 0.3);
        let mut sys = Assembled::new(system);
        let q0 = sys.system.reference_free();
        let v0 = vec![0.0; q0.len()];
        let tol = 1e-8;
        let options = NewtonOptions {
            strategy: NewtonStrategy::MODIFIED,
            corotate,
            increment_tolerance: tol,
            residual_tolerance: tol,
            ..NewtonOptions::default()
        };
        let mut integrator = GeneralizedAlpha::new(&sys, 0.9, GeneralizedAlphaForm::ArnoldBruls, options).unwrap();
        integrator.initialize(&mut sys, 0.0, &q0, &v0).unwrap();
        let h = exact / 500.0;
        for _ in 0..500 {
            integrator.step(&mut sys, h).unwrap();
        }
        let factorizations = integrator.counters().factorizations;
        println!(
            "corotate {corotate}: {factorizations} factorizations, {} iterations",
            integrator.counters().newton_iterations
        );
        runs.push((integrator.position().to_vec(), factorizations));
    }
    let ((plain, plain_f), (corotated, corotated_f)) = (&runs[0], &runs[1]);
    // One period in 500 steps, each converged to 1e-8 of the 0.3 m scale: the states agree to
    // the accumulated tolerance, far below the body size.
    for (a, b) in plain.iter().zip(corotated) {
        assert!((a - b).abs() < 1e-5, "{a} vs {b}");
    }
    assert!(corotated_f * 5 < *plain_f, "{corotated_f} vs {plain_f}");
}
