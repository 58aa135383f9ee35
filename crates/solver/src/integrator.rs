//! Implicit time integration of `M q̈ = Q(q, q̇, t)` with constant M.
//!
//! # Equations as implemented
//!
//! All schemes share the Newmark relations (design note §7.2), written for an *algorithmic*
//! acceleration `a`:
//!
//! ```text
//!     q_{n+1} = q_n + h q̇_n + h² [ (½ − β) a_n + β a_{n+1} ]
//!     q̇_{n+1} = q̇_n + h [ (1 − γ) a_n + γ a_{n+1} ]
//! ```
//!
//! The unknown of the Newton iteration is `q_{n+1}`; `a_{n+1}` and `q̇_{n+1}` follow from it,
//! with `∂a_{n+1}/∂q_{n+1} = 1/(β h²)` and `∂q̇_{n+1}/∂q_{n+1} = γ/(β h)`.
//!
//! * **Newmark** ([`Newmark`]): `a = q̈` and the balance `M a_{n+1} = Q(q_{n+1}, q̇_{n+1}, t_{n+1})`.
//!   Average acceleration (trapezoidal rule) β = ¼, γ = ½ is the default: second order, no
//!   dissipation. γ > ½ dissipates but is first order.
//! * **Energy-conserving and energy-decaying mean-value schemes** ([`Newmark::energy_conserving`],
//!   [`Newmark::energy_decaying`]): `Δq = h [(½ − α) q̇_n + (½ + α) q̇_{n+1}]` (α = 0: the Newmark
//!   average-acceleration kinematics) and the balance in mean-value form
//!   `M (q̇_{n+1} − q̇_n)/h = ½ (Q_n + Q_{n+1}) + μ M Δq`, μ the discrete-gradient multiplier that
//!   makes the conservative force do exactly the work `−ΔV` of the step (uses
//!   [`SecondOrderSystem::potential`]); `a` is the step's mean acceleration. These do not follow the
//!   Newmark relations below: their iteration matrix is `S = 2M/(h²(½+α)) + C/(h(½+α)) + K − 2μM`
//!   with the Jacobian factor `½`, plus a rank-one term (see [`Newmark::energy_conserving`]).
//! * **Generalized-α, Arnold–Brüls form** ([`GeneralizedAlpha`] with
//!   [`GeneralizedAlphaForm::ArnoldBruls`], the default): the physical acceleration `q̈` satisfies
//!   the equation of motion exactly at the physical state,
//!   `M q̈_{n+1} = Q(q_{n+1}, q̇_{n+1}, t_{n+1})`, and `a` is the auxiliary variable of
//!   `(1 − α_m) a_{n+1} + α_m a_n = (1 − α_f) q̈_{n+1} + α_f q̈_n` (design note §7.3), so
//!   `q̈_{n+1} = [(1 − α_m) a_{n+1} + α_m a_n − α_f q̈_n] / (1 − α_f)`.
//!   Forces are evaluated only at physical states (clean accelerations and reactions for
//!   post-processing, the form that extends to constraints and Lie groups) — the reason it is
//!   the default, as recommended by design note §7.3/§7.7.
//! * **Generalized-α, Chung–Hulbert form** ([`GeneralizedAlphaForm::ChungHulbert`]; the balance
//!   equation of Chung & Hulbert 1993 with the state interpolated): `a` is the acceleration and
//!   `M [(1 − α_m) a_{n+1} + α_m a_n] = Q(q_{n+1−α_f}, q̇_{n+1−α_f}, t_{n+1−α_f})` with
//!   `(·)_{n+1−α_f} = (1 − α_f)(·)_{n+1} + α_f (·)_n`. This is the form of the design note's
//!   reference script and reproduces its T21 error table exactly; it is kept for that reason.
//!
//! Parameters from the spectral radius at infinity ρ∞ ∈ [0, 1] (Chung & Hulbert 1993, Eqs. (17) and
//! (25); design note §7.3 table):
//! `α_m = (2ρ∞ − 1)/(ρ∞ + 1)`, `α_f = ρ∞/(ρ∞ + 1)`, `γ = ½ − α_m + α_f`, `β = ¼ (1 − α_m + α_f)²`.
//! ρ∞ = 1 is the trapezoidal rule, ρ∞ = 0 annihilates the highest frequencies in one step.
//!
//! ## Residual and iteration matrix
//!
//! With `w = c₁ a_{n+1} + c₂ a_n + c₃ q̈_n` — `(c₁, c₂, c₃) = (1, 0, 0)` for Newmark,
//! `(1 − α_m, α_m, 0)` for Chung–Hulbert and `((1 − α_m), α_m, −α_f)/(1 − α_f)` for Arnold–Brüls —
//! and the evaluation point shifted by `α_e = α_f` (Chung–Hulbert) or `α_e = 0` (otherwise), the
//! residual is `R = M w − Q(q_e, q̇_e, t_e)`. Its Jacobian with respect to `q_{n+1}` is
//! `(1 − α_e) S` with the iteration matrix (design note §7.4)
//!
//! ```text
//!     S = m M + d C + K,   m = c₁ / ((1 − α_e) β h²),   d = γ / (β h)
//! ```
//!
//! — for both generalized-α forms `m = (1 − α_m)/(β h² (1 − α_f))`, the same matrix. Newton
//! solves `S Δq = −R / (1 − α_e)` and updates `q_{n+1} += Δq`; the predictor is
//! `a_{n+1} = a_n`, i.e. `q_{n+1} = q_n + h q̇_n + ½ h² a_n`.
//!
//! ## Convergence test
//!
//! A step has converged when **both**
//!
//! * the scaled increment `‖Δq_i / s_i‖∞ ≤ increment_tolerance` (default 1e-10), with `s_i`
//!   the system's [`dof_scale`](crate::SecondOrderSystem::dof_scale), and
//! * the scaled residual `‖R_i / ((1 − α_e) D_i s_i)‖∞ ≤ residual_tolerance` (default 1e-10),
//!   `D_i = max(m M_ii, κ |S_ii|)`, `κ = min(1, 100 ε / residual_tolerance)`,
//!
//! hold, the residual being that of the iterate from which `Δq` was computed. For mass-dominated
//! DOFs (`D_i = m M_ii`) this is the note's `R · β h² / (1 − α_m)` (× (1 − α_f) for the
//! generalized-α forms) divided by the diagonal mass: the increment the mass term alone would
//! produce, in units of the DOF scale. On a stiff DOF (Ω = ωh ≫ 1, e.g. membrane modes with
//! Ω ≈ 4·10³) that is Ω² times the error itself, so the test asks for stiff errors of
//! `tol/Ω²`: their elastic energy stays negligible, which an increment test (or a Jacobi estimate
//! `R_i/|S_ii|`) does not ensure — modified Newton, converging linearly, would stop with stiff
//! errors of `tol · s_i` (docs/solver.md: 5.7 % error on a stiff rotating link). `κ |S_ii|` takes
//! over only where `Ω² > tol / (100 ε)`, keeping the test's rounding floor (`ε |S_ii| s_i` in an
//! internal force) a hundred times below the tolerance. With modified Newton `S_ii` is that of
//! the held factorization.
//!
//! No tangent is formed only to confirm convergence: when a fresh-tangent update predicts that
//! the next one is below the increment tolerance (`‖Δq_i‖ · ‖Δq_i‖/‖Δq_{i−1}‖ ≤ tol`, which
//! overestimates a superlinear iteration's next increment), the next iteration evaluates the
//! residual only and solves with the held factorization. If that iteration does not converge,
//! the one after it takes a fresh tangent again.
//!
//! ## Newton strategies
//!
//! * [`NewtonStrategy::Full`]: tangent evaluation and factorization of S at every iteration.
//! * [`NewtonStrategy::Modified`]: the factorization is kept across iterations and steps and
//!   refreshed (tangent evaluation + factorization) when the contraction rate
//!   `‖Δq_i‖/‖Δq_{i−1}‖` exceeds `contraction_limit` (default 0.5), after `refresh_after`
//!   iterations on the same factorization (default 8), when the step size changes, at the first
//!   iteration of a retried step, and at the start. (A rule that refreshed as soon as the observed
//!   rate predicted more iterations than the budget left refreshed at almost every step of the
//!   Miura-ori — 1002 factorizations in 1059 iterations against 38 — and cost twice the time: an
//!   iteration on a held factorization costs one residual, a refresh a tangent and a
//!   factorization.) When modified Newton stalls (iteration limit
//!   or divergence), the attempt is repeated with full Newton before the driver halves the step
//!   ([`Counters::full_newton_fallbacks`]).
//!
//! ## Residual backtracking
//!
//! When an update raises the scaled residual more than [`BACKTRACK_GROWTH`]-fold (10×) above
//! that of the iterate it came from, or makes it non-finite, it is halved —
//! `q_{n+1} = q_k + λ Δq_k`, λ = ½, ¼, … — and the state re-evaluated, at most
//! [`NewtonOptions::max_backtracks`] times (default 8) per update; if no halving brings the
//! residual under that bound, Newton goes on from the last one. Converging iterations are not
//! touched; the cases it rescues are updates thrown far off by a nearly singular S, such as a
//! 2 µm sheet (membrane/bending ratio 1e8) that wrinkles under its payload. Each halving costs one evaluation (with a tangent) and counts
//! against `max_iterations`. Full Newton only: modified Newton answers a thrown-off update with a
//! fresh tangent (its contraction test), which is what a stale factorization needs — on the
//! undamped energy-conserving soft pendulum, backtracking its updates cost 18 % more evaluations
//! and 40 % more wall time for the same rejected steps.
//!
//! ## Failure, rejection, retry
//!
//! A step fails ([`SolverError::StepFailed`]) on non-finite values, a singular iteration matrix,
//! a residual above `divergence_factor` × the first residual of the step, increments growing for
//! three consecutive fresh-tangent iterations, or the iteration limit. The integrator's state is
//! left at `t_n`, so the [`simulate`] driver halves the step and retries (at most
//! `max_halvings` times in a row), then grows it back by doubling after `growth_after`
//! consecutive successes.
//!
//! ## Step-size control
//!
//! Every accepted step reports the local error estimate of the positions (Zienkiewicz & Xie
//! 1991 for the Newmark family): `err = ‖(β − 1/6) h² (a_{n+1} − a_n) / s‖∞`, O(h³). With
//! [`DriverOptions::adaptive`] the driver uses it to choose the next step
//! (`h ← h·clamp(0.9 (tol/err)^{1/3}, 0.2, 2)`) and rejects (reverts) steps with `err > tol`.
//!
//! ## Start
//!
//! [`Integrator::initialize`] solves `M q̈₀ = Q(q₀, q̇₀, t₀)` (one factorization of M) and sets
//! `a₀ = q̈₀` (design note §7.5: an inconsistent `a₀ = 0` costs accuracy).

use std::ops::ControlFlow;
use std::time::{Duration, Instant};

use crate::iteration_solver::{FactorizationMethod, IterationSolver};
use crate::linear::{iteration_matrix, FactorizationKind, IterationCoefficients};
use crate::{csc_matvec, Evaluation, NewtonFailure, Request, SecondOrderSystem, SolverError, SparseMass, SystemLayout};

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
    /// [module docs](self)).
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
    /// Factorizations of the iteration matrix redone as LU because it was not positive definite
    /// ([`IterationSolver`]).
    pub lu_fallbacks: usize,
    /// Time split.
    pub timing: Timing,
}

/// One step of a time integrator for a [`SecondOrderSystem`].
///
/// A failed [`step`](Integrator::step) must leave the state at `t_n` so that the caller can
/// retry with a smaller step. Implementing it for a new scheme takes the initial state, the
/// step and four accessors; for example an explicit symplectic Euler for a system with diagonal
/// mass matrix:
///
/// ```
/// use solver::integrator::{Integrator, StepStats};
/// use solver::{Evaluation, Request, SecondOrderSystem, SolverError};
///
/// struct SymplecticEuler { t: f64, q: Vec<f64>, v: Vec<f64>, a: Vec<f64>, eval: Evaluation }
///
/// impl SymplecticEuler {
///     fn accel(&mut self, sys: &mut dyn SecondOrderSystem, t: f64) -> Result<(), SolverError> {
///         sys.evaluate(&self.q, &self.v, t, Request { tangent: false }, &mut self.eval)
///             .map_err(|source| SolverError::Evaluation { time: t, source })?;
///         let (p, m) = (sys.pattern(), sys.mass());
///         for j in 0..self.q.len() {
///             let k = (p.col_ptr[j]..p.col_ptr[j + 1]).find(|&k| p.row_idx[k] == j).unwrap();
///             self.a[j] = self.eval.force[j] / m[k];
///         }
///         Ok(())
///     }
/// }
///
/// impl Integrator for SymplecticEuler {
///     fn initialize(&mut self, sys: &mut dyn SecondOrderSystem, t0: f64, q0: &[f64], v0: &[f64])
///         -> Result<StepStats, SolverError> {
///         (self.t, self.q, self.v) = (t0, q0.to_vec(), v0.to_vec());
///         self.accel(sys, t0)?;
///         Ok(StepStats { time: t0, evaluations: 1, ..Default::default() })
///     }
///     fn step(&mut self, sys: &mut dyn SecondOrderSystem, h: f64) -> Result<StepStats, SolverError> {
///         for i in 0..self.q.len() { self.v[i] += h * self.a[i]; self.q[i] += h * self.v[i]; }
///         self.t += h;
///         self.accel(sys, self.t)?;
///         Ok(StepStats { time: self.t, step_size: h, evaluations: 1, ..Default::default() })
///     }
///     fn time(&self) -> f64 { self.t }
///     fn position(&self) -> &[f64] { &self.q }
///     fn velocity(&self) -> &[f64] { &self.v }
///     fn acceleration(&self) -> &[f64] { &self.a }
/// }
///
/// // A unit oscillator q̈ = −q.
/// struct Osc;
/// impl SecondOrderSystem for Osc {
///     fn dof(&self) -> usize { 1 }
///     fn pattern(&self) -> solver::Pattern<'_> { solver::Pattern { col_ptr: &[0, 1], row_idx: &[0] } }
///     fn mass(&self) -> &[f64] { &[1.0] }
///     fn evaluate(&mut self, q: &[f64], _v: &[f64], _t: f64, _r: Request, out: &mut Evaluation)
///         -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
///         out.force[0] = -q[0];
///         out.stiffness[0] = 1.0;
///         out.damping[0] = 0.0;
///         Ok(())
///     }
/// }
///
/// let mut int = SymplecticEuler { t: 0.0, q: vec![], v: vec![], a: vec![0.0], eval: Evaluation::new(1, 1) };
/// int.initialize(&mut Osc, 0.0, &[1.0], &[0.0]).unwrap();
/// for _ in 0..1000 { int.step(&mut Osc, 1e-3).unwrap(); }
/// assert!((int.position()[0] - 1f64.cos()).abs() < 1e-3);
/// ```
pub trait Integrator {
    /// Sets the initial state and computes a consistent initial acceleration.
    fn initialize(
        &mut self,
        system: &mut dyn SecondOrderSystem,
        t0: f64,
        q0: &[f64],
        v0: &[f64],
    ) -> Result<StepStats, SolverError>;
    /// Advances the state by one step of size `h`. On error the state stays at `t_n`.
    fn step(&mut self, system: &mut dyn SecondOrderSystem, h: f64) -> Result<StepStats, SolverError>;
    /// Current time.
    fn time(&self) -> f64;
    /// Current positions q.
    fn position(&self) -> &[f64];
    /// Current velocities q̇.
    fn velocity(&self) -> &[f64];
    /// Current (physical) accelerations q̈.
    fn acceleration(&self) -> &[f64];
    /// Cumulative work counters including failed attempts (default: none kept).
    fn counters(&self) -> Counters {
        Counters::default()
    }
    /// Undoes the last accepted step (used by adaptive step control to reject a step whose error
    /// estimate is too large). Returns `false` if not supported or nothing to undo (default).
    fn revert(&mut self) -> bool {
        false
    }
    /// Coefficients of the iteration matrix `S = c_M M + c_C C + c_K K` that a step of size `h`
    /// factorizes, for an implicit scheme (`None` for an explicit one, the default). A condition
    /// estimate or a preconditioner built outside the integrator asks this rather than
    /// re-deriving the scheme's formulas.
    fn iteration_coefficients(&self, h: f64) -> Option<IterationCoefficients> {
        let _ = h;
        None
    }
}

/// How the Newton iteration uses the iteration matrix.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum NewtonStrategy {
    /// Fresh tangent and factorization every iteration.
    Full,
    /// Keep the factorization across iterations and steps (see the [module docs](self)).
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
        }
    }
}

impl NewtonOptions {
    fn validate(&self) -> Result<(), SolverError> {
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

/// Which generalized-α formulation (see the [module docs](self)).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub enum GeneralizedAlphaForm {
    /// Balance at physical states, auxiliary acceleration (default).
    #[default]
    ArnoldBruls,
    /// Balance at shifted states `n+1−α_f`.
    ChungHulbert,
}

#[derive(Clone, Copy, Debug)]
struct Scheme {
    beta: f64,
    gamma: f64,
    /// c₁, c₂, c₃ of w = c₁ a_{n+1} + c₂ a_n + c₃ q̈_n.
    c: [f64; 3],
    /// α_e: evaluation shift.
    alpha_e: f64,
    /// Whether q̈ is distinct from a (Arnold–Brüls).
    separate_acc: bool,
    /// Energy-conserving mean-value form: the balance is `M (q̇_{n+1} − q̇_n)/h = ½ (Q_n + Q_{n+1}) +
    /// μ M Δq` with `Δq = h [(½ − α) q̇_n + (½ + α) q̇_{n+1}]` (see [`Newmark::energy_conserving`],
    /// [`Newmark::energy_decaying`]); `a` is the step's mean acceleration. With it, `α_e = ½` is the
    /// Jacobian factor only: nothing is evaluated at a shifted state.
    mean_value: bool,
    /// α of the mean-value form (0: conserving; > 0: the energy decays by α ‖Δq̇‖²_M per step).
    dissipation: f64,
}

/// The shared Newmark-family implementation.
#[derive(Debug)]
struct Core {
    scheme: Scheme,
    options: NewtonOptions,
    /// The system's constant mass matrix, taken at construction (trait contract: `M` constant).
    mass: SparseMass,
    layout: SystemLayout,
    lu: IterationSolver,
    s_values: Vec<f64>,
    eval: Evaluation,
    initialized: bool,
    t: f64,
    q: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
    acc: Vec<f64>,
    q1: Vec<f64>,
    v1: Vec<f64>,
    a1: Vec<f64>,
    acc1: Vec<f64>,
    qe: Vec<f64>,
    ve: Vec<f64>,
    w: Vec<f64>,
    r: Vec<f64>,
    dq: Vec<f64>,
    /// 1 / ((1 − α_e) max(m M_ii, |S_ii|) s_i): residual scaling.
    res_diag: Vec<f64>,
    /// Step size the held factorization of S belongs to.
    factor_h: Option<f64>,
    /// Time before the last accepted step, while that step can still be reverted.
    t_prev: Option<f64>,
    counters: Counters,
    /// Mean-value form only: `Q_n`, conservative force `Q_c(q_n)`, potential `V(q_n)` of the start
    /// of the step, and the same at the trial state (swapped in on acceptance).
    mean: Option<MeanValue>,
}

/// The start-of-step data of the energy-conserving mean-value form.
#[derive(Debug)]
struct MeanValue {
    /// Whether `force`, `conservative`, `potential` belong to the current state.
    ready: bool,
    force: Vec<f64>,
    conservative: Vec<f64>,
    potential: f64,
    force1: Vec<f64>,
    conservative1: Vec<f64>,
    potential1: f64,
    /// `u = M Δq`.
    m_dq: Vec<f64>,
    /// `∇μ` with respect to `q_{n+1}` (valid when `mu != 0`).
    grad_mu: Vec<f64>,
    /// `S⁻¹ u` (Sherman–Morrison scratch).
    s_inv_u: Vec<f64>,
    /// Discrete-gradient multiplier μ of the last iteration.
    mu: f64,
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

/// Failure details gathered inside the Newton loop.
struct Fail {
    reason: NewtonFailure,
    iterations: usize,
    residual: f64,
    increment: f64,
    worst: usize,
}

enum StepError {
    Newton(Fail),
    Other(SolverError),
}

impl Core {
    fn new(system: &dyn SecondOrderSystem, scheme: Scheme, options: NewtonOptions) -> Result<Self, SolverError> {
        options.validate()?;
        let layout = SystemLayout::new(system, true)?;
        let (n, nnz) = (layout.dof, layout.nnz);
        let lu = IterationSolver::new(n, system.pattern(), options.method, options.factorization)?;
        let z = || vec![0.0; n];
        Ok(Self {
            scheme,
            options,
            mass: SparseMass::new(layout.pattern(), system.mass()),
            layout,
            lu,
            s_values: vec![0.0; nnz],
            eval: Evaluation::new(n, nnz),
            initialized: false,
            t: 0.0,
            q: z(),
            v: z(),
            a: z(),
            acc: z(),
            q1: z(),
            v1: z(),
            a1: z(),
            acc1: z(),
            qe: z(),
            ve: z(),
            w: z(),
            r: z(),
            dq: z(),
            res_diag: z(),
            factor_h: None,
            t_prev: None,
            counters: Counters::default(),
            mean: scheme.mean_value.then(|| MeanValue {
                ready: false,
                force: z(),
                conservative: z(),
                potential: 0.0,
                force1: z(),
                conservative1: z(),
                potential1: 0.0,
                m_dq: z(),
                grad_mu: z(),
                s_inv_u: z(),
                mu: 0.0,
            }),
        })
    }

    fn set_state(&mut self, t: f64, q: &[f64], v: &[f64], acc: &[f64], a: Option<&[f64]>) -> Result<(), SolverError> {
        let n = self.layout.dof;
        if !t.is_finite() {
            return Err(SolverError::InvalidParameter { name: "t0", value: t, reason: "must be finite" });
        }
        check_len("q0", q, n)?;
        check_len("v0", v, n)?;
        check_len("a0", acc, n)?;
        if let Some(a) = a {
            check_len("algorithmic acceleration", a, n)?;
        }
        self.t = t;
        self.q.copy_from_slice(q);
        self.v.copy_from_slice(v);
        self.acc.copy_from_slice(acc);
        self.a.copy_from_slice(a.unwrap_or(acc));
        self.initialized = true;
        self.t_prev = None;
        if let Some(m) = &mut self.mean {
            m.ready = false;
        }
        Ok(())
    }

    fn evaluate(
        &mut self,
        system: &mut dyn SecondOrderSystem,
        which: Which,
        t: f64,
        tangent: bool,
        stats: &mut StepStats,
    ) -> Result<(), SolverError> {
        let start = Instant::now();
        let (q, v) = match which {
            Which::Current => (&self.q, &self.v),
            Which::Trial => (&self.q1, &self.v1),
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
        self.q.copy_from_slice(q0);
        self.v.copy_from_slice(v0);
        let mut stats = StepStats { time: t0, ..Default::default() };
        self.evaluate(system, Which::Current, t0, false, &mut stats)?;
        // M q̈₀ = Q(q₀, q̇₀, t₀): one factorization of M.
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
        self.acc.copy_from_slice(&self.eval.force);
        let sres = self.lu.solve_in_place(&mut self.acc);
        self.counters.solves += 1;
        let dt = start.elapsed();
        stats.timing.solve += dt;
        self.counters.timing.solve += dt;
        sres?;
        self.a.copy_from_slice(&self.acc);
        if self.mean.is_some() {
            self.mean_start(system, t0, &mut stats, false)?;
        }
        self.initialized = true;
        Ok(stats)
    }

    /// Mean-value form: `Q_n`, `Q_c(q_n)`, `V(q_n)` of the current state (`evaluate`: also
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
        m.force.copy_from_slice(&self.eval.force);
        m.potential = timed_potential(system, &self.q, &mut m.conservative, t, stats, &mut self.counters)?;
        if !m.potential.is_finite() || m.conservative.iter().any(|x| !x.is_finite()) {
            return Err(SolverError::NonFiniteInput { what: "potential energy or conservative force", dof: 0 });
        }
        m.ready = true;
        Ok(())
    }

    fn step(&mut self, system: &mut dyn SecondOrderSystem, h: f64) -> Result<StepStats, SolverError> {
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
        let mut stats = StepStats { time: self.t + h, step_size: h, ..Default::default() };
        self.t_prev = None;
        if self.mean.as_ref().is_some_and(|m| !m.ready) {
            self.mean_start(system, self.t, &mut stats, true)?;
        }
        let mut result = self.newton(system, h, &mut stats, self.options.strategy);
        if let (NewtonStrategy::Modified { .. }, Err(StepError::Newton(f))) = (self.options.strategy, &result) {
            if matches!(f.reason, NewtonFailure::MaxIterations | NewtonFailure::Diverged) {
                // Modified Newton stalled: retry the attempt with a fresh tangent every iteration.
                self.counters.full_newton_fallbacks += 1;
                self.factor_h = None;
                result = self.newton(system, h, &mut stats, NewtonStrategy::Full);
            }
        }
        match result {
            Ok(()) => {
                let c = (self.scheme.beta - 1.0 / 6.0) * h * h;
                let mut err = 0.0f64;
                for i in 0..self.layout.dof {
                    err = err.max((c * (self.a1[i] - self.a[i]) * self.layout.inv_scale[i]).abs());
                }
                stats.error_estimate = err;
                std::mem::swap(&mut self.q, &mut self.q1);
                std::mem::swap(&mut self.v, &mut self.v1);
                std::mem::swap(&mut self.a, &mut self.a1);
                std::mem::swap(&mut self.acc, &mut self.acc1);
                if let Some(m) = &mut self.mean {
                    m.swap();
                }
                self.t_prev = Some(self.t);
                self.t += h;
                stats.time = self.t;
                Ok(stats)
            }
            Err(StepError::Other(e)) => {
                self.factor_h = None;
                Err(e)
            }
            Err(StepError::Newton(f)) => {
                self.factor_h = None;
                Err(SolverError::StepFailed {
                    time: self.t,
                    step_size: h,
                    halvings: 0,
                    reason: f.reason,
                    iterations: f.iterations,
                    residual: f.residual,
                    increment: f.increment,
                    worst_dof: f.worst,
                    worst_dof_description: system.describe_dof(f.worst),
                })
            }
        }
    }

    fn revert(&mut self) -> bool {
        match self.t_prev.take() {
            Some(t) => {
                std::mem::swap(&mut self.q, &mut self.q1);
                std::mem::swap(&mut self.v, &mut self.v1);
                std::mem::swap(&mut self.a, &mut self.a1);
                std::mem::swap(&mut self.acc, &mut self.acc1);
                if let Some(m) = &mut self.mean {
                    m.swap();
                }
                self.t = t;
                true
            }
            None => false,
        }
    }

    /// Mean-value form ([`Newmark::energy_conserving`]): with `Q_{n+1}` in the evaluation buffer
    /// and `r = M w`, adds `½ Q_{n+1} − ½ Q_n − μ M Δq`, so that subtracting `Q_{n+1}` afterwards
    /// leaves `R = M (a_n + a_{n+1})/2 − ½ (Q_n + Q_{n+1}) − μ M Δq`.
    fn mean_value_residual(
        &mut self,
        system: &mut dyn SecondOrderSystem,
        t: f64,
        stats: &mut StepStats,
    ) -> Result<(), SolverError> {
        let m = self.mean.as_mut().expect("mean-value form");
        m.potential1 = timed_potential(system, &self.q1, &mut m.conservative1, t, stats, &mut self.counters)?;
        if !m.potential1.is_finite() {
            // Reported by the residual check as a non-finite iterate (the step is retried).
            self.r.fill(f64::NAN);
            return Ok(());
        }
        m.force1.copy_from_slice(&self.eval.force);
        for i in 0..self.layout.dof {
            self.dq[i] = self.q1[i] - self.q[i];
        }
        self.mass.apply(&self.dq, &mut m.m_dq);
        // Discrete gradient (Gonzalez 1996) in the mass metric: the conservative mean force
        // ½(Q_c,n + Q_c,n+1) + μ M Δq does exactly the work −ΔV on Δq.
        let (mut den, mut work, mut magnitude) = (0.0, 0.0, 0.0);
        for i in 0..self.layout.dof {
            den += self.dq[i] * m.m_dq[i];
            let w = 0.5 * (m.conservative[i] + m.conservative1[i]) * self.dq[i];
            work += w;
            magnitude += w.abs();
        }
        let defect = -(m.potential1 - m.potential) - work;
        // Below this the defect is round-off of the energy difference, not a quadrature error.
        let floor = 64.0 * f64::EPSILON * (m.potential1.abs() + m.potential.abs() + magnitude);
        let mu = if den > 0.0 && defect.is_finite() && defect.abs() > floor { defect / den } else { 0.0 };
        m.mu = mu;
        for i in 0..self.layout.dof {
            self.r[i] += 0.5 * (self.eval.force[i] - m.force[i]) - mu * m.m_dq[i];
        }
        if mu != 0.0 {
            // ∇μ = (∇e − 2 μ u) / (Δqᵀ M Δq), ∇e = ½ (Q_c,n+1 − Q_c,n) + ½ K Δq, with K the most
            // recent tangent (standing in for the conservative tangent K_c).
            csc_matvec(self.layout.pattern(), &self.eval.stiffness, &self.dq, &mut m.grad_mu);
            for i in 0..self.layout.dof {
                let grad_e = 0.5 * (m.conservative1[i] - m.conservative[i]) + 0.5 * m.grad_mu[i];
                m.grad_mu[i] = (grad_e - 2.0 * mu * m.m_dq[i]) / den;
            }
        }
        Ok(())
    }

    /// a₁ and v₁ from q₁ (Newmark relations).
    fn kinematics(&mut self, h: f64) {
        let Scheme { beta, gamma, mean_value, dissipation, .. } = self.scheme;
        if mean_value {
            // Δq = h [(½ − α) q̇_n + (½ + α) q̇_{n+1}]; a_{n+1} = (q̇_{n+1} − q̇_n)/h.
            let w = 0.5 + dissipation;
            for i in 0..self.layout.dof {
                self.v1[i] = ((self.q1[i] - self.q[i]) / h - (0.5 - dissipation) * self.v[i]) / w;
                self.a1[i] = (self.v1[i] - self.v[i]) / h;
            }
            return;
        }
        let bh2 = beta * h * h;
        for i in 0..self.layout.dof {
            let base = self.q[i] + h * self.v[i] + h * h * (0.5 - beta) * self.a[i];
            self.a1[i] = (self.q1[i] - base) / bh2;
            self.v1[i] = self.v[i] + h * ((1.0 - gamma) * self.a[i] + gamma * self.a1[i]);
        }
    }

    /// The iteration matrix's coefficients at step `h` (without the mean-value forms' `μ` term).
    fn iteration_coefficients(&self, h: f64) -> IterationCoefficients {
        let Scheme { beta, gamma, c, alpha_e, mean_value, dissipation, .. } = self.scheme;
        if mean_value {
            // ∂R/∂q_{n+1} = M/(h²(½+α)) + ½ K + ½ C/(h(½+α)) (+ the μ terms) = ½ S.
            let w = 0.5 + dissipation;
            IterationCoefficients { mass: 2.0 / (h * h * w), damping: 1.0 / (h * w), stiffness: 1.0 }
        } else {
            IterationCoefficients {
                mass: c[0] / ((1.0 - alpha_e) * beta * h * h),
                damping: gamma / (beta * h),
                stiffness: 1.0,
            }
        }
    }

    fn newton(
        &mut self,
        system: &mut dyn SecondOrderSystem,
        h: f64,
        stats: &mut StepStats,
        strategy: NewtonStrategy,
    ) -> Result<(), StepError> {
        let n = self.layout.dof;
        let Scheme { c, alpha_e, separate_acc, mean_value, .. } = self.scheme;
        let coeffs = self.iteration_coefficients(h);
        let t_eval = if mean_value { self.t + h } else { self.t + (1.0 - alpha_e) * h };
        let (full, contraction_limit, refresh_after) = match strategy {
            NewtonStrategy::Full => (true, 1.0, 1),
            NewtonStrategy::Modified { contraction_limit, refresh_after } => (false, contraction_limit, refresh_after),
        };
        // Predictor a_{n+1} = a_n.
        for i in 0..n {
            self.q1[i] = self.q[i] + h * self.v[i] + 0.5 * h * h * self.a[i];
        }
        let mut refresh = self.factor_h != Some(h);
        // Set when the last fresh-tangent update predicts convergence within the next update:
        // that iteration then reuses the held factorization instead of forming and factorizing
        // a tangent only to confirm convergence.
        let mut predicted_converged = false;
        // The previous iteration's increment (`prev_increment` restarts at each factorization).
        let mut last_increment = f64::INFINITY;
        let mut iters_on_factor = 0usize;
        let mut prev_increment = f64::INFINITY;
        let mut growth = 0usize;
        let mut first_residual = f64::NAN;
        let (mut residual, mut increment, mut worst) = (f64::NAN, f64::NAN, 0usize);
        // Residual backtracking (`max_backtracks`): λ is the fraction of the last update applied.
        let (mut prev_residual, mut lambda, mut backtracks) = (f64::INFINITY, 1.0f64, 0usize);
        let fail = |reason, iterations, residual, increment, worst| {
            StepError::Newton(Fail { reason, iterations, residual, increment, worst })
        };
        for it in 1..=self.options.max_iterations {
            self.kinematics(h);
            let which = if alpha_e != 0.0 && !mean_value {
                for i in 0..n {
                    self.qe[i] = (1.0 - alpha_e) * self.q1[i] + alpha_e * self.q[i];
                    self.ve[i] = (1.0 - alpha_e) * self.v1[i] + alpha_e * self.v[i];
                }
                Which::Shifted
            } else {
                Which::Trial
            };
            let tangent = (full || refresh) && !(predicted_converged && self.lu.is_factored());
            self.evaluate(system, which, t_eval, tangent, stats).map_err(StepError::Other)?;
            // R = M w − Q.
            for i in 0..n {
                self.w[i] = c[0] * self.a1[i] + c[1] * self.a[i] + c[2] * self.acc[i];
            }
            self.mass.apply(&self.w, &mut self.r);
            if mean_value {
                self.mean_value_residual(system, t_eval, stats).map_err(StepError::Other)?;
            }
            let mass = system.mass();
            let start = Instant::now();
            if tangent {
                // Mean-value form: ∂R/∂q_{n+1} = ½ (S − 2 μ M) − u ∇μᵀ; the rank-one part is applied
                // after the solve (Sherman–Morrison).
                let mu = self.mean.as_ref().map_or(0.0, |m| m.mu);
                let it_coeffs = IterationCoefficients { mass: coeffs.mass - 2.0 * mu, ..coeffs };
                iteration_matrix(it_coeffs, mass, &self.eval.damping, &self.eval.stiffness, &mut self.s_values)
                    .map_err(StepError::Other)?;
                let kappa = residual_stiffness_weight(self.options.residual_tolerance);
                for i in 0..n {
                    let d = self.layout.diag[i];
                    let denom = (coeffs.mass * mass[d]).max(kappa * self.s_values[d].abs()) * (1.0 - alpha_e);
                    self.res_diag[i] = self.layout.inv_scale[i] / denom;
                }
            }
            let form_time = start.elapsed();
            residual = 0.0;
            worst = 0;
            let mut finite = true;
            for i in 0..n {
                self.r[i] -= self.eval.force[i];
                let s = (self.r[i] * self.res_diag[i]).abs();
                if !s.is_finite() {
                    if finite {
                        worst = i;
                    }
                    finite = false;
                } else if finite && s > residual {
                    residual = s;
                    worst = i;
                }
            }
            stats.residuals.push(if finite { residual } else { f64::NAN });
            if full
                && it > 1
                && (!finite || residual > BACKTRACK_GROWTH * prev_residual)
                && backtracks < self.options.max_backtracks
            {
                // Backtrack: q_{n+1} = q_k + λ Δq_k with λ halved (Δq_k is still in `dq`).
                lambda *= 0.5;
                backtracks += 1;
                for i in 0..n {
                    self.q1[i] -= lambda * self.dq[i];
                }
                continue;
            }
            if !finite {
                return Err(fail(NewtonFailure::NonFinite, it, f64::NAN, increment, worst));
            }
            prev_residual = residual;
            if it == 1 {
                first_residual = residual.max(self.options.residual_tolerance);
            } else if residual > self.options.divergence_factor * first_residual {
                return Err(fail(NewtonFailure::Diverged, it, residual, increment, worst));
            }
            if tangent {
                let start = Instant::now();
                let fres = self.lu.factorize(&self.s_values);
                let dt = start.elapsed() + form_time;
                stats.timing.factorize += dt;
                self.counters.timing.factorize += dt;
                stats.factorizations += 1;
                self.counters.factorizations += 1;
                if fres.is_err() {
                    self.factor_h = None;
                    return Err(fail(NewtonFailure::SingularMatrix, it, residual, increment, worst));
                }
                self.factor_h = Some(h);
                refresh = false;
                iters_on_factor = 0;
                prev_increment = f64::INFINITY;
            }
            let start = Instant::now();
            let scale = 1.0 / (1.0 - alpha_e);
            for i in 0..n {
                self.dq[i] = -self.r[i] * scale;
            }
            let mut sres = self.lu.solve_in_place(&mut self.dq);
            if let Some(m) = self.mean.as_mut().filter(|m| m.mu != 0.0 && sres.is_ok()) {
                // (S − 2 u gᵀ) d = b  ⇒  d = S⁻¹b + 2 z (gᵀ S⁻¹b) / (1 − 2 gᵀ z),  z = S⁻¹u, g = ∇μ.
                m.s_inv_u.copy_from_slice(&m.m_dq);
                sres = self.lu.solve_in_place(&mut m.s_inv_u);
                self.counters.solves += 1;
                let (mut g_d, mut g_z) = (0.0, 0.0);
                for i in 0..n {
                    g_d += m.grad_mu[i] * self.dq[i];
                    g_z += m.grad_mu[i] * m.s_inv_u[i];
                }
                let denom = 1.0 - 2.0 * g_z;
                if sres.is_ok() && denom.abs() > 1e-8 && (g_d / denom).is_finite() {
                    let f = 2.0 * g_d / denom;
                    for i in 0..n {
                        self.dq[i] += f * m.s_inv_u[i];
                    }
                }
            }
            let dt = start.elapsed();
            stats.timing.solve += dt;
            self.counters.timing.solve += dt;
            self.counters.solves += 1;
            self.counters.newton_iterations += 1;
            stats.newton_iterations = it;
            if sres.is_err() {
                return Err(fail(NewtonFailure::SingularMatrix, it, residual, increment, worst));
            }
            increment = 0.0;
            (lambda, backtracks) = (1.0, 0);
            for i in 0..n {
                self.q1[i] += self.dq[i];
                increment = increment.max((self.dq[i] * self.layout.inv_scale[i]).abs());
            }
            if !increment.is_finite() {
                return Err(fail(NewtonFailure::NonFinite, it, residual, increment, worst));
            }
            stats.residual = residual;
            stats.increment = increment;
            if increment <= self.options.increment_tolerance && residual <= self.options.residual_tolerance {
                self.kinematics(h);
                if separate_acc {
                    for i in 0..n {
                        self.acc1[i] = c[0] * self.a1[i] + c[1] * self.a[i] + c[2] * self.acc[i];
                    }
                } else {
                    self.acc1.copy_from_slice(&self.a1);
                }
                return Ok(());
            }
            iters_on_factor += 1;
            let ratio = increment / prev_increment;
            // Linear extrapolation of the contraction overestimates the next increment of a
            // superlinearly converging iteration, so the prediction errs on the safe side.
            let observed = increment / last_increment;
            predicted_converged =
                tangent && it > 1 && observed < 1.0 && increment * observed <= self.options.increment_tolerance;
            last_increment = increment;
            if full {
                if ratio > 1.0 {
                    growth += 1;
                    if growth >= 3 {
                        return Err(fail(NewtonFailure::Diverged, it, residual, increment, worst));
                    }
                } else {
                    growth = 0;
                }
            } else if ratio > contraction_limit || iters_on_factor >= refresh_after {
                refresh = true;
            }
            prev_increment = increment;
        }
        Err(fail(NewtonFailure::MaxIterations, self.options.max_iterations, residual, increment, worst))
    }
}

/// Weight κ of `|S_ii|` in the residual test's denominator `max(m M_ii, κ |S_ii|)`.
///
/// Rounding in an internal force is about `ε |S_ii| s_i` (a strain is computed to ε absolute),
/// so with `D_i ≥ κ |S_ii|` the test's rounding floor is `ε/κ`; κ = 100 ε / tol keeps that floor
/// a hundred times below the tolerance. Below that weight the mass term decides: the test then
/// measures the force imbalance the way the mass sees it, which a stiff DOF's error cannot hide
/// from (a Jacobi estimate `R_i/|S_ii|` is blind to a residual in a soft mode spread over stiff
/// DOFs, the false convergence of modified Newton on a stiff rotating link, docs/solver.md).
fn residual_stiffness_weight(residual_tolerance: f64) -> f64 {
    (100.0 * f64::EPSILON / residual_tolerance).min(1.0)
}

/// [`SecondOrderSystem::potential`] at `q`, timed and counted as an evaluation; `None` is
/// [`SolverError::Unsupported`].
fn timed_potential(
    system: &mut dyn SecondOrderSystem,
    q: &[f64],
    force: &mut [f64],
    t: f64,
    stats: &mut StepStats,
    counters: &mut Counters,
) -> Result<f64, SolverError> {
    let start = Instant::now();
    let res = system.potential(q, force);
    let dt = start.elapsed();
    stats.timing.evaluate += dt;
    counters.timing.evaluate += dt;
    stats.evaluations += 1;
    counters.evaluations += 1;
    res.map_err(|source| SolverError::Evaluation { time: t, source })?.ok_or(SolverError::Unsupported {
        what: "the energy-conserving Newmark scheme needs the system's potential energy \
               (SecondOrderSystem::potential returned None)",
    })
}

impl MeanValue {
    /// Exchanges the start-of-step and trial data (acceptance and revert).
    fn swap(&mut self) {
        std::mem::swap(&mut self.force, &mut self.force1);
        std::mem::swap(&mut self.conservative, &mut self.conservative1);
        std::mem::swap(&mut self.potential, &mut self.potential1);
    }
}

#[derive(Clone, Copy)]
enum Which {
    Current,
    Trial,
    Shifted,
}

macro_rules! delegate_integrator {
    ($t:ty) => {
        impl Integrator for $t {
            fn initialize(
                &mut self,
                system: &mut dyn SecondOrderSystem,
                t0: f64,
                q0: &[f64],
                v0: &[f64],
            ) -> Result<StepStats, SolverError> {
                self.core.initialize(system, t0, q0, v0)
            }
            fn step(&mut self, system: &mut dyn SecondOrderSystem, h: f64) -> Result<StepStats, SolverError> {
                self.core.step(system, h)
            }
            fn time(&self) -> f64 {
                self.core.t
            }
            fn position(&self) -> &[f64] {
                &self.core.q
            }
            fn velocity(&self) -> &[f64] {
                &self.core.v
            }
            fn acceleration(&self) -> &[f64] {
                &self.core.acc
            }
            fn counters(&self) -> Counters {
                Counters { lu_fallbacks: self.core.lu.counts().lu_fallbacks, ..self.core.counters }
            }
            fn revert(&mut self) -> bool {
                self.core.revert()
            }
            fn iteration_coefficients(&self, h: f64) -> Option<IterationCoefficients> {
                Some(self.core.iteration_coefficients(h))
            }
        }

        impl $t {
            /// The linear solver (factorization counts, condition estimate of the last
            /// factorized iteration matrix).
            pub fn linear_solver(&mut self) -> &mut IterationSolver {
                &mut self.core.lu
            }
            /// Newton options in use.
            pub fn newton_options(&self) -> &NewtonOptions {
                &self.core.options
            }
            /// Replaces the Newton options (drops the held factorization).
            pub fn set_newton_options(&mut self, options: NewtonOptions) -> Result<(), SolverError> {
                options.validate()?;
                if options.factorization != self.core.options.factorization {
                    return Err(SolverError::InvalidParameter {
                        name: "factorization",
                        value: f64::NAN,
                        reason: "the LU variant is fixed at construction",
                    });
                }
                self.core.options = options;
                self.core.factor_h = None;
                Ok(())
            }
        }
    };
}

/// Newmark's method (design note §7.2): `M q̈_{n+1} = Q(q_{n+1}, q̇_{n+1}, t_{n+1})`.
#[derive(Debug)]
pub struct Newmark {
    core: Core,
    beta: f64,
    gamma: f64,
    energy_conserving: bool,
}

impl Newmark {
    /// Newmark with parameters β > 0, γ ≥ 0 (unconditionally stable for γ ≥ ½, β ≥ ¼(γ + ½)²).
    pub fn new(
        system: &dyn SecondOrderSystem,
        beta: f64,
        gamma: f64,
        options: NewtonOptions,
    ) -> Result<Self, SolverError> {
        if !(beta.is_finite() && beta > 0.0) {
            return Err(SolverError::InvalidParameter { name: "beta", value: beta, reason: "must be finite and > 0" });
        }
        if !(gamma.is_finite() && gamma >= 0.0) {
            return Err(SolverError::InvalidParameter {
                name: "gamma",
                value: gamma,
                reason: "must be finite and ≥ 0",
            });
        }
        let scheme = Scheme {
            beta,
            gamma,
            c: [1.0, 0.0, 0.0],
            alpha_e: 0.0,
            separate_acc: false,
            mean_value: false,
            dissipation: 0.0,
        };
        Ok(Self { core: Core::new(system, scheme, options)?, beta, gamma, energy_conserving: false })
    }

    /// The **energy-conserving** average-acceleration scheme: the Newmark kinematics with β = ¼,
    /// γ = ½ (`Δq = q_{n+1} − q_n = h (q̇_n + q̇_{n+1})/2`) and the balance in mean-value form (Krenk
    /// 2006, *Energy conservation in Newmark based time integration algorithms*, CMAME 195)
    ///
    /// ```text
    ///     M (q̇_{n+1} − q̇_n)/h = ½ (Q_n + Q_{n+1}) + μ M Δq,
    ///     μ = [V(q_n) − V(q_{n+1}) − ½ (Q_c,n + Q_c,n+1)·Δq] / (Δqᵀ M Δq)
    /// ```
    ///
    /// with `V`, `Q_c` the system's [`potential`](SecondOrderSystem::potential). The `μ M Δq` term is
    /// Gonzalez's (1996) discrete-gradient correction in the mass metric: with it the
    /// conservative force does exactly the work `−ΔV` over the step, and since
    /// `ΔT = (q̇_{n+1} − q̇_n)ᵀ M (q̇_n + q̇_{n+1})/2 = h⁻¹ (q̇_{n+1} − q̇_n)ᵀ M Δq`, the discrete energy balance
    /// `ΔT + ΔV = ½ (Q_nc,n + Q_nc,n+1)·Δq` holds to the Newton tolerance whatever the nonlinearity.
    /// The plain trapezoidal rule ([`average_acceleration`](Self::average_acceleration)) has the
    /// defect `μ Δqᵀ M Δq = O(h³)` per step instead, which on stiff nonlinear problems (thin
    /// plates: membrane modes with ωh ≫ 1) can pump energy into the fast modes until it blows up.
    /// Second order like the trapezoidal rule (μ = O(‖Δq‖)), non-dissipative, same iteration
    /// matrix up to `−2μM`; one potential evaluation and one extra solve per iteration: the
    /// rank-one part `−u ∇μᵀ` (`u = M Δq`) of the Jacobian is applied by Sherman–Morrison, with the
    /// latest tangent `K` standing in for the conservative one — without it Newton fails at
    /// ωh ≈ 10 on a stiff elastic pendulum. [`Integrator::acceleration`] returns the step's mean
    /// acceleration `(q̇_{n+1} − q̇_n)/h`. Fails at the start with [`SolverError::Unsupported`] if the
    /// system does not provide its potential.
    pub fn energy_conserving(system: &dyn SecondOrderSystem, options: NewtonOptions) -> Result<Self, SolverError> {
        Self::energy_decaying(system, 0.0, options)
    }

    /// The mean-value scheme of [`energy_conserving`](Self::energy_conserving) with **controlled
    /// energy decay**: the positions advance with the velocity weighted towards the new state,
    ///
    /// ```text
    ///     q_{n+1} − q_n = h [(½ − α) q̇_n + (½ + α) q̇_{n+1}],
    ///     M (q̇_{n+1} − q̇_n) / h = ½ (Q_n + Q_{n+1}) + μ M Δq,        0 ≤ α ≤ ½,
    /// ```
    ///
    /// so that, the conservative mean force doing exactly the work `−ΔV`,
    /// `ΔT + ΔV = ½ (Q_nc,n + Q_nc,n+1)·Δq − α (Δq̇)ᵀ M Δq̇`: undamped, the energy can only
    /// decrease, by `α ‖Δq̇‖²_M` per step — a loss that falls on the modes whose velocity changes
    /// most from step to step (the fast ones), whatever the nonlinearity. α = 0 is the conserving
    /// scheme (second order); α > 0 is first order (error O(α h)), like Newmark with γ > ½, but,
    /// unlike γ > ½ or generalized-α, its energy bound holds for nonlinear systems too. Here the
    /// algorithmic acceleration `a` is the mean acceleration `(q̇_{n+1} − q̇_n)/h` of the step.
    pub fn energy_decaying(
        system: &dyn SecondOrderSystem,
        alpha: f64,
        options: NewtonOptions,
    ) -> Result<Self, SolverError> {
        if !(0.0..=0.5).contains(&alpha) {
            return Err(SolverError::InvalidParameter {
                name: "energy dissipation alpha",
                value: alpha,
                reason: "must lie in [0, 0.5]",
            });
        }
        let scheme = Scheme {
            beta: 0.25,
            gamma: 0.5,
            c: [1.0, 0.0, 0.0],
            alpha_e: 0.5,
            separate_acc: false,
            mean_value: true,
            dissipation: alpha,
        };
        Ok(Self { core: Core::new(system, scheme, options)?, beta: 0.25, gamma: 0.5, energy_conserving: true })
    }

    /// α of the mean-value forms (0 for [`energy_conserving`](Self::energy_conserving) and for the
    /// plain Newmark schemes).
    pub fn dissipation(&self) -> f64 {
        self.core.scheme.dissipation
    }

    /// Whether this is the energy-conserving mean-value form.
    pub fn is_energy_conserving(&self) -> bool {
        self.energy_conserving
    }

    /// Discrete-gradient multiplier μ of the last Newton iteration (energy-conserving form; 0 otherwise).
    pub fn discrete_gradient_multiplier(&self) -> f64 {
        self.core.mean.as_ref().map_or(0.0, |m| m.mu)
    }

    /// Average acceleration (trapezoidal rule), β = ¼, γ = ½.
    pub fn average_acceleration(system: &dyn SecondOrderSystem, options: NewtonOptions) -> Result<Self, SolverError> {
        Self::new(system, 0.25, 0.5, options)
    }

    /// (β, γ). For the mean-value forms, (¼, ½): their kinematics for α = 0 (see
    /// [`dissipation`](Self::dissipation) for α > 0, which do not follow the Newmark relations).
    pub fn parameters(&self) -> (f64, f64) {
        (self.beta, self.gamma)
    }

    /// Sets the state without computing the acceleration (e.g. to restart from saved data).
    pub fn set_state(&mut self, t: f64, q: &[f64], v: &[f64], acceleration: &[f64]) -> Result<(), SolverError> {
        self.core.set_state(t, q, v, acceleration, None)
    }
}

delegate_integrator!(Newmark);

/// Generalized-α (Chung & Hulbert 1993) in the Arnold–Brüls (default) or Chung–Hulbert form.
#[derive(Debug)]
pub struct GeneralizedAlpha {
    core: Core,
    params: AlphaParameters,
    form: GeneralizedAlphaForm,
}

impl GeneralizedAlpha {
    /// Generalized-α with spectral radius at infinity `rho_inf` ∈ [0, 1].
    pub fn new(
        system: &dyn SecondOrderSystem,
        rho_inf: f64,
        form: GeneralizedAlphaForm,
        options: NewtonOptions,
    ) -> Result<Self, SolverError> {
        let params = AlphaParameters::from_rho_inf(rho_inf)?;
        let AlphaParameters { alpha_m: am, alpha_f: af, gamma, beta } = params;
        let scheme = match form {
            GeneralizedAlphaForm::ArnoldBruls => Scheme {
                beta,
                gamma,
                c: [(1.0 - am) / (1.0 - af), am / (1.0 - af), -af / (1.0 - af)],
                alpha_e: 0.0,
                separate_acc: true,
                mean_value: false,
                dissipation: 0.0,
            },
            GeneralizedAlphaForm::ChungHulbert => Scheme {
                beta,
                gamma,
                c: [1.0 - am, am, 0.0],
                alpha_e: af,
                separate_acc: false,
                mean_value: false,
                dissipation: 0.0,
            },
        };
        Ok(Self { core: Core::new(system, scheme, options)?, params, form })
    }

    /// α_m, α_f, γ, β.
    pub fn parameters(&self) -> AlphaParameters {
        self.params
    }

    /// The formulation.
    pub fn form(&self) -> GeneralizedAlphaForm {
        self.form
    }

    /// The algorithmic acceleration `a` (equal to q̈ in the Chung–Hulbert form).
    pub fn algorithmic_acceleration(&self) -> &[f64] {
        &self.core.a
    }

    /// Sets the state without computing accelerations. `algorithmic` defaults to `acceleration`.
    pub fn set_state(
        &mut self,
        t: f64,
        q: &[f64],
        v: &[f64],
        acceleration: &[f64],
        algorithmic: Option<&[f64]>,
    ) -> Result<(), SolverError> {
        self.core.set_state(t, q, v, acceleration, algorithmic)
    }
}

delegate_integrator!(GeneralizedAlpha);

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

/// Step-size control from the local error estimate [`StepStats::error_estimate`].
///
/// After each step the next one is `h · clamp(safety · (tolerance / err)^{1/3}, 0.2, max_growth)`,
/// limited to `[min_step, max_step]` (the estimate is O(h³)). A step with `err > tolerance` is
/// reverted ([`Integrator::revert`]) and retried with the reduced step unless it already used
/// `min_step`. `DriverOptions::step` is the initial step; Newton failures still halve the step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AdaptiveStep {
    /// Tolerance on the scaled local error estimate.
    pub tolerance: f64,
    /// Smallest step the controller may choose.
    pub min_step: f64,
    /// Largest step the controller may choose.
    pub max_step: f64,
    /// Safety factor in (0, 1] (default 0.9).
    pub safety: f64,
    /// Largest growth factor per step (default 2).
    pub max_growth: f64,
}

impl AdaptiveStep {
    /// Controller with default safety and growth limits.
    pub fn new(tolerance: f64, min_step: f64, max_step: f64) -> Self {
        Self { tolerance, min_step, max_step, safety: 0.9, max_growth: 2.0 }
    }

    fn validate(&self) -> Result<(), SolverError> {
        let bad = |name, value, reason| Err(SolverError::InvalidParameter { name, value, reason });
        if !(self.tolerance.is_finite() && self.tolerance > 0.0) {
            return bad("adaptive.tolerance", self.tolerance, "must be finite and positive");
        }
        if !(self.min_step.is_finite()
            && self.min_step > 0.0
            && self.max_step.is_finite()
            && self.max_step >= self.min_step)
        {
            return bad("adaptive.min_step", self.min_step, "need 0 < min_step ≤ max_step < ∞");
        }
        if !(self.safety > 0.0 && self.safety <= 1.0) {
            return bad("adaptive.safety", self.safety, "must lie in (0, 1]");
        }
        if !(self.max_growth.is_finite() && self.max_growth >= 1.0) {
            return bad("adaptive.max_growth", self.max_growth, "must be ≥ 1");
        }
        Ok(())
    }
}

impl DriverOptions {
    /// Defaults for the given end time and nominal step.
    pub fn new(t_end: f64, step: f64) -> Self {
        Self { t_end, step, max_halvings: 10, growth_after: 4, max_steps: usize::MAX, adaptive: None }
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
/// with the caller. With `options.adaptive` the step size follows the local error estimate
/// instead (see [`AdaptiveStep`]). The driver loop itself allocates nothing.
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
    if !(options.step.is_finite() && options.step > 0.0) {
        return Err(SolverError::InvalidParameter {
            name: "step",
            value: options.step,
            reason: "must be finite and positive",
        });
    }
    if !options.t_end.is_finite() {
        return Err(SolverError::InvalidParameter { name: "t_end", value: options.t_end, reason: "must be finite" });
    }
    if let Some(ad) = &options.adaptive {
        ad.validate()?;
    }
    let c0 = integrator.counters();
    let mut run = RunStats { t_final: t_start, min_step: f64::INFINITY, max_step: 0.0, ..Default::default() };
    let finish = |run: &mut RunStats, integrator: &I| {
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
    };
    let mut h = options.step;
    let mut depth = 0u32;
    let mut successes = 0u32;
    let mut t = t_start;
    while t < options.t_end {
        if run.accepted_steps >= options.max_steps {
            run.stopped_early = true;
            break;
        }
        let mut rejected_here = 0usize;
        let (stats, last) = loop {
            let remaining = options.t_end - t;
            let last = remaining <= h * (1.0 + 1e-9);
            let h_try = if last { remaining } else { h };
            match integrator.step(system, h_try) {
                Ok(stats) => {
                    if let Some(ad) = options.adaptive {
                        let err = stats.error_estimate;
                        let factor = if err > 0.0 { ad.safety * (ad.tolerance / err).cbrt() } else { ad.max_growth };
                        if err > ad.tolerance && h_try > ad.min_step && integrator.revert() {
                            rejected_here += 1;
                            run.rejected_steps += 1;
                            h = (h_try * factor.max(0.2)).max(ad.min_step);
                            continue;
                        }
                        if !last {
                            h = (h_try * factor.clamp(0.2, ad.max_growth)).clamp(ad.min_step, ad.max_step);
                        }
                    }
                    break (stats, last);
                }
                Err(e) if e.is_step_failure() && depth < options.max_halvings => {
                    rejected_here += 1;
                    run.rejected_steps += 1;
                    depth += 1;
                    successes = 0;
                    h = 0.5 * h_try;
                }
                Err(mut e) => {
                    if let SolverError::StepFailed { halvings, .. } = &mut e {
                        *halvings = depth;
                    }
                    finish(&mut run, integrator);
                    return Err(e);
                }
            }
        };
        system.accept_step(integrator.position(), integrator.velocity(), integrator.time());
        let mut stats = stats;
        stats.rejected_attempts = rejected_here;
        t = if last { options.t_end } else { integrator.time() };
        run.t_final = integrator.time();
        run.accepted_steps += 1;
        run.min_step = run.min_step.min(stats.step_size);
        run.max_step = run.max_step.max(stats.step_size);
        if options.adaptive.is_some() {
            depth = 0;
        } else if depth > 0 {
            successes += 1;
            if successes >= options.growth_after {
                depth -= 1;
                h = (2.0 * h).min(options.step);
                successes = 0;
            }
        }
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
    finish(&mut run, integrator);
    Ok(run)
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

    #[test]
    fn residual_history_is_bounded() {
        let mut h = ResidualHistory::default();
        for i in 0..100 {
            h.push(i as f64);
        }
        assert_eq!(h.as_slice().len(), RESIDUAL_HISTORY_LEN);
    }
}
