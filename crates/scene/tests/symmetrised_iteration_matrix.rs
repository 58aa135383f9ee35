//! Issue 11, deliverable 1: the crease damper's rate stiffness is the one non-symmetric term of
//! the dynamic iteration matrix, and the default Cholesky factorizes `½(S + Sᵀ)`. That changes
//! Newton's rate, not the solution (the residual is exact). On the damped simple fold (crease
//! dampers on, the fold swinging) both factorizations — Cholesky of the symmetric part and LU of
//! the full `S` — must give the same history to the Newton tolerance, and the symmetric part may
//! cost at most a few more iterations.

use ancf_assembly::Assembled;
use origami_scene::{build, parse};
use solver::integrator::{simulate, DriverOptions, GeneralizedAlpha, GeneralizedAlphaForm, Integrator, NewtonOptions};
use solver::iteration_solver::FactorizationMethod;
use std::ops::ControlFlow;

/// The main job's scene at 2 × 2 elements per facet, heavier crease damping (100× the paper's,
/// so the rate term is not negligible), 20 ms.
const SCENE: &str = r#"
[sheet]
youngs_modulus = "7.09 GPa"
poisson_ratio = 0.187
thickness = "0.127 mm"
density = "1384 kg/m^3"
[pattern]
kind = "simple-fold"
facet_length = "40 mm"
facet_width = "20 mm"
fold_angle = "60 deg"
elements_per_facet = [2, 2]
[creases]
stiffness_per_length = "0.188 N/rad"
distribution = "even"
damping_per_node = "2e-3 N*mm*s/rad"
[[supports]]
nodes = "top-edge"
kind = "clamped"
[[masses]]
nodes = "bottom-edge"
mass = "5.43 g"
[effects]
gravity = true
masses = true
crease_springs = true
crease_damping = true
[integrator]
kind = "generalized-alpha"
rho_inf = 0.8
time_step = "0.1 ms"
duration = "20 ms"
"#;

/// Positions after every step, the Newton iterations, and the largest relative skew of `S`.
fn run(method: FactorizationMethod) -> (Vec<Vec<f64>>, usize, f64) {
    let built = build(&parse(SCENE).unwrap()).unwrap();
    let h = built.settings.integrator.time_step;
    let duration = built.settings.integrator.duration;
    let mut sys = Assembled::new(built.system);
    let q0 = sys.system.reference_free();
    let v0 = vec![0.0; q0.len()];
    let newton = NewtonOptions { method, ..NewtonOptions::default() };
    let mut integrator = GeneralizedAlpha::new(&sys, 0.8, GeneralizedAlphaForm::ArnoldBruls, newton).unwrap();
    integrator.initialize(&mut sys, 0.0, &q0, &v0).unwrap();
    let mut history = Vec::new();
    let stats = simulate(
        &mut integrator,
        &mut sys,
        &DriverOptions::new(duration, h),
        |r| {
            history.push(r.q.to_vec());
            ControlFlow::Continue(())
        },
        |_| {},
    )
    .unwrap();
    let skew = integrator.linear_solver().max_relative_skew();
    (history, stats.newton_iterations, skew)
}

#[test]
fn symmetric_part_and_full_matrix_give_the_same_history() {
    let (sym, its_sym, skew) = run(FactorizationMethod::Cholesky);
    let (full, its_full, _) = run(FactorizationMethod::Lu);
    // The positions move by centimetres; Newton stops at 1e-10 of the sheet size per step.
    let worst =
        sym.iter().zip(&full).flat_map(|(a, b)| a.iter().zip(b).map(|(x, y)| (x - y).abs())).fold(0.0, f64::max);
    println!("Cholesky of ½(S+Sᵀ): {its_sym} iterations; LU of S: {its_full}; last relative skew {skew:.2e}; max position difference {worst:.2e} m");
    // Not vacuous: the skew part is far above the rounding of a symmetric assembly (~ε), though
    // small next to the membrane and mass entries that set max |S_ij| (1.3e-12 measured).
    assert!(skew > 100.0 * f64::EPSILON, "the damper's rate term makes S non-symmetric here (skew {skew:e})");
    assert!(worst < 1e-9, "histories differ by {worst:e} m");
    assert!(its_sym <= its_full + its_full / 4, "{its_sym} vs {its_full} iterations");
}
