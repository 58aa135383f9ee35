//! Integrator tests on hand-written sparse systems.

mod common;

use std::ops::ControlFlow;

use common::{loglog_slope, Chain, Forcing, Pendulum, SpringPendulum};
use solver::integrator::{
    simulate, DriverOptions, GeneralizedAlpha, GeneralizedAlphaForm, Integrator, Newmark, NewtonOptions,
    NewtonStrategy, RunStats,
};
use solver::iteration_solver::IterationSolver;
use solver::{NewtonFailure, Request, SecondOrderSystem, SolverError};

const FORMS: [GeneralizedAlphaForm; 2] = [GeneralizedAlphaForm::ArnoldBruls, GeneralizedAlphaForm::ChungHulbert];

fn run_to<I: Integrator>(int: &mut I, sys: &mut dyn SecondOrderSystem, t_end: f64, h: f64) -> RunStats {
    simulate(int, sys, &DriverOptions::new(t_end, h), |_| ControlFlow::Continue(()), |_| {}).unwrap()
}

/// Undamped linear chain with diagonal M and its exact modal solution.
struct Modal {
    omega: Vec<f64>,
    /// Mode shapes in q-space (columns), φ = M^{-1/2} u.
    phi: Vec<Vec<f64>>,
    /// Modal initial displacement and velocity coefficients.
    c: Vec<f64>,
    s: Vec<f64>,
}

impl Modal {
    fn new(chain: &Chain, q0: &[f64], v0: &[f64]) -> Self {
        let n = chain.n;
        let m: Vec<f64> = (0..n).map(|j| chain.mass[chain.pos(j, j)]).collect();
        let k = chain.dense(&chain.linear_stiffness());
        let a = faer::Mat::<f64>::from_fn(n, n, |i, j| k[i][j] / (m[i] * m[j]).sqrt());
        let evd = a.self_adjoint_eigen(faer::Side::Lower).unwrap();
        let u = evd.U();
        let lam = evd.S().column_vector();
        let omega: Vec<f64> = (0..n).map(|j| lam[j].sqrt()).collect();
        let phi: Vec<Vec<f64>> = (0..n).map(|j| (0..n).map(|i| u[(i, j)] / m[i].sqrt()).collect()).collect();
        // modal coordinates η_j = u_jᵀ M^{1/2} q
        let c = (0..n).map(|j| (0..n).map(|i| u[(i, j)] * m[i].sqrt() * q0[i]).sum()).collect();
        let s = (0..n).map(|j| (0..n).map(|i| u[(i, j)] * m[i].sqrt() * v0[i]).sum()).collect();
        Self { omega, phi, c, s }
    }

    fn q(&self, t: f64) -> Vec<f64> {
        let n = self.omega.len();
        let mut q = vec![0.0; n];
        for j in 0..n {
            let w = self.omega[j];
            let eta = self.c[j] * (w * t).cos() + self.s[j] / w * (w * t).sin();
            for i in 0..n {
                q[i] += self.phi[j][i] * eta;
            }
        }
        q
    }
}

fn chain4() -> Chain {
    Chain::new(&[1.0, 2.0, 1.5, 1.0], &[30.0, 20.0, 25.0, 10.0])
}

const Q0: [f64; 4] = [0.1, -0.05, 0.2, 0.1];
const V0: [f64; 4] = [0.0, 0.3, 0.0, -0.2];

#[test]
fn modal_solution_second_order_convergence() {
    let mut chain = chain4();
    let modal = Modal::new(&chain, &Q0, &V0);
    let t_end = 2.0;
    let exact = modal.q(t_end);
    let hs = [0.02, 0.01, 0.005, 0.0025, 0.00125];
    type Make = Box<dyn Fn(&Chain) -> Box<dyn Integrator>>;
    let mut makers: Vec<(String, Make)> = vec![(
        "newmark avg accel".into(),
        Box::new(|c: &Chain| Box::new(Newmark::average_acceleration(c, NewtonOptions::default()).unwrap()) as _),
    )];
    for rho in [0.5, 0.9] {
        for form in FORMS {
            makers.push((
                format!("gen-alpha {form:?} rho {rho}"),
                Box::new(move |c: &Chain| {
                    Box::new(GeneralizedAlpha::new(c, rho, form, NewtonOptions::default()).unwrap()) as _
                }),
            ));
        }
    }
    for (name, make) in &makers {
        let mut errs = vec![];
        for &h in &hs {
            let mut int = make(&chain);
            int.initialize(&mut chain, 0.0, &Q0, &V0).unwrap();
            let run = simulate(
                int.as_mut(),
                &mut chain,
                &DriverOptions::new(t_end, h),
                |_| ControlFlow::Continue(()),
                |_| {},
            )
            .unwrap();
            assert_eq!(run.accepted_steps, (t_end / h).round() as usize);
            assert_eq!(int.time(), t_end);
            let err = int.position().iter().zip(&exact).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            errs.push(err);
        }
        let slope = loglog_slope(&hs, &errs);
        println!("{name}: errors {errs:?} slope {slope:.3}");
        assert!((slope - 2.0).abs() < 0.15, "{name}: slope {slope}, errors {errs:?}");
    }
}

#[test]
fn trapezoidal_conserves_energy() {
    let mut chain = chain4().with_mass_coupling(0.2);
    let mut int = Newmark::average_acceleration(&chain, NewtonOptions::default()).unwrap();
    int.initialize(&mut chain, 0.0, &Q0, &V0).unwrap();
    let e0 = chain.energy(&Q0, &V0);
    let mut worst = 0.0f64;
    for _ in 0..1000 {
        int.step(&mut chain, 0.05).unwrap();
        let e = chain.energy(int.position(), int.velocity());
        worst = worst.max(((e - e0) / e0).abs());
    }
    println!("max relative energy drift {worst:.2e}");
    assert!(worst < 1e-9, "{worst}");
}

#[test]
fn consistent_initial_acceleration_and_physical_balance() {
    let mut chain = chain4().with_mass_coupling(0.3);
    chain.c = vec![0.5, 0.2, 0.1, 0.3];
    chain.k3 = vec![100.0, 0.0, 50.0, 0.0];
    chain.forcing = Forcing::Sine { dof: 3, amp: 2.0, omega: 3.0 };
    let mut int =
        GeneralizedAlpha::new(&chain, 0.8, GeneralizedAlphaForm::ArnoldBruls, NewtonOptions::default()).unwrap();
    let st = int.initialize(&mut chain, 0.3, &Q0, &V0).unwrap();
    assert_eq!(st.factorizations, 1);
    let check = |chain: &mut Chain, t: f64, q: &[f64], v: &[f64], a: &[f64], tol: f64| {
        let mut ev = solver::Evaluation::new(4, chain.nnz());
        chain.evaluate(q, v, t, Request { tangent: false }, &mut ev).unwrap();
        let m = chain.dense(&chain.mass);
        for i in 0..4 {
            let ma: f64 = (0..4).map(|j| m[i][j] * a[j]).sum();
            assert!((ma - ev.force[i]).abs() < tol * (1.0 + ev.force[i].abs()), "dof {i}: {ma} vs {}", ev.force[i]);
        }
    };
    let (q, v, a) = (int.position().to_vec(), int.velocity().to_vec(), int.acceleration().to_vec());
    check(&mut chain, 0.3, &q, &v, &a, 1e-12);
    run_to(&mut int, &mut chain, 1.0, 0.01);
    let (q, v, a) = (int.position().to_vec(), int.velocity().to_vec(), int.acceleration().to_vec());
    // Arnold–Brüls: q̈ satisfies the equation of motion at the physical state (to Newton tolerance).
    check(&mut chain, 1.0, &q, &v, &a, 1e-6);
}

/// Amplification matrix of one step on x'' + Ω² x = 0 with h = 1 (state d, v, a), by running the
/// integrator from the unit states.
fn spectral_radius(omega: f64, mut make: impl FnMut(&Chain) -> Box<dyn AmpIntegrator>) -> f64 {
    let mut sys = Chain::new(&[1.0], &[omega * omega]);
    let mut amp = faer::Mat::<f64>::zeros(3, 3);
    for j in 0..3 {
        let mut e = [0.0; 3];
        e[j] = 1.0;
        let mut int = make(&sys);
        int.set(e[0], e[1], e[2], omega);
        int.as_integrator().step(&mut sys, 1.0).unwrap();
        let out = int.get();
        for i in 0..3 {
            amp[(i, j)] = out[i];
        }
    }
    amp.eigenvalues().unwrap().iter().map(|z| (z.re * z.re + z.im * z.im).sqrt()).fold(0.0, f64::max)
}

trait AmpIntegrator {
    fn set(&mut self, d: f64, v: f64, a: f64, omega: f64);
    fn get(&self) -> [f64; 3];
    fn as_integrator(&mut self) -> &mut dyn Integrator;
}

impl AmpIntegrator for GeneralizedAlpha {
    fn set(&mut self, d: f64, v: f64, a: f64, omega: f64) {
        // Physical acceleration consistent with the equation of motion; `a` is the algorithmic one.
        self.set_state(0.0, &[d], &[v], &[-omega * omega * d], Some(&[a])).unwrap();
    }
    fn get(&self) -> [f64; 3] {
        [self.position()[0], self.velocity()[0], self.algorithmic_acceleration()[0]]
    }
    fn as_integrator(&mut self) -> &mut dyn Integrator {
        self
    }
}

impl AmpIntegrator for Newmark {
    fn set(&mut self, d: f64, v: f64, a: f64, _omega: f64) {
        self.set_state(0.0, &[d], &[v], &[a]).unwrap();
    }
    fn get(&self) -> [f64; 3] {
        [self.position()[0], self.velocity()[0], self.acceleration()[0]]
    }
    fn as_integrator(&mut self) -> &mut dyn Integrator {
        self
    }
}

#[test]
fn spectral_radius_matches_design_note_t21() {
    let opts = NewtonOptions::default();
    for form in FORMS {
        // design note §7.3 / T21
        for (rho, omegas, expected) in [
            (0.8, vec![0.1, 1.0, 10.0, 100.0, 1e4], vec![1.0, 0.99947, 0.92979, 0.83464, 0.80167]),
            (0.5, vec![1.0, 10.0, 100.0, 1e4], vec![0.98931, 0.68253, 0.53717, 0.50168]),
            (0.0, vec![1.0, 10.0, 100.0, 1e4], vec![0.90656, 0.24254, 0.04783, 0.00216]),
            (1.0, vec![1e4], vec![1.0]),
        ] {
            for (om, ex) in omegas.iter().zip(&expected) {
                let r = spectral_radius(*om, |s| Box::new(GeneralizedAlpha::new(s, rho, form, opts).unwrap()));
                println!("{form:?} rho_inf {rho} Omega {om}: {r:.6} (note {ex})");
                assert!((r - ex).abs() < 1e-5, "{form:?} rho {rho} Omega {om}: {r} vs {ex}");
            }
        }
    }
    let r = spectral_radius(1e4, |s| Box::new(Newmark::average_acceleration(s, opts).unwrap()));
    assert!((r - 1.0).abs() < 1e-9, "trapezoidal {r}");
    let r = spectral_radius(1e4, |s| Box::new(Newmark::new(s, 0.3025, 0.6, opts).unwrap()));
    assert!((r - 0.81818).abs() < 1e-5, "newmark 0.6 {r}");
}

#[test]
fn rho_zero_annihilates_stiff_mode() {
    // Two unit masses joined by a very stiff spring: stiff mode Ω = ω h ≈ 1.4e4, soft mode Ω ≈ 7e-3.
    let soft = 1.0;
    let stiff = 1e12;
    let h = 1e-2;
    let q0 = [1e-3, 1.0e-3 + 1e-6];
    let run = |rho: f64, steps: usize| {
        let mut sys = Chain::new(&[1.0, 1.0], &[soft, stiff]);
        let mut int =
            GeneralizedAlpha::new(&sys, rho, GeneralizedAlphaForm::ArnoldBruls, NewtonOptions::default()).unwrap();
        int.initialize(&mut sys, 0.0, &q0, &[0.0, 0.0]).unwrap();
        for _ in 0..steps {
            int.step(&mut sys, h).unwrap();
        }
        let q = int.position();
        let v = int.velocity();
        let w_s = (2.0 * stiff).sqrt();
        let stiff_amp = ((q[1] - q[0]).powi(2) + ((v[1] - v[0]) / w_s).powi(2)).sqrt();
        (stiff_amp / 1e-6, 0.5 * (q[0] + q[1]))
    };
    let (r0, mean0) = run(0.0, 3);
    let (r1, mean1) = run(1.0, 3);
    println!("stiff-mode amplitude ratio after 3 steps: rho_inf=0 {r0:.2e}, rho_inf=1 {r1:.3}");
    assert!(r0 < 1e-3, "{r0}");
    assert!(r1 > 0.3 && r1 < 3.0, "{r1}");
    // the soft mode is untouched (Ω ≈ 0.007)
    assert!((mean0 - mean1).abs() < 1e-6 * mean1.abs(), "{mean0} {mean1}");
}

fn forced_sdof_errors(form: GeneralizedAlphaForm) -> Vec<f64> {
    let w = 2.0 * std::f64::consts::PI;
    let amp = 1.0 / (w * w - 9.0);
    let exact = amp * 3f64.sin() + w.cos() - 3.0 * amp / w * w.sin();
    [100.0, 200.0, 400.0, 800.0]
        .iter()
        .map(|n| {
            let mut sys = Chain::new(&[1.0], &[w * w]);
            sys.forcing = Forcing::Sine { dof: 0, amp: 1.0, omega: 3.0 };
            let mut int = GeneralizedAlpha::new(&sys, 0.8, form, NewtonOptions::default()).unwrap();
            int.initialize(&mut sys, 0.0, &[1.0], &[0.0]).unwrap();
            run_to(&mut int, &mut sys, 1.0, 1.0 / n);
            (int.position()[0] - exact).abs()
        })
        .collect()
}

#[test]
fn forced_sdof_t21() {
    // Chung–Hulbert form (state and time interpolated at n+1−α_f) is the form of the design note's
    // script: the error table must match. The note's values have 4 digits, so 0.2 % is used — the
    // Arnold–Brüls form lies 1.5–1.7 % off and would pass a 2 % test too.
    let errs = forced_sdof_errors(GeneralizedAlphaForm::ChungHulbert);
    let note = [3.146e-5, 8.446e-6, 2.156e-6, 5.428e-7];
    println!("Chung–Hulbert errors {errs:?}");
    for (e, n) in errs.iter().zip(&note) {
        assert!((e / n - 1.0).abs() < 0.002, "{e} vs {n}");
    }
    // Arnold–Brüls: different error constant, same order.
    let errs = forced_sdof_errors(GeneralizedAlphaForm::ArnoldBruls);
    let orders: Vec<f64> = errs.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
    println!("Arnold–Brüls errors {errs:?} orders {orders:.3?}");
    assert!(errs.iter().zip(&note).all(|(e, n)| (e / n - 1.0).abs() > 0.01), "forms should differ: {errs:?}");
    let slope = loglog_slope(&[1e-2, 5e-3, 2.5e-3, 1.25e-3], &errs);
    assert!((slope - 2.0).abs() < 0.15, "{slope}");
    assert!((orders[2] - 2.0).abs() < 0.05, "{orders:?}");
}

#[test]
fn damped_forced_nonlinear_chain_second_order() {
    let make = || {
        let mut c = chain4().with_mass_coupling(0.2);
        c.c = vec![0.4, 0.1, 0.2, 0.3];
        c.k3 = vec![200.0, 0.0, 100.0, 50.0];
        c.forcing = Forcing::Sine { dof: 2, amp: 3.0, omega: 4.0 };
        c
    };
    for form in FORMS {
        let solve = |h: f64| {
            let mut sys = make();
            let mut int = GeneralizedAlpha::new(&sys, 0.7, form, NewtonOptions::default()).unwrap();
            int.initialize(&mut sys, 0.0, &Q0, &V0).unwrap();
            run_to(&mut int, &mut sys, 1.0, h);
            int.position().to_vec()
        };
        let reference = solve(1.0 / 12800.0);
        let hs = [1.0 / 100.0, 1.0 / 200.0, 1.0 / 400.0, 1.0 / 800.0];
        let errs: Vec<f64> = hs
            .iter()
            .map(|&h| solve(h).iter().zip(&reference).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max))
            .collect();
        let slope = loglog_slope(&hs, &errs);
        println!("{form:?} damped nonlinear: errors {errs:?} slope {slope:.3}");
        assert!((slope - 2.0).abs() < 0.15, "{form:?} {slope}");
    }
}

#[test]
fn modified_newton_same_answer_fewer_factorizations() {
    let make = || {
        let mut c = Chain::new(&[1.0, 1.0, 1.0], &[10.0, 10.0, 10.0]).with_mass_coupling(0.1);
        c.k3 = vec![500.0, 300.0, 400.0];
        c.c = vec![0.05, 0.05, 0.05];
        c
    };
    let q0 = [0.3, -0.2, 0.4];
    let v0 = [0.0, 1.0, 0.0];
    let mut results = vec![];
    for strategy in [NewtonStrategy::Full, NewtonStrategy::MODIFIED] {
        let mut sys = make();
        let opts = NewtonOptions { strategy, ..Default::default() };
        let mut int = GeneralizedAlpha::new(&sys, 0.8, GeneralizedAlphaForm::ArnoldBruls, opts).unwrap();
        int.initialize(&mut sys, 0.0, &q0, &v0).unwrap();
        let run = run_to(&mut int, &mut sys, 2.0, 2e-3);
        println!(
            "{strategy:?}: factorizations {}, newton iterations {}, evaluations {} (tangent {})",
            run.factorizations, run.newton_iterations, run.evaluations, sys.tangent_evaluations
        );
        results.push((int.position().to_vec(), run));
    }
    let (qf, full) = &results[0];
    let (qm, modified) = &results[1];
    for (a, b) in qf.iter().zip(qm) {
        assert!((a - b).abs() < 1e-7, "{qf:?} vs {qm:?}");
    }
    assert!(
        modified.factorizations * 3 < full.factorizations,
        "{} vs {}",
        modified.factorizations,
        full.factorizations
    );
    assert_eq!(full.factorizations, full.newton_iterations);
}

/// Anderson mixing of modified Newton (`NewtonOptions::anderson_depth`) is a secant correction
/// of the held factorization: the converged states agree with the plain iteration's to the
/// Newton tolerance, and on a strongly nonlinear chain (cubic springs, large amplitude: the held
/// tangent goes stale within a few iterations) it needs fewer iterations.
#[test]
fn anderson_mixing_changes_the_iterations_not_the_answer() {
    let make = || {
        let mut c = Chain::new(&[1.0, 1.0, 1.0], &[10.0, 10.0, 10.0]).with_mass_coupling(0.1);
        c.k3 = vec![5000.0, 3000.0, 4000.0];
        c
    };
    let q0 = [0.3, -0.2, 0.4];
    let v0 = [0.0, 1.0, 0.0];
    let tol = 1e-9;
    let mut results = vec![];
    for anderson_depth in [0, 4] {
        let mut sys = make();
        let strategy = NewtonStrategy::Modified { contraction_limit: 0.9, refresh_after: 25 };
        let opts = NewtonOptions {
            strategy,
            anderson_depth,
            increment_tolerance: tol,
            residual_tolerance: tol,
            max_iterations: 50,
            ..Default::default()
        };
        let mut int = GeneralizedAlpha::new(&sys, 0.8, GeneralizedAlphaForm::ArnoldBruls, opts).unwrap();
        int.initialize(&mut sys, 0.0, &q0, &v0).unwrap();
        let run = run_to(&mut int, &mut sys, 1.0, 5e-3);
        println!("depth {anderson_depth}: iterations {}, factorizations {}", run.newton_iterations, run.factorizations);
        results.push((int.position().to_vec(), run));
    }
    let (plain, plain_run) = &results[0];
    let (mixed, mixed_run) = &results[1];
    // 200 steps, each converged to 1e-9 (scaled): the histories may separate by the accumulated
    // per-step tolerance, ~2e-7, far below the 0.3 amplitude.
    for (a, b) in plain.iter().zip(mixed) {
        assert!((a - b).abs() < 1e-6, "{plain:?} vs {mixed:?}");
    }
    assert!(
        mixed_run.newton_iterations < plain_run.newton_iterations,
        "{} vs {}",
        mixed_run.newton_iterations,
        plain_run.newton_iterations
    );
    let bad = NewtonOptions { anderson_depth: 9, strategy: NewtonStrategy::MODIFIED, ..Default::default() };
    assert!(GeneralizedAlpha::new(&make(), 0.8, GeneralizedAlphaForm::ArnoldBruls, bad).is_err());
}

fn stiff_duffing() -> Chain {
    let mut c = Chain::new(&[1.0], &[1.0]);
    c.k3 = vec![1e4];
    c
}

#[test]
fn divergent_step_is_rejected_and_retried() {
    let mut sys = stiff_duffing();
    let opts = NewtonOptions { max_iterations: 10, ..Default::default() };
    let mut int = GeneralizedAlpha::new(&sys, 0.8, GeneralizedAlphaForm::ArnoldBruls, opts).unwrap();
    int.initialize(&mut sys, 0.0, &[1.0], &[0.0]).unwrap();
    let mut rejected_seen = 0;
    let mut steps = 0;
    let run = simulate(
        &mut int,
        &mut sys,
        &DriverOptions::new(2.0, 1.0),
        |r| {
            rejected_seen += r.stats.rejected_attempts;
            steps += 1;
            assert!(r.q[0].is_finite() && r.q[0].abs() < 2.0);
            ControlFlow::Continue(())
        },
        |_| {},
    )
    .unwrap();
    println!("{run:?}");
    assert!(run.rejected_steps > 0);
    assert_eq!(rejected_seen, run.rejected_steps);
    assert_eq!(steps, run.accepted_steps);
    assert_eq!(int.time(), 2.0);
    assert!(run.min_step < 0.1 && run.max_step <= 1.0);
}

#[test]
fn non_finite_step_is_rejected_and_retried() {
    let mut sys = Chain::new(&[1.0], &[1.0]);
    sys.nan_above = Some(2.0);
    let mut int = Newmark::average_acceleration(&sys, NewtonOptions::default()).unwrap();
    int.initialize(&mut sys, 0.0, &[1.0], &[0.0]).unwrap();
    let run = run_to(&mut int, &mut sys, 10.0, 10.0);
    assert!(run.rejected_steps >= 2, "{run:?}");
    assert_eq!(int.time(), 10.0);
    assert!(int.position()[0].abs() <= 1.0 + 1e-9);
}

#[test]
fn without_retries_the_error_names_time_residual_and_dof() {
    let mut sys = stiff_duffing();
    let opts = NewtonOptions { max_iterations: 10, ..Default::default() };
    let mut int = GeneralizedAlpha::new(&sys, 0.8, GeneralizedAlphaForm::ArnoldBruls, opts).unwrap();
    int.initialize(&mut sys, 0.0, &[1.0], &[0.0]).unwrap();
    let options = DriverOptions { max_halvings: 0, ..DriverOptions::new(2.0, 1.0) };
    let err = simulate(&mut int, &mut sys, &options, |_| ControlFlow::Continue(()), |_| {}).unwrap_err();
    let msg = err.to_string();
    println!("{msg}");
    match err {
        SolverError::StepFailed {
            time,
            step_size,
            reason,
            residual,
            worst_dof,
            worst_dof_description,
            halvings,
            ..
        } => {
            assert_eq!(time, 0.0);
            assert_eq!(step_size, 1.0);
            assert_eq!(halvings, 0);
            assert!(matches!(reason, NewtonFailure::MaxIterations | NewtonFailure::Diverged));
            assert!(residual.is_finite() && residual > 0.0);
            assert_eq!(worst_dof, 0);
            assert_eq!(worst_dof_description, "mass 0 displacement");
        }
        e => panic!("unexpected {e:?}"),
    }
    assert!(msg.contains("t = 0") && msg.contains("mass 0 displacement") && msg.contains("residual"));
    // the state is still the initial one
    assert_eq!(int.time(), 0.0);
    assert_eq!(int.position(), &[1.0]);
}

#[test]
fn observer_can_stop_and_progress_is_reported() {
    let mut sys = Pendulum { omega2: 4.0 };
    let mut int =
        GeneralizedAlpha::new(&sys, 0.9, GeneralizedAlphaForm::ArnoldBruls, NewtonOptions::default()).unwrap();
    int.initialize(&mut sys, 0.0, &[2.0], &[0.0]).unwrap();
    let mut last_progress = None;
    let mut calls = 0;
    let run = simulate(
        &mut int,
        &mut sys,
        &DriverOptions::new(10.0, 0.01),
        |r| {
            calls += 1;
            assert!(r.stats.newton_iterations >= 1 && r.stats.residuals.as_slice().len() == r.stats.newton_iterations);
            if r.t >= 1.0 - 1e-12 {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        },
        |p| last_progress = Some(*p),
    )
    .unwrap();
    assert!(run.stopped_early);
    assert_eq!(calls, 100);
    assert_eq!(run.accepted_steps, 100);
    let p = last_progress.unwrap();
    assert!((p.fraction() - 0.1).abs() < 1e-9);
    assert!(run.wall >= run.timing.evaluate);
    assert!(run.evaluations >= run.newton_iterations);
    // Pendulum energy ½θ̇² − ω² cos θ stays bounded (ρ∞ = 0.9 dissipates a little).
    let e = 0.5 * int.velocity()[0].powi(2) - 4.0 * int.position()[0].cos();
    let e0 = -4.0 * 2f64.cos();
    assert!((e - e0).abs() < 1e-2 * e0.abs(), "{e} {e0}");
}

#[test]
fn bad_inputs_are_errors_not_panics() {
    let mut sys = chain4();
    let opts = NewtonOptions::default();
    assert!(GeneralizedAlpha::new(&sys, 1.2, GeneralizedAlphaForm::ArnoldBruls, opts).is_err());
    assert!(Newmark::new(&sys, 0.0, 0.5, opts).is_err());
    assert!(Newmark::new(&sys, 0.25, 0.5, NewtonOptions { increment_tolerance: -1.0, ..opts }).is_err());
    let mut int = Newmark::average_acceleration(&sys, opts).unwrap();
    assert!(matches!(int.step(&mut sys, 0.1), Err(SolverError::NotInitialized)));
    assert!(int.initialize(&mut sys, 0.0, &[0.0; 3], &[0.0; 4]).is_err());
    assert!(int.initialize(&mut sys, 0.0, &[f64::NAN, 0.0, 0.0, 0.0], &[0.0; 4]).is_err());
    int.initialize(&mut sys, 0.0, &Q0, &V0).unwrap();
    assert!(int.step(&mut sys, -1.0).is_err());
    assert!(int.step(&mut sys, f64::NAN).is_err());
    assert!(simulate(&mut int, &mut sys, &DriverOptions::new(1.0, 0.0), |_| ControlFlow::Continue(()), |_| {}).is_err());
    // a system whose mass has a non-positive diagonal
    let mut bad = chain4();
    let p = bad.pos(2, 2);
    bad.mass[p] = 0.0;
    assert!(matches!(Newmark::average_acceleration(&bad, opts), Err(SolverError::InvalidMass { dof: 2, .. })));
    // a malformed pattern
    let mut bad = chain4();
    bad.row_idx.swap(0, 1);
    assert!(matches!(Newmark::average_acceleration(&bad, opts), Err(SolverError::InvalidPattern(_))));
}

#[test]
fn adaptive_step_follows_error_estimate() {
    use solver::integrator::{AdaptiveStep, ErrorModel};
    // Large-amplitude pendulum: slow near the top, fast at the bottom.
    let theta0 = 3.0;
    let t_end = 5.0;
    let reference = {
        let mut sys = Pendulum { omega2: 4.0 };
        let mut int = Newmark::average_acceleration(&sys, NewtonOptions::default()).unwrap();
        int.initialize(&mut sys, 0.0, &[theta0], &[0.0]).unwrap();
        run_to(&mut int, &mut sys, t_end, 2e-5);
        int.position()[0]
    };
    let mut results = vec![];
    for accuracy in [1e-2, 1e-3] {
        let mut sys = Pendulum { omega2: 4.0 };
        let mut int =
            GeneralizedAlpha::new(&sys, 0.9, GeneralizedAlphaForm::ArnoldBruls, NewtonOptions::default()).unwrap();
        int.initialize(&mut sys, 0.0, &[theta0], &[0.0]).unwrap();
        let model = ErrorModel::generalized_alpha(0.9).unwrap();
        let options = DriverOptions {
            adaptive: Some(AdaptiveStep::new(accuracy, model, 1e-6, 0.5)),
            // The first three steps (the estimate's filter filling) are taken at this step.
            ..DriverOptions::new(t_end, 0.02)
        };
        let run = simulate(&mut int, &mut sys, &options, |_| ControlFlow::Continue(()), |_| {}).unwrap();
        let err = (int.position()[0] - reference).abs();
        println!(
            "accuracy {accuracy:e}: {} steps, {} rejected, h in [{:.2e}, {:.2e}], global error {err:.2e}",
            run.accepted_steps, run.rejected_steps, run.min_step, run.max_step
        );
        assert_eq!(int.time(), t_end);
        // The answer's range is 2θ₀. Near the separatrix (θ₀ = 3) the period is so sensitive to the
        // energy that errors grow faster than the per-step shares add up: measured 0.73 % and
        // 0.45 % of 2θ₀ at accuracy 1 % and 0.1 % — the bound holds at 1 % only (docs/solver.md).
        assert!(err <= 1e-2 * 2.0 * theta0, "{err} for accuracy {accuracy}");
        assert!(run.rejected_steps > 0, "steps grown too long at the bottom of the swing are rejected");
        assert!(run.max_step > 3.0 * run.min_step, "step size should vary");
        results.push((err, run.accepted_steps));
    }
    assert!(results[1].0 < results[0].0, "{results:?}");
    assert!(results[1].1 > results[0].1);
}

// ---------------------------------------------------------------------------------------------
// Energy-conserving Newmark (mean-value form with the discrete-gradient correction).

/// Stiff elastic pendulum released with the spring stretched and swinging: ω_spring h = 10.
fn stiff_spring_pendulum() -> (SpringPendulum, [f64; 2], [f64; 2]) {
    (SpringPendulum { k: 1e4, length: 1.0, g: 9.81 }, [1.02, -0.1], [0.0, 1.0])
}

/// Largest |E − E₀| / E-scale over `steps` steps of `h`, or `None` if a step failed.
fn spring_pendulum_drift(int: &mut dyn Integrator, steps: usize, h: f64) -> Option<f64> {
    let (mut sys, q0, v0) = stiff_spring_pendulum();
    int.initialize(&mut sys, 0.0, &q0, &v0).unwrap();
    let e0 = sys.energy(&q0, &v0);
    // Scale: the spring energy plus the kinetic energy at the start (gravity's zero is arbitrary).
    let scale = 0.5 * sys.k * 0.02f64.powi(2) + 0.5;
    let mut worst = 0.0f64;
    for _ in 0..steps {
        if let Err(e) = int.step(&mut sys, h) {
            println!("step failed: {e}");
            return None;
        }
        worst = worst.max((sys.energy(int.position(), int.velocity()) - e0).abs() / scale);
    }
    Some(worst)
}

#[test]
fn energy_conserving_newmark_holds_the_energy_where_the_trapezoidal_rule_does_not() {
    let h = 0.1;
    let opts = NewtonOptions { max_iterations: 50, ..NewtonOptions::default() };
    let sys = stiff_spring_pendulum().0;
    let mut trapezoidal = Newmark::average_acceleration(&sys, opts).unwrap();
    let plain = spring_pendulum_drift(&mut trapezoidal, 300, h);
    let mut conserving = Newmark::energy_conserving(&sys, opts).unwrap();
    let exact = spring_pendulum_drift(&mut conserving, 300, h).expect("the conserving scheme must not fail");
    println!("ω h = {:.1}: trapezoidal drift {plain:?}, conserving drift {exact:.2e}", (sys.k).sqrt() * h);
    // The conserving balance holds to the Newton tolerance (relative increments 1e-10).
    assert!(exact < 1e-8, "{exact}");
    // The trapezoidal rule either fails or drifts by orders of magnitude more: the test would not
    // notice a conserving scheme that had quietly become the trapezoidal rule.
    assert!(plain.is_none_or(|d| d > 1e3 * exact.max(1e-10)), "{plain:?} vs {exact}");
    assert!(conserving.is_energy_conserving() && !trapezoidal.is_energy_conserving());
}

/// Nonlinear chain (cubic springs, and atan springs if `atan`) with a non-diagonal mass matrix.
fn nonlinear_chain(atan: bool) -> Chain {
    let mut c = chain4().with_mass_coupling(0.2);
    c.k3 = vec![30.0, 0.0, 50.0, 10.0];
    if atan {
        c.ka = vec![0.0, 5.0, 0.0, 2.0];
    }
    c
}

/// Positions at `t_end` by the energy-conserving scheme at a fine step (h = 2.5e-4).
fn conserving_reference(mut sys: Chain, t_end: f64) -> Vec<f64> {
    let mut int = Newmark::energy_conserving(&sys, NewtonOptions::default()).unwrap();
    int.initialize(&mut sys, 0.0, &Q0, &V0).unwrap();
    run_to(&mut int, &mut sys, t_end, 2.5e-4);
    int.position().to_vec()
}

/// Largest relative drift of `½vᵀMv + V` over `steps` steps of `h` from (Q0, V0).
fn chain_energy_drift(int: &mut dyn Integrator, sys: &mut Chain, steps: usize, h: f64) -> f64 {
    let e0 = sys.total_energy(&Q0, &V0);
    int.initialize(sys, 0.0, &Q0, &V0).unwrap();
    let mut drift = 0.0f64;
    for _ in 0..steps {
        int.step(sys, h).unwrap();
        let (q, v) = (int.position().to_vec(), int.velocity().to_vec());
        drift = drift.max((sys.total_energy(&q, &v) - e0).abs() / e0);
    }
    drift
}

#[test]
fn energy_conserving_newmark_is_second_order_and_conserves_on_a_nonlinear_chain() {
    let make = || nonlinear_chain(true);
    let t_end = 2.0;
    let reference = conserving_reference(make(), t_end);
    let (mut hs, mut errs) = (vec![], vec![]);
    for h in [0.02, 0.01, 0.005] {
        let mut sys = make();
        let tight = NewtonOptions { increment_tolerance: 1e-13, residual_tolerance: 1e-13, ..NewtonOptions::default() };
        let mut int = Newmark::energy_conserving(&sys, tight).unwrap();
        let drift = chain_energy_drift(&mut int, &mut sys, (t_end / h).round() as usize, h);
        let err = int.position().iter().zip(&reference).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        println!("h {h}: error {err:.3e}, energy drift {drift:.2e}, last μ {:.2e}", int.discrete_gradient_multiplier());
        assert!(drift < 1e-10, "h {h}: drift {drift}");
        hs.push(h);
        errs.push(err);
    }
    let slope = loglog_slope(&hs, &errs);
    assert!((slope - 2.0).abs() < 0.15, "slope {slope}, errors {errs:?}");
    // The trapezoidal rule on the same chain at the coarsest step: a visible O(h²) energy error,
    // so the 1e-10 above is a property of the correction, not of the problem.
    let mut sys = make();
    let mut int = Newmark::average_acceleration(&sys, NewtonOptions::default()).unwrap();
    let drift = chain_energy_drift(&mut int, &mut sys, 100, 0.02);
    println!("trapezoidal drift at h = 0.02: {drift:.2e}");
    assert!(drift > 1e-6, "{drift}");
}

#[test]
fn energy_conserving_newmark_with_damping_never_gains_energy() {
    // Passive dampers and no forcing: T + V must decrease monotonically (to round-off), and the
    // loss must equal the trapezoidal damper work ½(Q_d,n + Q_d,n+1)·Δq of the discrete balance.
    let mut sys = chain4().with_mass_coupling(0.1);
    sys.k3 = vec![40.0, 0.0, 20.0, 0.0];
    sys.c = vec![0.3, 0.0, 0.1, 0.05];
    let mut int = Newmark::energy_conserving(&sys, NewtonOptions::default()).unwrap();
    int.initialize(&mut sys, 0.0, &Q0, &V0).unwrap();
    let mut e_prev = sys.total_energy(&Q0, &V0);
    let e0 = e_prev;
    let h = 0.02;
    for _ in 0..500 {
        let (q0, v0) = (int.position().to_vec(), int.velocity().to_vec());
        int.step(&mut sys, h).unwrap();
        let (q1, v1) = (int.position().to_vec(), int.velocity().to_vec());
        let e = sys.total_energy(&q1, &v1);
        assert!(e <= e_prev + 1e-12 * e0, "energy grew: {e_prev} → {e}");
        // Damper work of the step: −½ (C v₀ + C v₁)·Δq with C from the chain's dampers.
        let mut work = 0.0;
        for s in 0..sys.n {
            let rate = |v: &[f64]| if s == 0 { v[0] } else { v[s] - v[s - 1] };
            let ext = if s == 0 { q1[0] - q0[0] } else { (q1[s] - q0[s]) - (q1[s - 1] - q0[s - 1]) };
            work -= sys.c[s] * 0.5 * (rate(&v0) + rate(&v1)) * ext;
        }
        assert!(((e - e_prev) - work).abs() < 1e-9 * e0, "balance {} vs work {work}", e - e_prev);
        e_prev = e;
    }
    assert!(e_prev < 0.5 * e0, "the dampers should take most of the energy: {e_prev} of {e0}");
}

#[test]
fn energy_conserving_newmark_needs_the_potential_and_survives_retries() {
    // A system without a potential is refused with a typed error, not run as something else.
    let mut pendulum = Pendulum { omega2: 4.0 };
    let mut int = Newmark::energy_conserving(&pendulum, NewtonOptions::default()).unwrap();
    let err = int.initialize(&mut pendulum, 0.0, &[1.0], &[0.0]).unwrap_err();
    assert!(matches!(err, SolverError::Unsupported { .. }), "{err}");
    assert!(err.to_string().contains("potential"), "{err}");
    // Adaptive steps with rejections and reverts keep the conserving bookkeeping consistent.
    use solver::integrator::{AdaptiveStep, ErrorModel};
    // Tolerances 1e-12: the drift is the Newton tolerance summed over ~1200 attempts.
    let (mut sys, q0, v0) = stiff_spring_pendulum();
    let tight = NewtonOptions { increment_tolerance: 1e-12, residual_tolerance: 1e-12, ..NewtonOptions::default() };
    let mut int = Newmark::energy_conserving(&sys, tight).unwrap();
    int.initialize(&mut sys, 0.0, &q0, &v0).unwrap();
    let e0 = sys.energy(&q0, &v0);
    let adaptive = AdaptiveStep::new(1e-3, ErrorModel::newmark(0.25, 0.5), 1e-7, 0.5);
    let options = DriverOptions { adaptive: Some(adaptive), ..DriverOptions::new(2.0, 0.5) };
    let mut worst = 0.0f64;
    let run = simulate(
        &mut int,
        &mut sys,
        &options,
        |r| {
            worst = worst.max((SpringPendulum { k: 1e4, length: 1.0, g: 9.81 }.energy(r.q, r.v) - e0).abs());
            ControlFlow::Continue(())
        },
        |_| {},
    )
    .unwrap();
    println!("{} steps, {} rejected, energy drift {worst:.2e}", run.accepted_steps, run.rejected_steps);
    assert!(run.rejected_steps > 0);
    // Measured 2.8e-9 of the scale; a bookkeeping slip on revert would leave an O(h³) defect per
    // step (the trapezoidal rule: 2.6e5 of the scale on this pendulum).
    assert!(worst < 1e-8 * (0.5 * 1e4 * 0.02f64.powi(2) + 0.5), "{worst}");
}

#[test]
fn energy_decaying_scheme_loses_exactly_alpha_dv_squared_per_step() {
    let alpha = 0.1;
    let h = 0.1;
    let (mut sys, q0, v0) = stiff_spring_pendulum();
    let tight = NewtonOptions {
        increment_tolerance: 1e-12,
        residual_tolerance: 1e-12,
        max_iterations: 50,
        ..Default::default()
    };
    let mut int = Newmark::energy_decaying(&sys, alpha, tight).unwrap();
    assert_eq!(int.dissipation(), alpha);
    int.initialize(&mut sys, 0.0, &q0, &v0).unwrap();
    let scale = 0.5 * sys.k * 0.02f64.powi(2) + 0.5;
    let mut e_prev = sys.energy(&q0, &v0);
    let stretch = |q: &[f64]| (q[0].hypot(q[1]) - 1.0).abs();
    let mut worst = 0.0f64;
    let mut late_stretch = 0.0f64;
    for n in 0..300 {
        let v_prev = int.velocity().to_vec();
        int.step(&mut sys, h).unwrap();
        let e = sys.energy(int.position(), int.velocity());
        let dv2: f64 = int.velocity().iter().zip(&v_prev).map(|(a, b)| (a - b) * (a - b)).sum();
        // ΔE = −α ‖Δq̇‖²_M (unit masses), to the Newton tolerance.
        worst = worst.max(((e - e_prev) + alpha * dv2).abs() / scale);
        assert!(e <= e_prev + 1e-10 * scale, "step {n}: energy grew {e_prev} → {e}");
        e_prev = e;
        if n >= 250 {
            late_stretch = late_stretch.max(stretch(int.position()));
        }
    }
    println!("energy identity error {worst:.2e} of scale, spring stretch after 25 s {late_stretch:.2e} (initial 0.02)");
    assert!(worst < 1e-9, "{worst}");
    // The stiff spring mode (ωh = 10) is damped out, leaving the static stretch g/k ≈ 1e-3 and the
    // slow swing's centrifugal part.
    assert!(late_stretch < 5e-3, "spring mode not damped: stretch {late_stretch}");
    // α = 0 is the conserving scheme, to the last bit.
    let (mut s1, q0, v0) = stiff_spring_pendulum();
    let mut a = Newmark::energy_decaying(&s1, 0.0, NewtonOptions::default()).unwrap();
    let mut b = Newmark::energy_conserving(&s1, NewtonOptions::default()).unwrap();
    a.initialize(&mut s1, 0.0, &q0, &v0).unwrap();
    b.initialize(&mut s1, 0.0, &q0, &v0).unwrap();
    for _ in 0..20 {
        a.step(&mut s1, 0.05).unwrap();
        b.step(&mut s1, 0.05).unwrap();
    }
    assert_eq!(a.position(), b.position());
    assert!(Newmark::energy_decaying(&s1, -0.1, NewtonOptions::default()).is_err());
    assert!(Newmark::energy_decaying(&s1, 0.6, NewtonOptions::default()).is_err());
    assert!(Newmark::energy_decaying(&s1, f64::NAN, NewtonOptions::default()).is_err());
}

#[test]
fn energy_decaying_scheme_is_first_order_for_positive_alpha() {
    let make = || nonlinear_chain(false);
    let t_end = 2.0;
    let reference = conserving_reference(make(), t_end);
    let (mut hs, mut errs) = (vec![], vec![]);
    for h in [0.01, 0.005, 0.0025] {
        let mut sys = make();
        let mut int = Newmark::energy_decaying(&sys, 0.1, NewtonOptions::default()).unwrap();
        int.initialize(&mut sys, 0.0, &Q0, &V0).unwrap();
        run_to(&mut int, &mut sys, t_end, h);
        hs.push(h);
        errs.push(int.position().iter().zip(&reference).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max));
    }
    let slope = loglog_slope(&hs, &errs);
    println!("α = 0.1: errors {errs:?}, slope {slope:.3}");
    assert!((slope - 1.0).abs() < 0.15, "slope {slope}");
}

/// Generalized-α's spectral-radius analysis is linear: on the stiff elastic pendulum (ωh = 10) it
/// creates energy in every form and ρ∞ (Arnold–Brüls ρ∞ = 0.8: +1.8e3 J from 2.6 J in 300 steps;
/// an independent transcription of the same equations in Python gives 1923.9, 751.1 and 651.5 J for
/// ρ∞ = 0.8, 0.5, 0 — the method, not this code). The energy-decaying scheme at the same step
/// cannot (its bound holds for any nonlinearity). This is why `summary.json` reports energy growth.
#[test]
fn generalized_alpha_creates_energy_on_a_stiff_nonlinear_pendulum_the_decaying_scheme_cannot() {
    let growth = |int: &mut dyn Integrator| {
        let (mut sys, q0, v0) = stiff_spring_pendulum();
        int.initialize(&mut sys, 0.0, &q0, &v0).unwrap();
        let e0 = sys.energy(&q0, &v0);
        let mut worst = f64::NEG_INFINITY;
        for _ in 0..300 {
            int.step(&mut sys, 0.1).unwrap();
            worst = worst.max(sys.energy(int.position(), int.velocity()) - e0);
        }
        worst
    };
    let sys = stiff_spring_pendulum().0;
    let opts = NewtonOptions { max_iterations: 50, ..Default::default() };
    // The ρ∞ = 0.8 trajectory is chaotic at this step: where Newton stops decides its last bits,
    // and 300 steps amplify them. With the mass-scaled residual test (tolerances 1e-8 … 1e-12 all
    // agree) it grows by 1.81e3 J; stopping one iteration later (1e-13) gives the Python value
    // 1923.9 J. Its check is therefore the size of the growth (10 %), the other two are exact.
    for (rho, expected, rel) in [(0.8, 1923.9, 0.1), (0.5, 751.1, 1e-3), (0.0, 651.5, 1e-3)] {
        let mut ga = GeneralizedAlpha::new(&sys, rho, GeneralizedAlphaForm::ArnoldBruls, opts).unwrap();
        let g = growth(&mut ga);
        println!("generalized-α ρ∞ = {rho}: energy growth {g:.4e} J");
        assert!((g - expected).abs() < rel * expected, "ρ∞ = {rho}: {g} vs the independent {expected}");
    }
    let mut decaying = Newmark::energy_decaying(&sys, 0.1, opts).unwrap();
    let g = growth(&mut decaying);
    println!("energy-decaying α = 0.1: energy growth {g:.3e} J");
    assert!(g <= 1e-9, "{g}");
}

/// A double-well oscillator whose iteration matrix nearly vanishes at the predictor: the full
/// Newton update from there lands where the force is undefined (NaN beyond |q| = 1).
fn double_well_with_a_hole() -> Chain {
    let mut c = Chain::new(&[1.0], &[-0.99]);
    c.k3 = vec![1.0];
    c.nan_above = Some(1.0);
    c
}

fn one_step(sys: &mut Chain, newton: NewtonOptions) -> (RunStats, Vec<f64>, f64) {
    let mut int = Newmark::average_acceleration(sys, newton).unwrap();
    int.initialize(sys, 0.0, &[0.01], &[0.0]).unwrap();
    let mut history = Vec::new();
    let run = simulate(
        &mut int,
        sys,
        &DriverOptions::new(2.0, 2.0),
        |r| {
            history.extend_from_slice(r.stats.residuals.as_slice());
            ControlFlow::Continue(())
        },
        |_| {},
    )
    .unwrap();
    (run, history, int.position()[0])
}

#[test]
fn residual_backtracking_recovers_a_thrown_off_update_without_rejecting_the_step() {
    // S = 1/(βh²) + k + 3 k3 q² ≈ 0.013 at the predictor q ≈ 0.03: the update goes to q ≈ 1.57.
    let (run, history, q) = one_step(&mut double_well_with_a_hole(), NewtonOptions::default());
    println!("{run:?}\n{history:?}");
    assert_eq!(run.rejected_steps, 0);
    assert!(history.iter().any(|r| r.is_nan()), "the full update was evaluated and backtracked: {history:?}");
    // The converged state solves the step: (q − q_base)/(βh²) + k q + k3 q³ = 0.
    let base = 0.01 + 0.25 * 4.0 * (0.99 * 0.01 - 1e-6);
    let r = (q - base) - 0.99 * q + q * q * q;
    assert!(r.abs() < 1e-12 && q.abs() < 1.0, "q = {q}, residual {r}");
    // Without backtracking the same update is non-finite and the driver has to halve the step.
    let (plain, _, q_plain) =
        one_step(&mut double_well_with_a_hole(), NewtonOptions { max_backtracks: 0, ..Default::default() });
    println!("{plain:?}");
    assert!(plain.rejected_steps >= 1, "{plain:?}");
    assert!(q_plain.is_finite());
}

#[test]
fn residual_backtracking_leaves_converging_iterations_alone() {
    // On a smooth nonlinear chain Newton never raises its residual tenfold: bit-identical runs.
    let run = |max_backtracks, strategy| {
        let mut sys = nonlinear_chain(true);
        let newton = NewtonOptions { max_backtracks, strategy, ..Default::default() };
        let mut int = GeneralizedAlpha::new(&sys, 0.8, GeneralizedAlphaForm::ArnoldBruls, newton).unwrap();
        int.initialize(&mut sys, 0.0, &Q0, &V0).unwrap();
        let stats = run_to(&mut int, &mut sys, 2.0, 0.05);
        (stats.newton_iterations, stats.evaluations, int.position().to_vec())
    };
    assert_eq!(run(8, NewtonStrategy::Full), run(0, NewtonStrategy::Full));
    assert_eq!(run(8, NewtonStrategy::MODIFIED), run(0, NewtonStrategy::MODIFIED));
}

#[test]
fn modified_newton_refreshes_its_tangent_instead_of_backtracking() {
    // The double well with a hole: a held factorization that throws the update into the NaN
    // region is answered by a retry (fresh tangent at the halved step), not by backtracking, so
    // the option changes nothing for modified Newton.
    let modified =
        |max_backtracks| NewtonOptions { max_backtracks, strategy: NewtonStrategy::MODIFIED, ..Default::default() };
    let (a, _, qa) = one_step(&mut double_well_with_a_hole(), modified(8));
    let (b, _, qb) = one_step(&mut double_well_with_a_hole(), modified(0));
    assert_eq!(
        (a.newton_iterations, a.evaluations, a.rejected_steps),
        (b.newton_iterations, b.evaluations, b.rejected_steps)
    );
    assert_eq!(qa, qb);
}

/// Each implicit scheme reports the coefficients of the matrix it factorizes: on one linear,
/// damped DOF, `1/S` from the held factorization equals `1/(c_M m + c_C c + c_K k)`.
#[test]
fn reported_iteration_coefficients_are_the_factorized_matrix() {
    let (m, k, c, h) = (2.0, 300.0, 0.7, 1e-2);
    let mut sys = Chain::new(&[m], &[k]);
    sys.c = vec![c];
    let opts = NewtonOptions { strategy: NewtonStrategy::Full, ..NewtonOptions::default() };
    let check = |name: &str, co: Option<solver::linear::IterationCoefficients>, solver: &mut IterationSolver| {
        let co = co.expect("an implicit scheme reports its coefficients");
        let s = co.mass * m + co.damping * c + co.stiffness * k;
        let mut x = [1.0];
        solver.solve_in_place(&mut x).unwrap();
        assert!((x[0] * s - 1.0).abs() < 1e-12, "{name}: factorized 1/S = {}, reported S = {s}", x[0]);
    };
    let mut nm = Newmark::new(&sys, 0.3, 0.6, opts).unwrap();
    nm.initialize(&mut sys, 0.0, &[0.1], &[0.0]).unwrap();
    nm.step(&mut sys, h).unwrap();
    check("Newmark", nm.iteration_coefficients(h), nm.linear_solver());
    for alpha in [0.0, 0.1] {
        let mut ed = Newmark::energy_decaying(&sys, alpha, opts).unwrap();
        ed.initialize(&mut sys, 0.0, &[0.1], &[0.0]).unwrap();
        ed.step(&mut sys, h).unwrap();
        check("energy-decaying", ed.iteration_coefficients(h), ed.linear_solver());
    }
    for form in FORMS {
        let mut ga = GeneralizedAlpha::new(&sys, 0.8, form, opts).unwrap();
        ga.initialize(&mut sys, 0.0, &[0.1], &[0.0]).unwrap();
        ga.step(&mut sys, h).unwrap();
        check("generalized-α", ga.iteration_coefficients(h), ga.linear_solver());
    }
}
