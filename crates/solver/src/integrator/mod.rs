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
//!   iteration of a retried step, at the start, and at the first iteration of a step after one
//!   that took 4 or more iterations on its factorization (`SLOW_STEP_ITERATIONS`: that
//!   factorization contracts slowly; 27 % fewer iterations on the README main job). A refresh
//!   decided after an update waits for the next residual when the residual's contraction
//!   projects it below the tolerance: if it passes, that iteration solves with the held
//!   factorization instead. Every update on a held factorization is Anderson-mixed with those of
//!   the last [`NewtonOptions::anderson_depth`] iterations (`anderson.rs`), a secant correction of
//!   the held matrix that costs no evaluation. When the system describes groups that turn
//!   together ([`SecondOrderSystem::corotation`]), each held solve is corotated to the iterate,
//!   `T S₀⁻¹ Tᵀ` ([`crate::corotation`], [`NewtonOptions::corotate`]): a factorization then
//!   stays good while facets turn. (A rule that refreshed as soon as the observed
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
//!
//! # Files
//!
//! [`ImplicitIntegrator`] is the Newton engine (`engine.rs`: state, start, step, acceptance;
//! `newton.rs`: the iteration of one attempt; `mean_value.rs`: the discrete-gradient balance),
//! driving any [`ImplicitScheme`] (`scheme.rs`: what a scheme supplies). The crate's schemes are
//! [`NewmarkScheme`] (`newmark.rs`, with the mean-value forms) and [`GeneralizedAlphaScheme`]
//! (`generalized_alpha.rs`); [`Newmark`] and [`GeneralizedAlpha`] are the engine with them.
//! Options are in `options.rs`, statistics in `stats.rs`, the [`simulate`] driver in `driver.rs`.

mod adaptive;
mod anderson;
mod driver;
mod engine;
mod generalized_alpha;
mod mean_value;
mod newmark;
mod newton;
mod options;
mod scheme;
mod stats;

pub use adaptive::{AdaptiveStep, Decision, ErrorModel};
pub use driver::{simulate, AttemptObserver, DriverOptions, Progress, RunStats, StepReport, Watched};
pub use engine::ImplicitIntegrator;
pub use generalized_alpha::{GeneralizedAlpha, GeneralizedAlphaForm, GeneralizedAlphaScheme};
pub use newmark::{Newmark, NewmarkScheme};
pub use options::{AlphaParameters, NewtonOptions, NewtonStrategy, BACKTRACK_GROWTH};
pub use scheme::{ImplicitScheme, StepStart};
pub use stats::{Counters, ResidualHistory, StepStats, Timing, RESIDUAL_HISTORY_LEN};

use crate::linear::IterationCoefficients;
use crate::{SecondOrderSystem, SolverError};

#[cfg(doc)]
use crate::iteration_solver::IterationSolver;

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
