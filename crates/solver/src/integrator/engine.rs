//! The Newton engine shared by every implicit scheme: [`ImplicitIntegrator`] holds the state, the
//! buffers and the factorization, and implements [`Integrator`] for any [`ImplicitScheme`]. This
//! file has its life cycle (construction, consistent start, step, acceptance, revert); the Newton
//! iteration of one attempt is in `newton.rs`.

use std::time::Instant;

use super::anderson::Anderson;
use super::mean_value::MeanValue;
use super::newton::{AttemptError, PredictorRefresh};
use super::{Counters, ImplicitScheme, Integrator, NewtonOptions, NewtonStrategy, StepStart, StepStats};
use crate::corotation::Corotator;
use crate::iteration_solver::IterationSolver;
use crate::linear::IterationCoefficients;
use crate::{Evaluation, NewtonFailure, Request, SecondOrderSystem, SolverError, SparseMass, SystemLayout};

/// Positions, velocities, algorithmic and physical accelerations of one time level.
#[derive(Debug)]
pub(super) struct Level {
    pub(super) q: Vec<f64>,
    pub(super) v: Vec<f64>,
    pub(super) a: Vec<f64>,
    pub(super) acc: Vec<f64>,
}

impl Level {
    fn zeros(n: usize) -> Self {
        Self { q: vec![0.0; n], v: vec![0.0; n], a: vec![0.0; n], acc: vec![0.0; n] }
    }

    /// This level as the start `t_n` of a step.
    pub(super) fn start(&self, t: f64) -> StepStart<'_> {
        StepStart { t, q: &self.q, v: &self.v, a: &self.a, acc: &self.acc }
    }
}

/// Which state an evaluation is at.
#[derive(Clone, Copy)]
pub(super) enum Which {
    /// `t_n`.
    Current,
    /// The trial state `x_{n+1}`.
    Trial,
    /// `(1 − α_e) x_{n+1} + α_e x_n`.
    Shifted,
}

/// An implicit integrator: the Newton engine (module docs: residual and convergence tests, full
/// and modified Newton, backtracking, failure and retry) driving the scheme `S`.
///
/// [`Newmark`](super::Newmark) and [`GeneralizedAlpha`](super::GeneralizedAlpha) are this type
/// with the crate's schemes; a scheme written elsewhere gets the same engine through
/// [`with_scheme`](Self::with_scheme) (example: `crates/solver/tests/hht_alpha.rs`).
#[derive(Debug)]
pub struct ImplicitIntegrator<S> {
    pub(super) scheme: S,
    pub(super) options: NewtonOptions,
    /// The system's constant mass matrix, taken at construction (trait contract: `M` constant).
    pub(super) mass: SparseMass,
    pub(super) layout: SystemLayout,
    pub(super) lu: IterationSolver,
    pub(super) s_values: Vec<f64>,
    pub(super) eval: Evaluation,
    initialized: bool,
    pub(super) t: f64,
    /// The state at `t_n`.
    pub(super) now: Level,
    /// The trial state `t_{n+1}` (after acceptance: the state before the step).
    pub(super) trial: Level,
    pub(super) qe: Vec<f64>,
    pub(super) ve: Vec<f64>,
    pub(super) w: Vec<f64>,
    pub(super) r: Vec<f64>,
    pub(super) dq: Vec<f64>,
    /// 1 / (f max(m M_ii, κ |S_ii|) s_i): residual scaling.
    pub(super) res_diag: Vec<f64>,
    /// Step size the held factorization of S belongs to.
    pub(super) factor_h: Option<f64>,
    /// Which steps start on a fresh tangent (modified Newton, [`PredictorRefresh`]).
    pub(super) predictor_refresh: PredictorRefresh,
    /// Anderson mixing of modified Newton's increments ([`NewtonOptions::anderson_depth`]).
    pub(super) anderson: Anderson,
    /// Time before the last accepted step, while that step can still be reverted.
    t_prev: Option<f64>,
    pub(super) counters: Counters,
    /// Mean-value balance only ([`ImplicitScheme::mean_value_balance`]).
    pub(super) mean: Option<MeanValue>,
    /// Corotation of the held factorization ([`SecondOrderSystem::corotation`]).
    pub(super) corotation: Option<Corotator>,
}

fn check_len(what: &'static str, x: &[f64], n: usize) -> Result<(), SolverError> {
    if x.len() != n {
        return Err(SolverError::DimensionMismatch { what, expected: n, got: x.len() });
    }
    if let Some(dof) = x.iter().position(|v| !v.is_finite()) {
        return Err(SolverError::NonFiniteInput { what, dof });
    }
    Ok(())
}

impl<S: ImplicitScheme> ImplicitIntegrator<S> {
    /// The engine for `scheme` on `system`'s layout: validates the pattern, the mass and the
    /// options, and analyses the pattern once.
    pub fn with_scheme(system: &dyn SecondOrderSystem, scheme: S, options: NewtonOptions) -> Result<Self, SolverError> {
        options.validate()?;
        let layout = SystemLayout::new(system, true)?;
        let (n, nnz) = (layout.dof, layout.nnz);
        let lu = IterationSolver::new(n, system.pattern(), options.method, options.factorization)?;
        let corotation = system.corotation().filter(|_| options.corotate);
        if let Some(c) = &corotation {
            c.validate(n)?;
        }
        let z = || vec![0.0; n];
        Ok(Self {
            mean: scheme.mean_value_balance().then(|| MeanValue::new(n)),
            scheme,
            options,
            mass: SparseMass::new(layout.pattern(), system.mass()),
            layout,
            lu,
            s_values: vec![0.0; nnz],
            eval: Evaluation::new(n, nnz),
            initialized: false,
            t: 0.0,
            now: Level::zeros(n),
            trial: Level::zeros(n),
            qe: z(),
            ve: z(),
            w: z(),
            r: z(),
            dq: z(),
            res_diag: z(),
            factor_h: None,
            predictor_refresh: PredictorRefresh::default(),
            anderson: Anderson::new(n, options.anderson_depth),
            t_prev: None,
            counters: Counters::default(),
            corotation: corotation.map(Corotator::new),
        })
    }

    /// The scheme.
    pub fn scheme(&self) -> &S {
        &self.scheme
    }

    /// The algorithmic acceleration `a` (equal to q̈ unless the scheme keeps them apart, as the
    /// Arnold–Brüls generalized-α does).
    pub fn algorithmic_acceleration(&self) -> &[f64] {
        &self.now.a
    }

    /// The linear solver (factorization counts, condition estimate of the last
    /// factorized iteration matrix).
    pub fn linear_solver(&mut self) -> &mut IterationSolver {
        &mut self.lu
    }

    /// Newton options in use.
    pub fn newton_options(&self) -> &NewtonOptions {
        &self.options
    }

    /// Replaces the Newton options (drops the held factorization).
    pub fn set_newton_options(&mut self, options: NewtonOptions) -> Result<(), SolverError> {
        options.validate()?;
        if options.factorization != self.options.factorization {
            return Err(SolverError::InvalidParameter {
                name: "factorization",
                value: f64::NAN,
                reason: "the LU variant is fixed at construction",
            });
        }
        self.options = options;
        self.factor_h = None;
        Ok(())
    }

    /// Sets the state without computing accelerations (e.g. to restart from saved data): `state.a`
    /// is the algorithmic acceleration, `state.acc` the physical one.
    pub fn restore_state(&mut self, state: &StepStart<'_>) -> Result<(), SolverError> {
        let StepStart { t, q, v, a, acc } = *state;
        let n = self.layout.dof;
        if !t.is_finite() {
            return Err(SolverError::InvalidParameter { name: "t0", value: t, reason: "must be finite" });
        }
        check_len("q0", q, n)?;
        check_len("v0", v, n)?;
        check_len("a0", acc, n)?;
        check_len("algorithmic acceleration", a, n)?;
        self.t = t;
        self.now.q.copy_from_slice(q);
        self.now.v.copy_from_slice(v);
        self.now.acc.copy_from_slice(acc);
        self.now.a.copy_from_slice(a);
        self.initialized = true;
        self.t_prev = None;
        if let Some(m) = &mut self.mean {
            m.ready = false;
        }
        Ok(())
    }

    /// Evaluates the system at the state `which` into `self.eval`, timed and counted.
    pub(super) fn evaluate(
        &mut self,
        system: &mut dyn SecondOrderSystem,
        which: Which,
        t: f64,
        tangent: bool,
        stats: &mut StepStats,
    ) -> Result<(), SolverError> {
        let start = Instant::now();
        let (q, v) = match which {
            Which::Current => (&self.now.q, &self.now.v),
            Which::Trial => (&self.trial.q, &self.trial.v),
            Which::Shifted => (&self.qe, &self.ve),
        };
        let res = system.evaluate(q, v, t, Request { tangent }, &mut self.eval);
        let dt = start.elapsed();
        stats.timing.evaluate += dt;
        self.counters.timing.evaluate += dt;
        stats.evaluations += 1;
        self.counters.evaluations += 1;
        if tangent {
            stats.tangent_evaluations += 1;
        }
        res.map_err(|source| SolverError::Evaluation { time: t, source })?;
        if self.eval.force.len() != self.layout.dof
            || self.eval.stiffness.len() != self.layout.nnz
            || self.eval.damping.len() != self.layout.nnz
        {
            return Err(SolverError::DimensionMismatch {
                what: "evaluation buffers (resized by the system)",
                expected: self.layout.dof,
                got: self.eval.force.len(),
            });
        }
        Ok(())
    }

    /// `M q̈₀ = Q(q₀, q̇₀, t₀)` with `Q` in `self.eval`: one factorization of M (design note §7.5).
    fn consistent_acceleration(
        &mut self,
        system: &dyn SecondOrderSystem,
        stats: &mut StepStats,
    ) -> Result<(), SolverError> {
        let start = Instant::now();
        self.factor_h = None;
        self.s_values.copy_from_slice(system.mass());
        self.counters.factorizations += 1;
        stats.factorizations += 1;
        let fres = self.lu.factorize(&self.s_values);
        let dt = start.elapsed();
        stats.timing.factorize += dt;
        self.counters.timing.factorize += dt;
        fres?;
        let start = Instant::now();
        self.now.acc.copy_from_slice(&self.eval.force);
        let sres = self.lu.solve_in_place(&mut self.now.acc);
        self.counters.solves += 1;
        let dt = start.elapsed();
        stats.timing.solve += dt;
        self.counters.timing.solve += dt;
        sres?;
        self.now.a.copy_from_slice(&self.now.acc);
        Ok(())
    }

    /// Mean-value balance: `Q_n`, `Q_c(q_n)`, `V(q_n)` of the current state (`evaluate`: also
    /// evaluate `Q_n`; otherwise it is taken from the evaluation buffer).
    fn mean_start(
        &mut self,
        system: &mut dyn SecondOrderSystem,
        t: f64,
        stats: &mut StepStats,
        evaluate: bool,
    ) -> Result<(), SolverError> {
        if evaluate {
            self.evaluate(system, Which::Current, t, false, stats)?;
        }
        let m = self.mean.as_mut().expect("mean-value form");
        m.start(system, &self.now.q, &self.eval.force, t, stats, &mut self.counters)
    }

    /// Checks that a step of size `h` may be taken on `system`.
    fn check_step(&self, system: &dyn SecondOrderSystem, h: f64) -> Result<(), SolverError> {
        if !self.initialized {
            return Err(SolverError::NotInitialized);
        }
        if !(h.is_finite() && h > 0.0) {
            return Err(SolverError::InvalidParameter {
                name: "step size",
                value: h,
                reason: "must be finite and positive",
            });
        }
        self.layout.check_same(system)?;
        if system.mass().len() != self.layout.nnz {
            return Err(SolverError::DimensionMismatch {
                what: "mass values",
                expected: self.layout.nnz,
                got: system.mass().len(),
            });
        }
        Ok(())
    }

    /// One Newton attempt with the configured strategy; when modified Newton stalls, the attempt
    /// is repeated with a fresh tangent every iteration.
    fn attempt(
        &mut self,
        system: &mut dyn SecondOrderSystem,
        h: f64,
        stats: &mut StepStats,
    ) -> Result<(), AttemptError> {
        let result = self.newton(system, h, stats, self.options.strategy);
        if let (NewtonStrategy::Modified { .. }, Err(AttemptError::Newton(f))) = (self.options.strategy, &result) {
            if matches!(f.reason, NewtonFailure::MaxIterations | NewtonFailure::Diverged) {
                self.counters.full_newton_fallbacks += 1;
                self.factor_h = None;
                return self.newton(system, h, stats, NewtonStrategy::Full);
            }
        }
        result
    }

    /// Makes the converged trial state the current one.
    fn accept(&mut self, h: f64, stats: &mut StepStats) {
        let c = self.scheme.error_constant() * h * h;
        let mut err = 0.0f64;
        for i in 0..self.layout.dof {
            err = err.max((c * (self.trial.a[i] - self.now.a[i]) * self.layout.inv_scale[i]).abs());
        }
        stats.error_estimate = err;
        self.swap_levels();
        self.t_prev = Some(self.t);
        self.t += h;
        stats.time = self.t;
    }

    fn swap_levels(&mut self) {
        std::mem::swap(&mut self.now, &mut self.trial);
        if let Some(m) = &mut self.mean {
            m.swap();
        }
    }
}

impl<S: ImplicitScheme> Integrator for ImplicitIntegrator<S> {
    fn initialize(
        &mut self,
        system: &mut dyn SecondOrderSystem,
        t0: f64,
        q0: &[f64],
        v0: &[f64],
    ) -> Result<StepStats, SolverError> {
        self.layout.check_same(system)?;
        if !t0.is_finite() {
            return Err(SolverError::InvalidParameter { name: "t0", value: t0, reason: "must be finite" });
        }
        check_len("q0", q0, self.layout.dof)?;
        check_len("v0", v0, self.layout.dof)?;
        self.initialized = false;
        self.t_prev = None;
        self.t = t0;
        self.now.q.copy_from_slice(q0);
        self.now.v.copy_from_slice(v0);
        let mut stats = StepStats { time: t0, ..Default::default() };
        self.evaluate(system, Which::Current, t0, false, &mut stats)?;
        self.consistent_acceleration(system, &mut stats)?;
        if self.mean.is_some() {
            self.mean_start(system, t0, &mut stats, false)?;
        }
        self.initialized = true;
        Ok(stats)
    }

    fn step(&mut self, system: &mut dyn SecondOrderSystem, h: f64) -> Result<StepStats, SolverError> {
        self.check_step(system, h)?;
        let mut stats = StepStats { time: self.t + h, step_size: h, ..Default::default() };
        self.t_prev = None;
        if self.mean.as_ref().is_some_and(|m| !m.ready) {
            self.mean_start(system, self.t, &mut stats, true)?;
        }
        match self.attempt(system, h, &mut stats) {
            Ok(()) => {
                self.accept(h, &mut stats);
                Ok(stats)
            }
            Err(e) => {
                self.factor_h = None;
                Err(e.into_step_error(self.t, h, system))
            }
        }
    }

    fn time(&self) -> f64 {
        self.t
    }

    fn position(&self) -> &[f64] {
        &self.now.q
    }

    fn velocity(&self) -> &[f64] {
        &self.now.v
    }

    fn acceleration(&self) -> &[f64] {
        &self.now.acc
    }

    fn counters(&self) -> Counters {
        let counts = self.lu.counts();
        Counters { lu_fallbacks: counts.lu_fallbacks, lblt_fallbacks: counts.lblt_fallbacks, ..self.counters }
    }

    fn revert(&mut self) -> bool {
        match self.t_prev.take() {
            Some(t) => {
                self.swap_levels();
                self.t = t;
                true
            }
            None => false,
        }
    }

    fn iteration_coefficients(&self, h: f64) -> Option<IterationCoefficients> {
        Some(self.scheme.iteration_coefficients(h))
    }
}
