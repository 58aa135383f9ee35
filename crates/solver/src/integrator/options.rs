//! Options of the implicit integrators: the Newton strategy and tolerances, and the
//! generalized-α parameters from the spectral radius at infinity.

use crate::iteration_solver::FactorizationMethod;
use crate::linear::FactorizationKind;
use crate::SolverError;

/// How the Newton iteration uses the iteration matrix.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum NewtonStrategy {
    /// Fresh tangent and factorization every iteration.
    Full,
    /// Keep the factorization across iterations and steps (see the [module docs](super)).
    Modified {
        /// Refresh when ‖Δq_i‖/‖Δq_{i−1}‖ exceeds this (default 0.5).
        contraction_limit: f64,
        /// Refresh after this many iterations on one factorization (default 8).
        refresh_after: usize,
    },
}

impl NewtonStrategy {
    /// Modified Newton with the default refresh rules.
    pub const MODIFIED: Self = Self::Modified { contraction_limit: 0.5, refresh_after: 8 };
}

/// Residual growth over one update that triggers backtracking ([`NewtonOptions::max_backtracks`]).
/// Above 1 because a Newton iteration whose tangent is not exact (the energy-conserving form's
/// rank-one term) may raise the residual a little on its way to convergence; a jump by this factor
/// means the update was thrown off.
pub const BACKTRACK_GROWTH: f64 = 10.0;

/// Newton options of the implicit integrators.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NewtonOptions {
    /// Full (default) or modified Newton.
    pub strategy: NewtonStrategy,
    /// Iteration limit per step attempt (default 25).
    pub max_iterations: usize,
    /// Tolerance on ‖Δq_i / s_i‖∞ (default 1e-10).
    pub increment_tolerance: f64,
    /// Tolerance on the scaled residual (default 1e-10).
    pub residual_tolerance: f64,
    /// Reject the attempt when the scaled residual exceeds this factor times the first residual
    /// of the attempt (default 1e6).
    pub divergence_factor: f64,
    /// Factorization of the iteration matrix (default [`FactorizationMethod::Cholesky`]: LLᵀ of
    /// the symmetric part, LU where it is not positive definite).
    pub method: FactorizationMethod,
    /// LU variant for [`FactorizationMethod::Lu`] and the fallback (default
    /// [`FactorizationKind::Auto`]).
    pub factorization: FactorizationKind,
    /// Backtracking on the residual (default 8): when a Newton update raises the scaled residual
    /// more than [`BACKTRACK_GROWTH`]-fold above the previous iterate's (or makes it non-finite),
    /// the update is halved and the state re-evaluated, up to this many times per update; 0 takes
    /// every full update. Each halving costs one evaluation and counts against `max_iterations`.
    /// Applies to [`NewtonStrategy::Full`]; modified Newton refreshes its tangent instead.
    pub max_backtracks: usize,
    /// Anderson acceleration of modified Newton (default 4): each iteration mixes its increment
    /// with those of the last this many iterations on the same factorization (`anderson.rs`),
    /// so a held factorization keeps converging fast while the tangent drifts; 0 takes the plain
    /// increments. Ignored by [`NewtonStrategy::Full`].
    pub anderson_depth: usize,
    /// Corotate modified Newton's held factorization to each iterate (default `true`) when the
    /// system describes groups that turn together ([`SecondOrderSystem::corotation`]; the
    /// module [`crate::corotation`] says why). It changes the iteration matrix only, not the
    /// converged answer. Ignored by [`NewtonStrategy::Full`] and by the mean-value balance.
    ///
    /// [`SecondOrderSystem::corotation`]: crate::SecondOrderSystem::corotation
    pub corotate: bool,
}

impl Default for NewtonOptions {
    fn default() -> Self {
        Self {
            strategy: NewtonStrategy::Full,
            max_iterations: 25,
            increment_tolerance: 1e-10,
            residual_tolerance: 1e-10,
            divergence_factor: 1e6,
            method: FactorizationMethod::Cholesky,
            factorization: FactorizationKind::Auto,
            max_backtracks: 8,
            anderson_depth: 4,
            corotate: true,
        }
    }
}

impl NewtonOptions {
    pub(crate) fn validate(&self) -> Result<(), SolverError> {
        let pos = |name, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(SolverError::InvalidParameter { name, value: v, reason: "must be finite and positive" })
            }
        };
        pos("increment_tolerance", self.increment_tolerance)?;
        pos("residual_tolerance", self.residual_tolerance)?;
        if self.divergence_factor.is_nan() || self.divergence_factor <= 1.0 {
            return Err(SolverError::InvalidParameter {
                name: "divergence_factor",
                value: self.divergence_factor,
                reason: "must exceed 1",
            });
        }
        if self.max_iterations == 0 {
            return Err(SolverError::InvalidParameter { name: "max_iterations", value: 0.0, reason: "must be ≥ 1" });
        }
        if self.anderson_depth > super::anderson::MAX_DEPTH {
            return Err(SolverError::InvalidParameter {
                name: "anderson_depth",
                value: self.anderson_depth as f64,
                reason: "must be at most 8",
            });
        }
        if let NewtonStrategy::Modified { contraction_limit, refresh_after } = self.strategy {
            if !(contraction_limit > 0.0 && contraction_limit < 1.0) {
                return Err(SolverError::InvalidParameter {
                    name: "contraction_limit",
                    value: contraction_limit,
                    reason: "must lie in (0, 1)",
                });
            }
            if refresh_after == 0 {
                return Err(SolverError::InvalidParameter {
                    name: "refresh_after", value: 0.0, reason: "must be ≥ 1"
                });
            }
        }
        Ok(())
    }
}

/// Generalized-α parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AlphaParameters {
    /// α_m.
    pub alpha_m: f64,
    /// α_f.
    pub alpha_f: f64,
    /// γ.
    pub gamma: f64,
    /// β.
    pub beta: f64,
}

impl AlphaParameters {
    /// Chung–Hulbert parameters for spectral radius at infinity `rho_inf` ∈ [0, 1].
    pub fn from_rho_inf(rho_inf: f64) -> Result<Self, SolverError> {
        if !(0.0..=1.0).contains(&rho_inf) {
            return Err(SolverError::InvalidParameter {
                name: "rho_inf",
                value: rho_inf,
                reason: "must lie in [0, 1]",
            });
        }
        let alpha_m = (2.0 * rho_inf - 1.0) / (rho_inf + 1.0);
        let alpha_f = rho_inf / (rho_inf + 1.0);
        let gamma = 0.5 - alpha_m + alpha_f;
        let beta = 0.25 * (1.0 - alpha_m + alpha_f).powi(2);
        Ok(Self { alpha_m, alpha_f, gamma, beta })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parameter_table_matches_design_note() {
        let table = [
            (1.0, 0.5, 0.5, 0.5, 0.25),
            (0.9, 0.421053, 0.473684, 0.552632, 0.277008),
            (0.8, 0.333333, 0.444444, 0.611111, 0.308642),
            (0.5, 0.0, 0.333333, 0.833333, 0.444444),
            (0.0, -1.0, 0.0, 1.5, 1.0),
        ];
        for (r, am, af, g, b) in table {
            let p = AlphaParameters::from_rho_inf(r).unwrap();
            assert!((p.alpha_m - am).abs() < 1e-6 && (p.alpha_f - af).abs() < 1e-6);
            assert!((p.gamma - g).abs() < 1e-6 && (p.beta - b).abs() < 1e-6);
        }
        assert!(AlphaParameters::from_rho_inf(1.5).is_err());
        assert!(AlphaParameters::from_rho_inf(f64::NAN).is_err());
    }
}
