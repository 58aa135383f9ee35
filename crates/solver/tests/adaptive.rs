//! The adaptive step controller on small systems: rejection and retry, the accuracy met against a
//! fine constant-step reference, and modified Newton's factorization kept across the steps the
//! band holds (the filter on the damped root: the unit tests in `src/integrator/adaptive.rs`).

mod common;

use common::Chain;
use solver::integrator::{
    simulate, AdaptiveStep, DriverOptions, ErrorModel, GeneralizedAlpha, GeneralizedAlphaForm, Integrator,
    NewtonOptions, NewtonStrategy, RunStats,
};
use std::ops::ControlFlow;

/// A slow oscillator (DOF 0: m = 1, k = 1, ω ≈ 1) carrying a stiff one (DOF 1: m = 1e-2 on a
/// spring 1e4 to DOF 0, ω ≈ 1e3), started at q₀ = 1 with the stiff spring stretched by `stiff`
/// (0 here: with the stiff mode excited at the start, see docs/solver.md, the controller
/// resolves it).
fn slow_and_stiff(stiff: f64) -> (Chain, [f64; 2]) {
    (Chain::new(&[1.0, 1e-2], &[1.0, 1e4]), [1.0, 1.0 + stiff])
}

const RHO: f64 = 0.8;
const T_END: f64 = 10.0;

fn integrator(sys: &Chain) -> GeneralizedAlpha {
    let newton = NewtonOptions { strategy: NewtonStrategy::MODIFIED, ..Default::default() };
    GeneralizedAlpha::new(sys, RHO, GeneralizedAlphaForm::ArnoldBruls, newton).unwrap()
}

/// Runs the slow/stiff system from `h0` (adaptive with `accuracy`, or constant `h0` when
/// `None`); returns the history (t, q₀) and the run's statistics.
fn run(stiff: f64, h0: f64, accuracy: Option<f64>) -> (Vec<(f64, f64)>, RunStats) {
    let (mut sys, q0) = slow_and_stiff(stiff);
    let mut int = integrator(&sys);
    int.initialize(&mut sys, 0.0, &q0, &[0.0, 0.0]).unwrap();
    let model = ErrorModel::generalized_alpha(RHO).unwrap();
    let options = DriverOptions {
        adaptive: accuracy.map(|a| AdaptiveStep::new(a, model, 1e-6, 1.0)),
        ..DriverOptions::new(T_END, h0)
    };
    let mut history = vec![(0.0, q0[0])];
    let stats = simulate(
        &mut int,
        &mut sys,
        &options,
        |r| {
            history.push((r.t, r.q[0]));
            ControlFlow::Continue(())
        },
        |_| {},
    )
    .unwrap();
    (history, stats)
}

/// Max |q₀(t) − q₀,ref(t)| over the run's output times, `reference` interpolated linearly.
fn max_error(history: &[(f64, f64)], reference: &[(f64, f64)]) -> f64 {
    history
        .iter()
        .map(|&(t, y)| {
            let k = reference.partition_point(|p| p.0 < t).clamp(1, reference.len() - 1);
            let ((t0, y0), (t1, y1)) = (reference[k - 1], reference[k]);
            (y - (y0 + (y1 - y0) * (t - t0) / (t1 - t0))).abs()
        })
        .fold(0.0, f64::max)
}

#[test]
fn accuracy_is_met_and_tightening_it_costs_steps() {
    let (reference, _) = run(0.0, 1e-3, None);
    let mut last = (f64::INFINITY, 0usize);
    for accuracy in [0.03, 0.01, 0.003] {
        let (h, stats) = run(0.0, 0.01, Some(accuracy));
        let e = max_error(&h, &reference);
        println!("accuracy {accuracy}: {} steps, max error {:.2e} of the range", stats.accepted_steps, e / 2.0);
        assert!(e <= accuracy * 2.0, "accuracy {accuracy}: max error {e}");
        assert!(e < last.0 && stats.accepted_steps > last.1, "accuracy {accuracy}: {e}, {stats:?}");
        last = (e, stats.accepted_steps);
    }
}

#[test]
fn a_step_too_large_is_rejected_and_retried() {
    // Started at h = 0.2, the first steps (the filter filling) are taken at it; the step then
    // grows, steps that grew too long are rejected and retried shorter, and the run still meets
    // its accuracy.
    let (reference, _) = run(0.0, 1e-3, None);
    let (h, stats) = run(0.0, 0.2, Some(0.01));
    assert!(stats.rejected_steps > 0, "{stats:?}");
    assert!(stats.max_step > 0.2 && stats.min_step < 0.2, "{stats:?}");
    let e = max_error(&h, &reference);
    assert!(e <= 0.01 * 2.0, "max error {e}");
}

#[test]
fn the_band_keeps_modified_newtons_factorization() {
    // Inside the band h stays bitwise the same, so modified Newton refreshes only on its own
    // rules, not at every step: far fewer factorizations than steps.
    let (_, stats) = run(0.0, 0.01, Some(0.01));
    println!("{} steps, {} factorizations", stats.accepted_steps, stats.factorizations);
    assert!(stats.factorizations * 3 < stats.accepted_steps, "{stats:?}");
}
