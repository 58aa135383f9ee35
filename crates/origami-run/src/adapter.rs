//! The assembled system as the solver sees it, with its evaluation count and time.
//!
//! It is [`ancf_assembly::Assembled`] over a shared borrow of the [`System`], so that the recorder
//! can evaluate energies of the same system on its own thread while the driver holds this adapter
//! mutably, plus the counters the run summary reports.

use ancf_assembly::{Assembled, System};
use solver::{Evaluation, Pattern, Request, SecondOrderSystem, SystemError};
use std::time::{Duration, Instant};

/// A borrowed [`System`] with its own workspace ([`Assembled`] over `&System`), stepping through
/// the solver's trait, with every evaluation counted and timed.
pub struct Timed<'a> {
    inner: Assembled<&'a System>,
    /// System evaluations so far (residuals, tangents and potentials).
    pub evaluations: usize,
    /// Wall time spent in them.
    pub evaluate_time: Duration,
}

impl<'a> Timed<'a> {
    /// Wrap a system (with a fresh workspace).
    pub fn new(system: &'a System) -> Self {
        Timed { inner: Assembled::new(system), evaluations: 0, evaluate_time: Duration::ZERO }
    }

    fn timed<T>(&mut self, f: impl FnOnce(&mut Assembled<&'a System>) -> T) -> T {
        let start = Instant::now();
        let r = f(&mut self.inner);
        self.evaluations += 1;
        self.evaluate_time += start.elapsed();
        r
    }
}

impl SecondOrderSystem for Timed<'_> {
    fn dof(&self) -> usize {
        self.inner.dof()
    }
    fn pattern(&self) -> Pattern<'_> {
        self.inner.pattern()
    }
    fn mass(&self) -> &[f64] {
        self.inner.mass()
    }
    fn evaluate(
        &mut self,
        q: &[f64],
        v: &[f64],
        t: f64,
        request: Request,
        out: &mut Evaluation,
    ) -> Result<(), SystemError> {
        self.timed(|s| s.evaluate(q, v, t, request, out))
    }
    fn potential(&mut self, q: &[f64], force: &mut [f64]) -> Result<Option<f64>, SystemError> {
        self.timed(|s| s.potential(q, force))
    }
    fn accept_step(&mut self, q: &[f64], v: &[f64], t: f64) {
        // Not an evaluation: the crease turn counts only (no force, not counted or timed).
        self.inner.accept_step(q, v, t);
    }
    fn dof_scale(&self, dof: usize) -> f64 {
        self.inner.dof_scale(dof)
    }
    fn corotation(&self) -> Option<solver::corotation::Corotation> {
        self.inner.corotation()
    }
    fn describe_dof(&self, dof: usize) -> String {
        self.inner.describe_dof(dof)
    }
}
