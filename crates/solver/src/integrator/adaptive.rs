//! Error-controlled step size for [`simulate`](super::simulate): the accuracy the run asks for
//! ([`AdaptiveStep`]), the scheme's error model ([`ErrorModel`]), the filtered local error
//! estimate and the controller with its hysteresis band ([`Controller`]).
//!
//! # The estimate
//!
//! The local position error of the Newmark relations is `C h³ q⃛` with `C = β − 1/6`
//! (Zienkiewicz & Xie 1991), and `q⃛ ≈ j_n = (q̈_{n+1} − q̈_n)/h`. On a mode of frequency ω with
//! `Ω = ωh ≫ 1` — the membrane modes of a thin sheet, Ω ≈ 10³ — that raw estimate weighs a
//! mode of amplitude `x` by `C Ω² |λ − 1| x`, λ the mode's amplification root: millions of
//! times its amplitude, for content the scheme's numerical damping is removing anyway. The
//! estimate here is taken from `j` passed through the filter
//!
//! ```text
//!     J_n = Σ_{k=0..3} (3 choose k) ρ∞^k j_{n−k} / (1 + ρ∞)³,     F(z) = ((1 + ρ∞ z⁻¹)/(1 + ρ∞))³
//! ```
//!
//! whose triple zero sits on generalized-α's triple root at infinity, `λ = −ρ∞` (Chung &
//! Hulbert 1993 choose α_m, α_f so that the three roots meet there). The filter passes resolved
//! content (`|F| ≥ 0.97` at Ω ≤ 0.3, 0.72 at Ω = 1) and removes what the scheme damps: for
//! ρ∞ = 0.8 the weight of a mode becomes `C Ω² |λ − 1| |F(λ)|` = 0.10, 1.4, 4.7, 20, 89 at
//! Ω = 1, 10, 10², 10³, 10⁴ (raw: 0.13, 27, 2.6e3, 2.6e5, 2.6e7), docs/solver.md. With fewer than
//! three accepted steps behind, the filter has the order of the history it has, and it cannot yet
//! tell the stiff content a sudden start releases from the answer: while it fills, a step no longer
//! than the scene's `time_step` is accepted (the step a constant-step run would take) and only a
//! longer one may be rejected. `j` is per unit time, so the history stays valid across a change of h.
//!
//! # The tolerance
//!
//! The answer a scene asks for is its displacement history to a relative `accuracy` of its range.
//! The local errors of the steps add up (the phase error of an oscillation grows linearly), so a
//! step of size h may spend `accuracy · R · h / T` of it (error per unit step, T the span of the
//! run): `‖C h³ J / s‖∞ ≤ accuracy · R · h / T`, `s` the DOF scales (sheet size for positions,
//! 1 for gradients). `R` is the displacement scale of the run: the largest scaled displacement
//! `‖(q − q₀)/s‖∞` reached so far, and at least the displacement the initial motion would reach
//! over the run, `min(1, ‖q̇₀/s‖ T + ½ ‖q̈₀/s‖ T²)`.
//!
//! # The controller
//!
//! With `ε` the estimate over the tolerance (∝ h² for a smooth solution), the step that would
//! meet it is `h · safety · ε^{−1/2}`. A step with `ε > 1` is reverted and retried with that
//! step (at least a fifth of it). An accepted step keeps h unless the proposal is at least
//! `grow_band` times larger (then it grows by the proposal, at most `max_growth`): h, and with it
//! modified Newton's factorization, is reused across the small changes an estimate makes from
//! step to step. Newton failures still halve the step ([`DriverOptions`](super::DriverOptions)).

use super::AlphaParameters;
use crate::{SecondOrderSystem, SolverError};

/// The scheme's local error model: the constant `C` of `C h³ q⃛` and the spectral radius at
/// infinity whose root the estimate's filter removes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ErrorModel {
    /// `C` of the local position error `C h³ q⃛` (`β − 1/6` for the Newmark relations).
    pub error_constant: f64,
    /// ρ∞ ∈ [0, 1]: the filter's triple zero is at `−ρ∞`.
    pub rho_inf: f64,
}

impl ErrorModel {
    /// Generalized-α with spectral radius at infinity `rho_inf` (either form).
    pub fn generalized_alpha(rho_inf: f64) -> Result<Self, SolverError> {
        let p = AlphaParameters::from_rho_inf(rho_inf)?;
        Ok(Self { error_constant: p.beta - 1.0 / 6.0, rho_inf })
    }

    /// Newmark's β, γ: ρ∞ is the spectral radius of the amplification matrix as Ω → ∞ (1 for
    /// average acceleration; the mean-value forms' positions also have the root −1 there).
    pub fn newmark(beta: f64, gamma: f64) -> Self {
        // Ω → ∞ with (h q̇, h² q̈): [[1 − γ/β, 1 − γ − γ(½ − β)/β], [−1/β, −(½ − β)/β]].
        let (a, b) = (1.0 - gamma / beta, 1.0 - gamma - gamma * (0.5 - beta) / beta);
        let (c, d) = (-1.0 / beta, -(0.5 - beta) / beta);
        let (tr, det) = (a + d, a * d - b * c);
        let disc = tr * tr - 4.0 * det;
        let rho = if disc >= 0.0 {
            let r = disc.sqrt();
            (0.5 * (tr + r)).abs().max((0.5 * (tr - r)).abs())
        } else {
            det.abs().sqrt()
        };
        Self { error_constant: beta - 1.0 / 6.0, rho_inf: rho.min(1.0) }
    }
}

/// Step-size control to a relative accuracy of the run's displacement history (module docs).
///
/// `DriverOptions::step` is the initial step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AdaptiveStep {
    /// Relative accuracy of the displacement history, in (0, 1) (scene key `integrator.accuracy`).
    pub accuracy: f64,
    /// The scheme's error model.
    pub model: ErrorModel,
    /// Smallest step the controller may choose.
    pub min_step: f64,
    /// Largest step the controller may choose.
    pub max_step: f64,
    /// Safety factor in (0, 1] (default 0.8).
    pub safety: f64,
    /// Largest growth factor per step (default 2).
    pub max_growth: f64,
    /// An accepted step keeps h unless the proposed step is this many times larger (default 1.5,
    /// in [1, max_growth]).
    pub grow_band: f64,
}

impl AdaptiveStep {
    /// Controller with the default safety, growth and band.
    pub fn new(accuracy: f64, model: ErrorModel, min_step: f64, max_step: f64) -> Self {
        Self { accuracy, model, min_step, max_step, safety: 0.8, max_growth: 2.0, grow_band: 1.5 }
    }

    pub(super) fn validate(&self) -> Result<(), SolverError> {
        let bad = |name, value, reason| Err(SolverError::InvalidParameter { name, value, reason });
        if !(self.accuracy > 0.0 && self.accuracy < 1.0) {
            return bad("adaptive.accuracy", self.accuracy, "must lie in (0, 1)");
        }
        if !(self.model.error_constant.is_finite() && (0.0..=1.0).contains(&self.model.rho_inf)) {
            return bad("adaptive.model.rho_inf", self.model.rho_inf, "need a finite constant and ρ∞ in [0, 1]");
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
        if !(self.grow_band >= 1.0 && self.grow_band <= self.max_growth) {
            return bad("adaptive.grow_band", self.grow_band, "must lie in [1, max_growth]");
        }
        Ok(())
    }

    /// The decision on an attempt of step `h` whose estimate is `ratio` times the tolerance.
    pub fn decide(&self, h: f64, ratio: f64) -> Decision {
        let proposal = if ratio > 0.0 { self.safety / ratio.sqrt() } else { f64::INFINITY };
        if ratio > 1.0 {
            return Decision::Reject { next: (h * proposal.max(0.2)).max(self.min_step) };
        }
        let next = if proposal >= self.grow_band { h * proposal.min(self.max_growth) } else { h };
        Decision::Accept { next: next.min(self.max_step) }
    }
}

/// What the controller does with an attempt.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Decision {
    /// Keep the step.
    Accept {
        /// The next step (equal to h inside the band).
        next: f64,
    },
    /// Revert the step and retry.
    Reject {
        /// The retry's step.
        next: f64,
    },
}

/// Number of past third-derivative estimates the filter uses (its order).
const ORDER: usize = 3;

/// The controller's state during a run: the filter history, the start and the displacement
/// scale. Buffers are allocated once, at the start of the run.
pub(super) struct Controller {
    pub(super) options: AdaptiveStep,
    /// 1 / dof_scale.
    inv_scale: Vec<f64>,
    q0: Vec<f64>,
    /// Physical acceleration at the start of the step being attempted.
    acc_n: Vec<f64>,
    /// `j` of the last accepted steps, newest first.
    history: [Vec<f64>; ORDER],
    filled: usize,
    /// The displacement scale R.
    scale: f64,
    /// The span T of the run.
    span: f64,
    /// Scaled displacement of the last attempt.
    trial_displacement: f64,
}

fn scaled_norm(x: impl Iterator<Item = f64>) -> f64 {
    x.fold(0.0f64, |m, v| m.max(v.abs()))
}

impl Controller {
    /// The state at the start `(q₀, q̇₀, q̈₀)` of a run of span `span`.
    pub(super) fn new(
        options: AdaptiveStep,
        system: &dyn SecondOrderSystem,
        (q0, v0, acc0): (&[f64], &[f64], &[f64]),
        span: f64,
    ) -> Self {
        let n = q0.len();
        let inv_scale: Vec<f64> = (0..n).map(|i| 1.0 / system.dof_scale(i)).collect();
        let v = scaled_norm(v0.iter().zip(&inv_scale).map(|(v, s)| v * s));
        let a = scaled_norm(acc0.iter().zip(&inv_scale).map(|(a, s)| a * s));
        let prior = (v * span + 0.5 * a * span * span).min(1.0);
        Self {
            options,
            inv_scale,
            q0: q0.to_vec(),
            acc_n: acc0.to_vec(),
            history: std::array::from_fn(|_| vec![0.0; n]),
            filled: 0,
            scale: prior,
            span,
            trial_displacement: 0.0,
        }
    }

    /// Whether the filter still fills its history (fewer than three accepted steps).
    pub(super) fn filling(&self) -> bool {
        self.filled < ORDER
    }

    /// The estimate of an attempt of step `h` that reached `(q, q̈)`, over its tolerance.
    pub(super) fn ratio(&mut self, h: f64, q: &[f64], acc: &[f64]) -> f64 {
        let rho = self.options.model.rho_inf;
        let order = self.filled.min(ORDER);
        // (1 + ρ z⁻¹)^order / (1 + ρ)^order: binomial weights.
        let mut w = [1.0, 0.0, 0.0, 0.0];
        for k in 0..order {
            for i in (1..=k + 1).rev() {
                w[i] += rho * w[i - 1];
            }
        }
        let norm = (1.0 + rho).powi(order as i32);
        let mut est = 0.0f64;
        let mut disp = 0.0f64;
        for i in 0..q.len() {
            let mut j = w[0] * (acc[i] - self.acc_n[i]) / h;
            for (k, past) in self.history.iter().take(order).enumerate() {
                j += w[k + 1] * past[i];
            }
            est = est.max((j / norm * self.inv_scale[i]).abs());
            disp = disp.max(((q[i] - self.q0[i]) * self.inv_scale[i]).abs());
        }
        self.trial_displacement = disp;
        let est = self.options.model.error_constant.abs() * h * h * h * est;
        let tolerance = self.options.accuracy * self.scale.max(disp) * h / self.span;
        if est == 0.0 {
            0.0
        } else {
            est / tolerance
        }
    }

    /// The attempt of step `h` that reached `q̈` was accepted: shift the history.
    pub(super) fn accepted(&mut self, h: f64, acc: &[f64]) {
        self.history.rotate_right(1);
        for ((j, a), an) in self.history[0].iter_mut().zip(acc).zip(&self.acc_n) {
            *j = (a - an) / h;
        }
        self.acc_n.copy_from_slice(acc);
        self.filled += 1;
        self.scale = self.scale.max(self.trial_displacement);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn control() -> AdaptiveStep {
        AdaptiveStep::new(0.01, ErrorModel::generalized_alpha(0.8).unwrap(), 1e-6, 1.0)
    }

    #[test]
    fn hysteresis_band_keeps_the_step() {
        let c = control();
        // Inside the band (proposal 0.8/√ε between 1/… and 1.5): h unchanged, bitwise.
        for ratio in [1.0, 0.9, 0.5, 0.3] {
            assert_eq!(c.decide(0.01, ratio), Decision::Accept { next: 0.01 }, "ratio {ratio}");
        }
        // Proposal ≥ 1.5 (ε ≤ (0.8/1.5)² = 0.284): grows, at most 2×.
        match c.decide(0.01, 0.25) {
            Decision::Accept { next } => assert!((next - 0.016).abs() < 1e-15, "{next}"),
            d => panic!("{d:?}"),
        }
        assert_eq!(c.decide(0.01, 1e-6), Decision::Accept { next: 0.02 });
        assert_eq!(c.decide(0.01, 0.0), Decision::Accept { next: 0.02 });
        assert_eq!(c.decide(0.8, 0.0), Decision::Accept { next: 1.0 }, "capped at max_step");
        // Above the tolerance: rejected, the retry meets it (with the safety), at least h/5.
        match c.decide(0.01, 4.0) {
            Decision::Reject { next } => assert!((next - 0.004).abs() < 1e-15, "{next}"),
            d => panic!("{d:?}"),
        }
        assert_eq!(c.decide(0.01, 1e6), Decision::Reject { next: 0.002 });
        assert_eq!(c.decide(2e-6, 1e6), Decision::Reject { next: 1e-6 }, "not below min_step");
    }

    struct Unit;
    impl SecondOrderSystem for Unit {
        fn dof(&self) -> usize {
            1
        }
        fn pattern(&self) -> crate::Pattern<'_> {
            crate::Pattern { col_ptr: &[0, 1], row_idx: &[0] }
        }
        fn mass(&self) -> &[f64] {
            &[1.0]
        }
        fn evaluate(
            &mut self,
            _: &[f64],
            _: &[f64],
            _: f64,
            _: crate::Request,
            _: &mut crate::Evaluation,
        ) -> Result<(), crate::SystemError> {
            Ok(())
        }
    }

    /// Ratios of the steps of an acceleration history `acc(n)` at step h, from the fourth on.
    fn ratios(acc: impl Fn(f64) -> f64, h: f64) -> Vec<f64> {
        let c = control();
        let mut ctl = Controller::new(c, &Unit, (&[0.0], &[0.0], &[acc(0.0)]), 1.0);
        let mut out = Vec::new();
        for n in 1..40 {
            let a = [acc(n as f64)];
            let r = ctl.ratio(h, &[2.0], &a);
            if !ctl.filling() {
                out.push(r);
            }
            ctl.accepted(h, &a);
        }
        out
    }

    #[test]
    fn the_filter_removes_content_on_the_damped_root() {
        // Generalized-α's triple root at Ω → ∞ is λ = −ρ∞: any content (a + b n + c n²)(−ρ∞)ⁿ in
        // the accelerations — a damped stiff mode, 10⁶ times the smooth part here — leaves the
        // filtered estimate as it is without it, while the raw estimate would be ~10⁶ larger.
        let h = 1e-3;
        let smooth = |n: f64| 6.0 * n * h;
        let stiff = |n: f64| 1e6 * (1.0 + n + 0.1 * n * n) * (-0.8f64).powi(n as i32);
        let quiet = ratios(smooth, h);
        let noisy = ratios(|n| smooth(n) + stiff(n), h);
        for (q, r) in quiet.iter().zip(&noisy) {
            assert!(((r - q) / q).abs() < 1e-6, "{r} against {q}");
        }
        // Smooth content passes: q⃛ = 6 ⇒ the ratio is C h³ · 6 / (accuracy · R · h / T), R = 2.
        let c = ErrorModel::generalized_alpha(0.8).unwrap().error_constant;
        let expected = c * h * h * 6.0 / (0.01 * 2.0);
        assert!((quiet[5] - expected).abs() < 1e-3 * expected, "{} against {expected}", quiet[5]);
    }

    #[test]
    fn error_models_of_the_schemes() {
        let m = ErrorModel::newmark(0.25, 0.5);
        assert!((m.rho_inf - 1.0).abs() < 1e-12 && (m.error_constant - 1.0 / 12.0).abs() < 1e-15);
        // γ = 0.6, β = ¼(γ + ½)²: the dissipative Newmark rule, ρ∞ = |(γ − ½ − … )| < 1.
        let d = ErrorModel::newmark(0.3025, 0.6);
        assert!(d.rho_inf < 1.0 && d.rho_inf > 0.5, "{d:?}");
        let a = ErrorModel::generalized_alpha(0.8).unwrap();
        assert!((a.error_constant - (0.25 * (10.0f64 / 9.0).powi(2) - 1.0 / 6.0)).abs() < 1e-12);
        assert!(ErrorModel::generalized_alpha(1.5).is_err());
        let mut bad = control();
        bad.grow_band = 3.0;
        assert!(bad.validate().is_err());
        bad = control();
        bad.accuracy = 1.0;
        assert!(bad.validate().is_err());
    }
}
