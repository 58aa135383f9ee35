//! The Newton iteration of one step attempt (module docs: residual and convergence tests, full
//! and modified Newton, prediction of convergence, residual backtracking, failure).
//!
//! [`ImplicitIntegrator::newton`] is the loop; each of its phases — residual, residual norm,
//! backtracking, factorization, solve, update, convergence — is a method below, and the loop's
//! bookkeeping (refresh, contraction, growth, divergence) is [`Iteration`].

use std::time::{Duration, Instant};

pub(crate) use crate::AttemptError;

use super::engine::Which;
use super::{ImplicitIntegrator, ImplicitScheme, NewtonOptions, NewtonStrategy, StepStats, BACKTRACK_GROWTH};
use crate::linear::{iteration_matrix, IterationCoefficients};
use crate::{NewtonFailure, SecondOrderSystem};

/// Modified Newton: a step that needed this many iterations on one held factorization has seen
/// that factorization contract slowly (the stiff membrane and gradient directions of a rotating
/// sheet change within a step), so the next step refreshes the tangent at its first iteration —
/// at the predictor, close to its solution — instead of spending the same iterations again.
/// On the README main job (simple fold, 0.5 s): 23,473 iterations and 1,545 factorizations
/// without this rule, 17,249 and 2,068 with 4; 5 gives 18,881 and 1,801, 3 and 2 refresh so
/// often that the tangents cost more than the iterations saved (docs/performance.md).
pub(crate) const SLOW_STEP_ITERATIONS: usize = 4;

/// Longest run of steps that start on a fresh tangent after inherited factorizations kept failing
/// ([`PredictorRefresh`]): at most every this many steps modified Newton tries the previous step's
/// factorization again.
pub(crate) const MAX_PREDICTOR_RUN: usize = 8;

/// When modified Newton forms a fresh tangent at a step's first iteration, at the predictor.
///
/// A step that started on the factorization it inherited from the previous step and still had to
/// refresh it within the step (its contraction was too slow) shows that factorizations do not
/// survive a step at the current step size — on the README main job at 0.25 ms the payload's
/// axial vibration on the membrane (≈ 1.4 kHz) changes the geometric stiffness that fast. Starting
/// the next steps on a fresh tangent then saves the iterations the stale one would waste before its
/// refresh. The run of such steps doubles while inherited factorizations keep failing (1, 2, 4, …,
/// [`MAX_PREDICTOR_RUN`]) and ends when one survives a step; the [`SLOW_STEP_ITERATIONS`] rule
/// adds a single step.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct PredictorRefresh {
    /// Steps still to start on a fresh tangent.
    remaining: usize,
    /// Length of the current run.
    run: usize,
}

impl PredictorRefresh {
    /// Whether the step about to start forms its tangent at the predictor (counts the step).
    pub(crate) fn take(&mut self) -> bool {
        let fresh = self.remaining > 0;
        self.remaining = self.remaining.saturating_sub(1);
        fresh
    }

    /// After a converged modified-Newton step: `inherited` — it started on the previous step's
    /// factorization; `refreshed` — it formed a tangent after all; `slow` — it took
    /// [`SLOW_STEP_ITERATIONS`] or more iterations on its last factorization.
    pub(crate) fn converged(&mut self, inherited: bool, refreshed: bool, slow: bool) {
        if inherited && refreshed {
            self.run = (2 * self.run).clamp(1, MAX_PREDICTOR_RUN);
            self.remaining = self.run;
        } else {
            if inherited {
                self.run = 0;
            }
            if slow {
                self.remaining = self.remaining.max(1);
            }
        }
    }
}

/// Where and how a step of size `h` evaluates and linearises its balance.
struct StepPoint {
    /// Coefficients of S (without the mean-value `μ` term).
    coeffs: IterationCoefficients,
    /// Time of the force evaluation, `t_n + (1 − α_e) h`.
    t_eval: f64,
    /// `α_e`.
    shift: f64,
    /// `f` of `∂R/∂q_{n+1} = f S`.
    factor: f64,
}

/// The bookkeeping of one Newton attempt.
struct Iteration {
    /// Fresh tangent every iteration (full Newton).
    full: bool,
    contraction_limit: f64,
    refresh_after: usize,
    /// Form and factorize a tangent at the next iteration (modified Newton).
    refresh: bool,
    /// The attempt started on the factorization the previous step left (modified Newton).
    inherited: bool,
    /// An inherited factorization was refreshed during the attempt.
    refreshed: bool,
    /// Set when the last fresh-tangent update predicts convergence within the next update: that
    /// iteration then reuses the held factorization instead of forming and factorizing a tangent
    /// only to confirm convergence.
    predicted_converged: bool,
    /// The previous iteration's increment (`prev_increment` restarts at each factorization).
    last_increment: f64,
    iters_on_factor: usize,
    prev_increment: f64,
    /// Consecutive growing increments with a fresh tangent.
    growth: usize,
    first_residual: f64,
    residual: f64,
    increment: f64,
    worst: usize,
    /// Residual backtracking (`max_backtracks`): residual of the iterate the last update came
    /// from, λ the fraction of that update applied, and the halvings so far.
    prev_residual: f64,
    /// The residual of the iterate before that one (the residual's contraction).
    older_residual: f64,
    lambda: f64,
    backtracks: usize,
}

impl Iteration {
    fn new(strategy: NewtonStrategy, refresh: bool) -> Self {
        let (full, contraction_limit, refresh_after) = match strategy {
            NewtonStrategy::Full => (true, 1.0, 1),
            NewtonStrategy::Modified { contraction_limit, refresh_after } => (false, contraction_limit, refresh_after),
        };
        Self {
            full,
            contraction_limit,
            refresh_after,
            refresh,
            inherited: !full && !refresh,
            refreshed: false,
            predicted_converged: false,
            last_increment: f64::INFINITY,
            iters_on_factor: 0,
            prev_increment: f64::INFINITY,
            growth: 0,
            first_residual: f64::NAN,
            residual: f64::NAN,
            increment: f64::NAN,
            worst: 0,
            prev_residual: f64::INFINITY,
            older_residual: f64::INFINITY,
            lambda: 1.0,
            backtracks: 0,
        }
    }

    /// Newton gives up at iteration `it`, reporting the current residual.
    fn fail(&self, reason: NewtonFailure, it: usize) -> AttemptError {
        AttemptError::newton(reason, it, self.residual, self.increment, self.worst)
    }

    /// Whether this iteration forms and factorizes a tangent.
    fn wants_tangent(&self, factored: bool) -> bool {
        (self.full || self.refresh) && !(self.predicted_converged && factored)
    }

    /// Whether the last update is halved (full Newton: it raised the residual more than
    /// [`BACKTRACK_GROWTH`]-fold or made it non-finite).
    fn should_backtrack(&self, it: usize, finite: bool, max_backtracks: usize) -> bool {
        self.full
            && it > 1
            && (!finite || self.residual > BACKTRACK_GROWTH * self.prev_residual)
            && self.backtracks < max_backtracks
    }

    /// Non-finite residual or divergence from the first residual of the attempt.
    fn check_residual(&mut self, it: usize, finite: bool, options: &NewtonOptions) -> Result<(), AttemptError> {
        if !finite {
            return Err(AttemptError::newton(NewtonFailure::NonFinite, it, f64::NAN, self.increment, self.worst));
        }
        self.older_residual = self.prev_residual;
        self.prev_residual = self.residual;
        if it == 1 {
            self.first_residual = self.residual.max(options.residual_tolerance);
        } else if self.residual > options.divergence_factor * self.first_residual {
            return Err(self.fail(NewtonFailure::Diverged, it));
        }
        Ok(())
    }

    /// A fresh factorization restarts the contraction estimate.
    fn factorized(&mut self) {
        self.refreshed = self.inherited;
        self.refresh = false;
        self.iters_on_factor = 0;
        self.prev_increment = f64::INFINITY;
    }

    /// Whether the converging step took [`SLOW_STEP_ITERATIONS`] or more iterations on its
    /// last factorization (modified Newton).
    fn slow_on_held_factorization(&self) -> bool {
        !self.full && self.iters_on_factor + 1 >= SLOW_STEP_ITERATIONS
    }

    /// Modified Newton, a refresh decided after the last update: whether to look at the next
    /// residual first. When the residual's own contraction projects it below the tolerance
    /// (`r_k² / r_{k−1} ≤ tol`), the iteration evaluates without a tangent, and solves with the
    /// held factorization if the residual indeed passes (it then usually converges); otherwise it
    /// evaluates again with the tangent. Without that projection the refresh goes ahead at once:
    /// a residual evaluated only to be redone costs more than the rare refresh it saves.
    fn may_pass_without_refresh(&self, it: usize, factored: bool, options: &NewtonOptions) -> bool {
        !self.full
            && it > 1
            && factored
            && self.residual * self.residual <= options.residual_tolerance * self.older_residual
    }

    fn converged(&self, options: &NewtonOptions) -> bool {
        self.increment <= options.increment_tolerance && self.residual <= options.residual_tolerance
    }

    /// After an unconverged update: predicts convergence, and counts growth (full Newton) or
    /// decides a refresh (modified Newton).
    fn next(&mut self, it: usize, tangent: bool, options: &NewtonOptions) -> Result<(), AttemptError> {
        let increment = self.increment;
        self.iters_on_factor += 1;
        let ratio = increment / self.prev_increment;
        // Linear extrapolation of the contraction overestimates the next increment of a
        // superlinearly converging iteration, so the prediction errs on the safe side.
        let observed = increment / self.last_increment;
        self.predicted_converged =
            tangent && it > 1 && observed < 1.0 && increment * observed <= options.increment_tolerance;
        self.last_increment = increment;
        if self.full {
            if ratio > 1.0 {
                self.growth += 1;
                if self.growth >= 3 {
                    return Err(self.fail(NewtonFailure::Diverged, it));
                }
            } else {
                self.growth = 0;
            }
        } else if ratio > self.contraction_limit || self.iters_on_factor >= self.refresh_after {
            self.refresh = true;
        }
        self.prev_increment = increment;
        Ok(())
    }
}

impl<S: ImplicitScheme> ImplicitIntegrator<S> {
    /// Newton on `q_{n+1}` for one attempt of step `h` with `strategy`; on success the trial
    /// level holds the converged state.
    pub(super) fn newton(
        &mut self,
        system: &mut dyn SecondOrderSystem,
        h: f64,
        stats: &mut StepStats,
        strategy: NewtonStrategy,
    ) -> Result<(), AttemptError> {
        let shift = self.scheme.evaluation_shift();
        let point = StepPoint {
            coeffs: self.scheme.iteration_coefficients(h),
            t_eval: self.t + (1.0 - shift) * h,
            shift,
            factor: self.scheme.jacobian_factor(),
        };
        let fresh = self.predictor_refresh.take();
        let mut st = Iteration::new(strategy, self.factor_h != Some(h) || fresh);
        self.scheme.predict(h, &self.now.start(self.t), &mut self.trial.q);
        self.anderson.restart();
        for it in 1..=self.options.max_iterations {
            let mut tangent = st.wants_tangent(self.lu.is_factored());
            let deferred = tangent && st.may_pass_without_refresh(it, self.lu.is_factored(), &self.options);
            let mut form_time = self.residual(system, h, &point, tangent && !deferred, stats)?;
            let mut finite = self.residual_norm(&mut st);
            if deferred {
                if finite && st.residual <= self.options.residual_tolerance {
                    tangent = false;
                } else {
                    form_time = self.residual(system, h, &point, true, stats)?;
                    finite = self.residual_norm(&mut st);
                }
            }
            stats.residuals.push(if finite { st.residual } else { f64::NAN });
            if st.should_backtrack(it, finite, self.options.max_backtracks) {
                self.backtrack(&mut st);
                continue;
            }
            st.check_residual(it, finite, &self.options)?;
            if tangent {
                if !self.factorize(h, form_time, stats) {
                    return Err(st.fail(NewtonFailure::SingularMatrix, it));
                }
                st.factorized();
                self.anderson.restart();
            }
            let solved = self.solve_increment(point.factor, !tangent, stats);
            stats.newton_iterations = it;
            if !solved {
                return Err(st.fail(NewtonFailure::SingularMatrix, it));
            }
            if !self.apply_increment(&mut st) {
                return Err(st.fail(NewtonFailure::NonFinite, it));
            }
            stats.residual = st.residual;
            stats.increment = st.increment;
            if st.converged(&self.options) {
                if !st.full {
                    self.predictor_refresh.converged(st.inherited, st.refreshed, st.slow_on_held_factorization());
                }
                self.finish(h);
                return Ok(());
            }
            st.next(it, tangent, &self.options)?;
        }
        Err(st.fail(NewtonFailure::MaxIterations, self.options.max_iterations))
    }

    /// The trial kinematics, the evaluation at the scheme's point, `r = M w` (plus the mean-value
    /// terms) and, with `tangent`, the iteration matrix and the residual scaling. Returns the time
    /// spent forming the matrix. `r` still lacks `−Q` ([`residual_norm`](Self::residual_norm)).
    fn residual(
        &mut self,
        system: &mut dyn SecondOrderSystem,
        h: f64,
        point: &StepPoint,
        tangent: bool,
        stats: &mut StepStats,
    ) -> Result<Duration, AttemptError> {
        let n = self.layout.dof;
        let start = self.now.start(self.t);
        self.scheme.kinematics(h, &start, &self.trial.q, &mut self.trial.v, &mut self.trial.a);
        let which = if point.shift != 0.0 {
            let alpha_e = point.shift;
            for i in 0..n {
                self.qe[i] = (1.0 - alpha_e) * self.trial.q[i] + alpha_e * self.now.q[i];
                self.ve[i] = (1.0 - alpha_e) * self.trial.v[i] + alpha_e * self.now.v[i];
            }
            Which::Shifted
        } else {
            Which::Trial
        };
        self.evaluate(system, which, point.t_eval, tangent, stats)?;
        self.scheme.inertia(&self.now.start(self.t), &self.trial.a, &mut self.w);
        self.mass.apply(&self.w, &mut self.r);
        if let Some(m) = &mut self.mean {
            m.residual(
                system,
                (&self.now.q, &self.trial.q),
                (&self.eval, &self.mass, self.layout.pattern()),
                point.t_eval,
                stats,
                &mut self.counters,
                (&mut self.dq, &mut self.r),
            )?;
        }
        let start = Instant::now();
        if tangent {
            self.form_iteration_matrix(system.mass(), point)?;
        }
        Ok(start.elapsed())
    }

    /// `S` into `s_values` and the residual scaling `1/(f max(m M_ii, κ |S_ii|) s_i)`.
    /// Mean-value form: `∂R/∂q_{n+1} = ½ (S − 2 μ M) − u ∇μᵀ`; the rank-one part is applied after
    /// the solve (Sherman–Morrison).
    fn form_iteration_matrix(&mut self, mass: &[f64], point: &StepPoint) -> Result<(), AttemptError> {
        let coeffs = point.coeffs;
        let mu = self.mean.as_ref().map_or(0.0, |m| m.mu);
        let it_coeffs = IterationCoefficients { mass: coeffs.mass - 2.0 * mu, ..coeffs };
        iteration_matrix(it_coeffs, mass, &self.eval.damping, &self.eval.stiffness, &mut self.s_values)?;
        let kappa = residual_stiffness_weight(self.options.residual_tolerance);
        for i in 0..self.layout.dof {
            let d = self.layout.diag[i];
            let denom = (coeffs.mass * mass[d]).max(kappa * self.s_values[d].abs()) * point.factor;
            self.res_diag[i] = self.layout.inv_scale[i] / denom;
        }
        Ok(())
    }

    /// `r −= Q` and the scaled residual norm with its worst DOF into `st` (the caller records it
    /// in the step's history, once per iterate). Returns whether the residual is finite.
    fn residual_norm(&mut self, st: &mut Iteration) -> bool {
        st.residual = 0.0;
        st.worst = 0;
        let mut finite = true;
        for i in 0..self.layout.dof {
            self.r[i] -= self.eval.force[i];
            let s = (self.r[i] * self.res_diag[i]).abs();
            if !s.is_finite() {
                if finite {
                    st.worst = i;
                }
                finite = false;
            } else if finite && s > st.residual {
                st.residual = s;
                st.worst = i;
            }
        }
        finite
    }

    /// Backtrack: `q_{n+1} = q_k + λ Δq_k` with λ halved (`Δq_k` is still in `dq`).
    fn backtrack(&mut self, st: &mut Iteration) {
        st.lambda *= 0.5;
        st.backtracks += 1;
        for i in 0..self.layout.dof {
            self.trial.q[i] -= st.lambda * self.dq[i];
        }
    }

    /// Factorizes `S` (timed together with its formation); `false` if it is singular.
    fn factorize(&mut self, h: f64, form_time: Duration, stats: &mut StepStats) -> bool {
        let start = Instant::now();
        let fres = self.lu.factorize(&self.s_values);
        let dt = start.elapsed() + form_time;
        stats.timing.factorize += dt;
        self.counters.timing.factorize += dt;
        stats.factorizations += 1;
        self.counters.factorizations += 1;
        if fres.is_err() {
            self.factor_h = None;
            return false;
        }
        self.factor_h = Some(h);
        // Anchored at the trial positions, not at the scheme's evaluation point: for
        // generalized-α the two differ by α_f of a step's motion, at both ends of a rotation.
        if let Some(c) = self.corotation.as_mut() {
            c.anchor(&self.trial.q);
        }
        true
    }

    /// `Δq` from `S Δq = −R / f` with the held factorization — corotated to the iterate when it
    /// was formed at an earlier one (`held`) — and the mean-value rank-one correction; `false` if
    /// the solve failed.
    fn solve_increment(&mut self, factor: f64, held: bool, stats: &mut StepStats) -> bool {
        let start = Instant::now();
        let scale = 1.0 / factor;
        for i in 0..self.layout.dof {
            self.dq[i] = -self.r[i] * scale;
        }
        // Corotation of the held factorization (`crate::corotation`): Δq = T S₀⁻¹ Tᵀ b.
        // Skipped on a factorization formed at this iterate (T = I) and for the mean-value
        // balance, whose rank-one correction solves with the held factorization as formed.
        let corotate = held && self.mean.is_none();
        if let Some(c) = self.corotation.as_mut().filter(|_| corotate) {
            c.update(&self.trial.q);
            c.apply(&mut self.dq, true);
        }
        let mut sres = self.lu.solve_in_place(&mut self.dq);
        if let Some(c) = self.corotation.as_ref().filter(|_| corotate) {
            c.apply(&mut self.dq, false);
        }
        if let Some(m) = self.mean.as_mut().filter(|_| sres.is_ok()) {
            sres = m.rank_one_correction(&mut self.lu, &mut self.dq, &mut self.counters);
        }
        let dt = start.elapsed();
        stats.timing.solve += dt;
        self.counters.timing.solve += dt;
        self.counters.solves += 1;
        self.counters.newton_iterations += 1;
        sres.is_ok()
    }

    /// The scaled increment norm into `st`, then `q_{n+1} += Δq` — with modified Newton the
    /// Anderson-mixed step ([`Anderson`](super::anderson::Anderson)); the convergence test keeps
    /// measuring the plain increment. `false` if the increment is not finite.
    fn apply_increment(&mut self, st: &mut Iteration) -> bool {
        (st.lambda, st.backtracks) = (1.0, 0);
        st.increment = 0.0;
        for i in 0..self.layout.dof {
            st.increment = st.increment.max((self.dq[i] * self.layout.inv_scale[i]).abs());
        }
        if !st.increment.is_finite() {
            return false;
        }
        if !st.full {
            self.anderson.mix(&mut self.dq, &self.layout.inv_scale);
        }
        for i in 0..self.layout.dof {
            self.trial.q[i] += self.dq[i];
        }
        true
    }

    /// The converged trial state's kinematics and physical acceleration.
    fn finish(&mut self, h: f64) {
        let start = self.now.start(self.t);
        self.scheme.kinematics(h, &start, &self.trial.q, &mut self.trial.v, &mut self.trial.a);
        self.scheme.acceleration(&start, &self.trial.a, &mut self.trial.acc);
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

#[cfg(test)]
mod tests {
    use super::*;

    fn takes(p: &mut PredictorRefresh) -> usize {
        (0..2 * MAX_PREDICTOR_RUN).take_while(|_| p.take()).count()
    }

    #[test]
    fn predictor_runs_double_while_inherited_factorizations_fail_and_end_when_one_survives() {
        let mut p = PredictorRefresh::default();
        assert_eq!(takes(&mut p), 0);
        for run in [1, 2, 4, 8, 8] {
            p.converged(true, true, false);
            assert_eq!(takes(&mut p), run);
        }
        // An inherited factorization that survives ends the run; the slow rule adds one step.
        p.converged(true, false, false);
        assert_eq!(takes(&mut p), 0);
        p.converged(true, true, false);
        assert_eq!(takes(&mut p), 1);
        p.converged(false, false, true);
        assert_eq!(takes(&mut p), 1);
        // A step that started on a fresh tangent leaves the run as it is.
        p.converged(true, true, false);
        p.converged(false, false, false);
        assert_eq!(takes(&mut p), 2);
    }
}
