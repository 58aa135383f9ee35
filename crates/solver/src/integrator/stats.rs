//! What a step and a run of the integrators cost: per-step statistics, the residual history,
//! cumulative work counters and the wall-time split.

use std::time::Duration;

#[cfg(doc)]
use super::{simulate, IterationSolver};
#[cfg(doc)]
use crate::SecondOrderSystem;

/// Number of residual norms kept per step in [`StepStats::residuals`].
pub const RESIDUAL_HISTORY_LEN: usize = 32;

/// The scaled residual norms of a step's Newton iterations (first [`RESIDUAL_HISTORY_LEN`]);
/// fixed capacity so that statistics never allocate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ResidualHistory {
    values: [f64; RESIDUAL_HISTORY_LEN],
    len: usize,
}

impl Default for ResidualHistory {
    fn default() -> Self {
        Self { values: [0.0; RESIDUAL_HISTORY_LEN], len: 0 }
    }
}

impl ResidualHistory {
    /// Recorded values, one per Newton iteration.
    pub fn as_slice(&self) -> &[f64] {
        &self.values[..self.len]
    }
    /// Appends a value (ignored once full).
    pub fn push(&mut self, value: f64) {
        if self.len < RESIDUAL_HISTORY_LEN {
            self.values[self.len] = value;
            self.len += 1;
        }
    }
    /// Forgets all values.
    pub fn clear(&mut self) {
        self.len = 0;
    }
}

/// Wall time spent in the three expensive phases.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Timing {
    /// In [`SecondOrderSystem::evaluate`].
    pub evaluate: Duration,
    /// In numeric LU factorizations (including forming the iteration matrix).
    pub factorize: Duration,
    /// In LU solves.
    pub solve: Duration,
}

impl std::ops::AddAssign for Timing {
    fn add_assign(&mut self, rhs: Self) {
        self.evaluate += rhs.evaluate;
        self.factorize += rhs.factorize;
        self.solve += rhs.solve;
    }
}

/// Statistics of one accepted step (or of the initialization).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepStats {
    /// Time at the end of the step.
    pub time: f64,
    /// Step size used.
    pub step_size: f64,
    /// Newton iterations (= linear solves of the iteration).
    pub newton_iterations: usize,
    /// System evaluations.
    pub evaluations: usize,
    /// Of which with tangents.
    pub tangent_evaluations: usize,
    /// Numeric factorizations.
    pub factorizations: usize,
    /// Rejected attempts before this step was accepted (set by [`simulate`]).
    pub rejected_attempts: usize,
    /// Final scaled residual norm.
    pub residual: f64,
    /// Final scaled increment norm.
    pub increment: f64,
    /// Local error estimate `‖(β − 1/6) h² (a_{n+1} − a_n) / s‖∞` of the positions (see the
    /// [module docs](super)).
    pub error_estimate: f64,
    /// Scaled residual norm of every iteration.
    pub residuals: ResidualHistory,
    /// Time split of this step (accepted attempt only).
    pub timing: Timing,
}

/// Cumulative work counters of an integrator, including failed attempts.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Counters {
    /// Newton iterations.
    pub newton_iterations: usize,
    /// System evaluations.
    pub evaluations: usize,
    /// Numeric factorizations.
    pub factorizations: usize,
    /// Linear solves.
    pub solves: usize,
    /// Step attempts on which modified Newton stalled (iteration limit or divergence) and full
    /// Newton was tried instead.
    pub full_newton_fallbacks: usize,
    /// Factorizations of the iteration matrix redone as Bunch–Kaufman LBLᵀ because its symmetric
    /// part was not positive definite ([`IterationSolver`]).
    pub lblt_fallbacks: usize,
    /// Factorizations of the iteration matrix redone as LU: far from symmetric, or an LBLᵀ with a
    /// zero pivot ([`IterationSolver`]).
    pub lu_fallbacks: usize,
    /// Time split.
    pub timing: Timing,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn residual_history_is_bounded() {
        let mut h = ResidualHistory::default();
        for i in 0..100 {
            h.push(i as f64);
        }
        assert_eq!(h.as_slice().len(), RESIDUAL_HISTORY_LEN);
    }
}
