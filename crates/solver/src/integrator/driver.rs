//! The [`simulate`] driver: step-size control (halving on failure and growth back, or the
//! error-controlled step of [`AdaptiveStep`], `adaptive.rs`), observer and progress callbacks,
//! run statistics, and [`Watched`], which shows a caller every rejected attempt.

use std::cell::RefCell;
use std::ops::ControlFlow;
use std::time::{Duration, Instant};

use super::adaptive::{AdaptiveStep, Controller, Decision};
use super::{Counters, Integrator, StepStats, Timing};
use crate::linear::IterationCoefficients;
use crate::{SecondOrderSystem, SolverError};

/// Options of the [`simulate`] driver.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DriverOptions {
    /// End time.
    pub t_end: f64,
    /// Nominal step size.
    pub step: f64,
    /// Maximum number of successive halvings of the nominal step (0 disables retries; default 10).
    pub max_halvings: u32,
    /// Consecutive accepted steps after which a reduced step is doubled again (default 4).
    pub growth_after: u32,
    /// Maximum number of accepted steps (default unlimited).
    pub max_steps: usize,
    /// Error-controlled step size (default `None`: constant nominal step).
    pub adaptive: Option<AdaptiveStep>,
}

impl DriverOptions {
    /// Defaults for the given end time and nominal step.
    pub fn new(t_end: f64, step: f64) -> Self {
        Self { t_end, step, max_halvings: 10, growth_after: 4, max_steps: usize::MAX, adaptive: None }
    }

    fn validate(&self) -> Result<(), SolverError> {
        if !(self.step.is_finite() && self.step > 0.0) {
            return Err(SolverError::InvalidParameter {
                name: "step",
                value: self.step,
                reason: "must be finite and positive",
            });
        }
        if !self.t_end.is_finite() {
            return Err(SolverError::InvalidParameter { name: "t_end", value: self.t_end, reason: "must be finite" });
        }
        if let Some(ad) = &self.adaptive {
            ad.validate()?;
        }
        Ok(())
    }
}

/// What the observer sees after every accepted step.
#[derive(Clone, Copy, Debug)]
pub struct StepReport<'a> {
    /// Time.
    pub t: f64,
    /// Positions.
    pub q: &'a [f64],
    /// Velocities.
    pub v: &'a [f64],
    /// Accelerations.
    pub a: &'a [f64],
    /// Statistics of the step.
    pub stats: &'a StepStats,
}

/// Progress information, passed after every accepted step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Progress {
    /// Current time.
    pub t: f64,
    /// Start time.
    pub t_start: f64,
    /// End time.
    pub t_end: f64,
    /// Accepted steps so far.
    pub accepted_steps: usize,
    /// Rejected attempts so far.
    pub rejected_steps: usize,
}

impl Progress {
    /// Fraction of the interval done, in [0, 1].
    pub fn fraction(&self) -> f64 {
        if self.t_end > self.t_start {
            ((self.t - self.t_start) / (self.t_end - self.t_start)).clamp(0.0, 1.0)
        } else {
            1.0
        }
    }
}

/// Totals of a [`simulate`] run.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RunStats {
    /// Final time reached.
    pub t_final: f64,
    /// Accepted steps.
    pub accepted_steps: usize,
    /// Rejected attempts.
    pub rejected_steps: usize,
    /// Newton iterations (all attempts).
    pub newton_iterations: usize,
    /// System evaluations (all attempts).
    pub evaluations: usize,
    /// Numeric factorizations (all attempts).
    pub factorizations: usize,
    /// Linear solves (all attempts).
    pub solves: usize,
    /// Smallest step used.
    pub min_step: f64,
    /// Largest step used.
    pub max_step: f64,
    /// Whether the observer stopped the run (or `max_steps` was reached).
    pub stopped_early: bool,
    /// Wall time of the whole run.
    pub wall: Duration,
    /// Split of the wall time into evaluate / factorize / solve (all attempts).
    pub timing: Timing,
}

/// The driver's step size: the next step to try, the halvings below the nominal step and the
/// successes since the last change.
struct StepControl {
    h: f64,
    depth: u32,
    successes: u32,
}

impl StepControl {
    /// After an accepted step: the halving depth is forgotten (adaptive control) or, after
    /// `growth_after` successes, the step doubles back towards the nominal one.
    fn accepted(&mut self, options: &DriverOptions) {
        if options.adaptive.is_some() {
            self.depth = 0;
        } else if self.depth > 0 {
            self.successes += 1;
            if self.successes >= options.growth_after {
                self.depth -= 1;
                self.h = (2.0 * self.h).min(options.step);
                self.successes = 0;
            }
        }
    }
}

/// Attempts the step from `t` until one is accepted: halves after a failure (up to
/// `max_halvings`), reverts and shortens an adaptive step whose error is too large. Returns the
/// accepted step's statistics (with `rejected_attempts`) and whether it landed on `t_end`; the
/// error of the last attempt when no retry is left (`halvings` set). An adaptive step whose
/// estimate exceeds its tolerance is retried unless it already used `min_step` (then kept).
fn accepted_step<I: Integrator + ?Sized>(
    integrator: &mut I,
    system: &mut dyn SecondOrderSystem,
    options: &DriverOptions,
    control: &mut StepControl,
    mut controller: Option<&mut Controller>,
    run: &mut RunStats,
    t: f64,
) -> Result<(StepStats, bool), SolverError> {
    let mut rejected_here = 0usize;
    loop {
        let remaining = options.t_end - t;
        let last = remaining <= control.h * (1.0 + 1e-9);
        let h_try = if last { remaining } else { control.h };
        match integrator.step(system, h_try) {
            Ok(mut stats) => {
                if let Some(c) = controller.as_deref_mut() {
                    let ratio = c.ratio(h_try, integrator.position(), integrator.acceleration());
                    let decision = match c.options.decide(h_try, ratio) {
                        // While the filter fills, the scene's step is trusted (adaptive.rs).
                        Decision::Reject { .. } if c.filling() && h_try <= options.step => {
                            Decision::Accept { next: h_try }
                        }
                        d => d,
                    };
                    match decision {
                        Decision::Reject { next } if h_try > c.options.min_step && integrator.revert() => {
                            rejected_here += 1;
                            run.rejected_steps += 1;
                            control.h = next;
                            continue;
                        }
                        Decision::Accept { next } if !last => control.h = next,
                        _ => {}
                    }
                    c.accepted(h_try, integrator.acceleration());
                }
                stats.rejected_attempts = rejected_here;
                return Ok((stats, last));
            }
            Err(e) if e.is_step_failure() && control.depth < options.max_halvings => {
                rejected_here += 1;
                run.rejected_steps += 1;
                control.depth += 1;
                control.successes = 0;
                control.h = 0.5 * h_try;
            }
            Err(mut e) => {
                if let SolverError::StepFailed { halvings, .. } = &mut e {
                    *halvings = control.depth;
                }
                return Err(e);
            }
        }
    }
}

/// The work done since `c0` and the wall time since `wall_start`, into `run`.
fn finish_run<I: Integrator + ?Sized>(run: &mut RunStats, c0: &Counters, integrator: &I, wall_start: Instant) {
    let c1 = integrator.counters();
    run.newton_iterations = c1.newton_iterations - c0.newton_iterations;
    run.evaluations = c1.evaluations - c0.evaluations;
    run.factorizations = c1.factorizations - c0.factorizations;
    run.solves = c1.solves - c0.solves;
    run.timing = Timing {
        evaluate: c1.timing.evaluate.saturating_sub(c0.timing.evaluate),
        factorize: c1.timing.factorize.saturating_sub(c0.timing.factorize),
        solve: c1.timing.solve.saturating_sub(c0.timing.solve),
    };
    run.wall = wall_start.elapsed();
    if run.accepted_steps == 0 {
        run.min_step = 0.0;
    }
}

/// Integrates from the integrator's current time (after [`Integrator::initialize`]) to
/// `options.t_end`.
///
/// `observer` is called after every accepted step and may return [`ControlFlow::Break`] to stop;
/// `progress` is called after every accepted step. The last step is shortened to land exactly
/// on `t_end` (steps within a relative 1e-9 of the remaining interval are stretched to it). A
/// failed attempt ([`SolverError::is_step_failure`]) halves the step, up to
/// `options.max_halvings` times in a row; after `growth_after` consecutive successes the step
/// doubles back towards the nominal one. When no retry is left the last
/// [`SolverError::StepFailed`] is returned with `halvings` set; results delivered so far stay
/// with the caller. With `options.adaptive` the step size follows the filtered local error
/// estimate instead, to the run's accuracy (see [`AdaptiveStep`]). Each rejected attempt can be
/// seen one by one by wrapping the integrator in [`Watched`]. The driver loop itself allocates
/// nothing (the adaptive controller's buffers are allocated before it).
pub fn simulate<I, O, P>(
    integrator: &mut I,
    system: &mut dyn SecondOrderSystem,
    options: &DriverOptions,
    mut observer: O,
    mut progress: P,
) -> Result<RunStats, SolverError>
where
    I: Integrator + ?Sized,
    O: FnMut(&StepReport<'_>) -> ControlFlow<()>,
    P: FnMut(&Progress),
{
    let wall_start = Instant::now();
    let t_start = integrator.time();
    options.validate()?;
    let c0 = integrator.counters();
    let mut run = RunStats { t_final: t_start, min_step: f64::INFINITY, max_step: 0.0, ..Default::default() };
    let mut control = StepControl { h: options.step, depth: 0, successes: 0 };
    let mut controller = options.adaptive.map(|ad| {
        let start = (integrator.position(), integrator.velocity(), integrator.acceleration());
        Controller::new(ad, &*system, start, options.t_end - t_start)
    });
    let mut t = t_start;
    while t < options.t_end {
        if run.accepted_steps >= options.max_steps {
            run.stopped_early = true;
            break;
        }
        let (stats, last) =
            match accepted_step(integrator, system, options, &mut control, controller.as_mut(), &mut run, t) {
                Ok(accepted) => accepted,
                Err(e) => {
                    finish_run(&mut run, &c0, integrator, wall_start);
                    return Err(e);
                }
            };
        system.accept_step(integrator.position(), integrator.velocity(), integrator.time());
        t = if last { options.t_end } else { integrator.time() };
        run.t_final = integrator.time();
        run.accepted_steps += 1;
        run.min_step = run.min_step.min(stats.step_size);
        run.max_step = run.max_step.max(stats.step_size);
        control.accepted(options);
        let report = StepReport {
            t: integrator.time(),
            q: integrator.position(),
            v: integrator.velocity(),
            a: integrator.acceleration(),
            stats: &stats,
        };
        let flow = observer(&report);
        progress(&Progress {
            t: integrator.time(),
            t_start,
            t_end: options.t_end,
            accepted_steps: run.accepted_steps,
            rejected_steps: run.rejected_steps,
        });
        if flow.is_break() {
            run.stopped_early = true;
            break;
        }
        if last {
            break;
        }
    }
    finish_run(&mut run, &c0, integrator, wall_start);
    Ok(run)
}

/// Sees the rejected attempts of a [`Watched`] integrator, one by one.
pub trait AttemptObserver {
    /// The attempt of step `h` from `t` failed with `error` (the state stayed at `t`).
    fn failed(&mut self, t: f64, h: f64, error: &SolverError);
    /// An accepted step was undone (adaptive step control); the integrator is back at `t`.
    fn reverted(&mut self, t: f64);
}

/// A shared observer: the driver's observer closure can read it between steps while the driver
/// holds the [`Watched`] integrator.
impl<W: AttemptObserver> AttemptObserver for &RefCell<W> {
    fn failed(&mut self, t: f64, h: f64, error: &SolverError) {
        self.borrow_mut().failed(t, h, error);
    }

    fn reverted(&mut self, t: f64) {
        self.borrow_mut().reverted(t);
    }
}

/// An integrator that reports every failed attempt and every revert to an [`AttemptObserver`]
/// and is otherwise `inner` itself — for exact rejection logs even when [`simulate`] gives up,
/// which counts rejections only.
pub struct Watched<'a, I: ?Sized, W> {
    inner: &'a mut I,
    watcher: W,
}

impl<'a, I: Integrator + ?Sized, W: AttemptObserver> Watched<'a, I, W> {
    /// Watches `inner` with `watcher`.
    pub fn new(inner: &'a mut I, watcher: W) -> Self {
        Self { inner, watcher }
    }

    /// The observer.
    pub fn watcher(&self) -> &W {
        &self.watcher
    }
}

impl<I: Integrator + ?Sized, W: AttemptObserver> Integrator for Watched<'_, I, W> {
    fn initialize(
        &mut self,
        system: &mut dyn SecondOrderSystem,
        t0: f64,
        q0: &[f64],
        v0: &[f64],
    ) -> Result<StepStats, SolverError> {
        self.inner.initialize(system, t0, q0, v0)
    }

    fn step(&mut self, system: &mut dyn SecondOrderSystem, h: f64) -> Result<StepStats, SolverError> {
        let t = self.inner.time();
        let r = self.inner.step(system, h);
        if let Err(e) = &r {
            self.watcher.failed(t, h, e);
        }
        r
    }

    fn time(&self) -> f64 {
        self.inner.time()
    }

    fn position(&self) -> &[f64] {
        self.inner.position()
    }

    fn velocity(&self) -> &[f64] {
        self.inner.velocity()
    }

    fn acceleration(&self) -> &[f64] {
        self.inner.acceleration()
    }

    fn counters(&self) -> Counters {
        self.inner.counters()
    }

    fn revert(&mut self) -> bool {
        let r = self.inner.revert();
        if r {
            self.watcher.reverted(self.inner.time());
        }
        r
    }

    fn iteration_coefficients(&self, h: f64) -> Option<IterationCoefficients> {
        self.inner.iteration_coefficients(h)
    }
}
