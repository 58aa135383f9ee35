//! Static Newton with load stepping and line search.

mod common;

use std::ops::ControlFlow;

use common::{Chain, Forcing};
use solver::statics::{LineSearch, StaticOptions, StaticSolver};
use solver::{NewtonFailure, SolverError};

/// Three cubic springs in series, tip load P: every spring carries P, so each elongation δ
/// solves k δ + k3 δ³ = P and q_i = (i+1) δ. With k = 1, k3 = 1, δ = 2: P = 10.
fn cubic_chain() -> Chain {
    let mut c = Chain::new(&[1.0; 3], &[1.0; 3]);
    c.k3 = vec![1.0; 3];
    c.forcing = Forcing::Ramp { dof: 2, amp: 10.0 };
    c
}

#[test]
fn cubic_springs_known_equilibrium_with_load_stepping() {
    let mut sys = cubic_chain();
    let mut solver = StaticSolver::new(&sys, StaticOptions { load_steps: 4, ..Default::default() }).unwrap();
    let mut q = vec![0.0; 3];
    let mut levels = vec![];
    let stats = solver
        .solve(&mut sys, &mut q, |r| {
            levels.push((r.load_factor, r.iterations, r.residual));
            assert!(r.residuals.len() == r.iterations + 1);
            ControlFlow::Continue(())
        })
        .unwrap();
    println!("{levels:?}\n{stats:?}");
    for (i, qi) in q.iter().enumerate() {
        assert!((qi - 2.0 * (i + 1) as f64).abs() < 1e-10, "{q:?}");
    }
    let lf: Vec<f64> = levels.iter().map(|l| l.0).collect();
    assert_eq!(lf, vec![0.25, 0.5, 0.75, 1.0]);
    assert_eq!(stats.load_factor, 1.0);
    assert!(stats.residual <= 1e-9);
    assert_eq!(stats.rejected_levels, 0);
    // intermediate levels are equilibria too: δ³ + δ = 10 λ
    assert!(levels.iter().all(|l| l.2 <= 1e-9));
}

/// atan spring: Q = λ P − ka atan(q); equilibrium q* = tan(λ P / ka). Newton from q₀ = 10
/// overshoots to the far side and diverges; the line search cures it.
fn atan_spring() -> Chain {
    let mut c = Chain::new(&[1.0], &[0.0]);
    c.ka = vec![1.0];
    c.forcing = Forcing::Ramp { dof: 0, amp: 1.2 };
    c
}

#[test]
fn line_search_rescues_newton_from_far_start() {
    let exact = 1.2f64.tan();
    let one_step = StaticOptions { load_steps: 1, max_halvings: 0, ..Default::default() };
    // pure Newton: diverges (non-finite or iteration limit)
    let mut sys = atan_spring();
    let no_ls = StaticOptions { line_search: LineSearch { max_backtracks: 0, ..Default::default() }, ..one_step };
    let mut solver = StaticSolver::new(&sys, no_ls).unwrap();
    let mut q = vec![10.0];
    let err = solver.solve(&mut sys, &mut q, |_| ControlFlow::Continue(())).unwrap_err();
    println!("{err}");
    assert!(matches!(err, SolverError::StaticFailed { .. }));
    assert_eq!(q, vec![10.0], "state restored to the last converged one");
    // with line search: converges
    let mut solver = StaticSolver::new(&sys, one_step).unwrap();
    let mut q = vec![10.0];
    let stats = solver.solve(&mut sys, &mut q, |_| ControlFlow::Continue(())).unwrap();
    println!("{stats:?}");
    assert!(stats.backtracks > 0);
    assert!((q[0] - exact).abs() < 1e-10, "{} vs {exact}", q[0]);
}

#[test]
fn failing_load_step_is_substepped() {
    // Pure Newton limited to 4 iterations cannot take the full load on the cubic chain in one
    // step; halving the load increment can.
    let mut sys = cubic_chain();
    let opts = StaticOptions {
        load_steps: 1,
        max_iterations: 4,
        line_search: LineSearch { max_backtracks: 0, ..Default::default() },
        ..Default::default()
    };
    let mut solver = StaticSolver::new(&sys, opts).unwrap();
    let mut q = vec![0.0; 3];
    let mut nominal = vec![];
    let stats = solver
        .solve(&mut sys, &mut q, |r| {
            nominal.push((r.load_factor, r.nominal));
            ControlFlow::Continue(())
        })
        .unwrap();
    println!("{nominal:?} {stats:?}");
    assert!(stats.rejected_levels > 0);
    assert_eq!(nominal.last(), Some(&(1.0, true)));
    assert!(nominal.iter().filter(|l| !l.1).count() > 0);
    for (i, qi) in q.iter().enumerate() {
        assert!((qi - 2.0 * (i + 1) as f64).abs() < 1e-10, "{q:?}");
    }
    // with sub-stepping disabled the failure is reported with the load factor and worst DOF
    let mut solver = StaticSolver::new(&sys, StaticOptions { max_halvings: 0, ..opts }).unwrap();
    let mut q = vec![0.0; 3];
    match solver.solve(&mut sys, &mut q, |_| ControlFlow::Continue(())).unwrap_err() {
        SolverError::StaticFailed { load_factor, last_converged, reason, worst_dof_description, .. } => {
            assert_eq!(load_factor, 1.0);
            assert_eq!(last_converged, 0.0);
            assert_eq!(reason, NewtonFailure::MaxIterations);
            assert!(worst_dof_description.starts_with("mass "));
        }
        e => panic!("{e:?}"),
    }
}

#[test]
fn zero_residual_at_reference_returns_immediately() {
    let mut sys = Chain::new(&[1.0; 3], &[1.0; 3]);
    sys.k3 = vec![1.0; 3];
    let mut solver = StaticSolver::new(&sys, StaticOptions::default()).unwrap();
    let mut q = vec![0.0; 3];
    let stats = solver.solve(&mut sys, &mut q, |r| {
        assert_eq!(r.iterations, 0);
        ControlFlow::Continue(())
    });
    let stats = stats.unwrap();
    assert_eq!(stats.newton_iterations, 0);
    assert_eq!(stats.factorizations, 0);
    assert_eq!(q, vec![0.0; 3]);
}

#[test]
fn observer_can_stop_static_solve_and_bad_input_is_an_error() {
    let mut sys = cubic_chain();
    let mut solver = StaticSolver::new(&sys, StaticOptions::default()).unwrap();
    let mut q = vec![0.0; 3];
    let stats = solver
        .solve(&mut sys, &mut q, |r| {
            if r.load_factor >= 0.3 - 1e-12 {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        })
        .unwrap();
    assert!(stats.stopped_early);
    assert!((stats.load_factor - 0.3).abs() < 1e-12);
    // δ³ + δ = 3 at λ = 0.3
    let d = q[0];
    assert!((d * d * d + d - 3.0).abs() < 1e-9);
    let mut q = vec![0.0; 2];
    assert!(solver.solve(&mut sys, &mut q, |_| ControlFlow::Continue(())).is_err());
    let mut q = vec![f64::NAN; 3];
    assert!(solver.solve(&mut sys, &mut q, |_| ControlFlow::Continue(())).is_err());
    assert!(StaticSolver::new(&sys, StaticOptions { load_steps: 0, ..Default::default() }).is_err());
}
