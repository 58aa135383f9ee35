//! `[integrator]`: the time integrator (or static solve) and its Newton settings.

use super::cursor::{Cx, V};
use super::types::{IntegratorKind, IntegratorSettings, NewtonKind};
use crate::error::Result;
use crate::units::Dimension;
use serde::Deserialize;
use toml::Spanned;

/// `[integrator]` as written.
#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawIntegrator {
    pub kind: V,
    pub rho_inf: V,
    pub beta: V,
    pub gamma: V,
    pub time_step: V,
    pub duration: V,
    pub load_steps: V,
    pub newton: V,
    pub tolerance: V,
    pub max_iterations: V,
    pub max_step_halvings: V,
    pub max_backtracks: V,
    pub corotate: V,
    pub adaptive: V,
    pub accuracy: V,
    pub energy_conserving: V,
    pub energy_dissipation: V,
}

impl RawIntegrator {
    /// Every key with its value, for the kind checks.
    fn keys(&self) -> [(&'static str, &V); 17] {
        [
            ("kind", &self.kind),
            ("rho_inf", &self.rho_inf),
            ("beta", &self.beta),
            ("gamma", &self.gamma),
            ("time_step", &self.time_step),
            ("duration", &self.duration),
            ("load_steps", &self.load_steps),
            ("newton", &self.newton),
            ("tolerance", &self.tolerance),
            ("max_iterations", &self.max_iterations),
            ("max_step_halvings", &self.max_step_halvings),
            ("max_backtracks", &self.max_backtracks),
            ("corotate", &self.corotate),
            ("adaptive", &self.adaptive),
            ("accuracy", &self.accuracy),
            ("energy_conserving", &self.energy_conserving),
            ("energy_dissipation", &self.energy_dissipation),
        ]
    }
}

/// The keys every kind has.
const COMMON: [&str; 7] =
    ["kind", "newton", "tolerance", "max_iterations", "max_step_halvings", "max_backtracks", "corotate"];

/// `[integrator]` with its line, being read.
struct Table<'a> {
    line: usize,
    r: &'a RawIntegrator,
}

/// Read `[integrator]`: the kind and its parameters, then the Newton settings.
pub(crate) fn read(cx: &Cx, raw: &Spanned<RawIntegrator>) -> Result<IntegratorSettings> {
    let t = Table { line: cx.line(raw), r: raw.get_ref() };
    let kind = cx.choice(
        "integrator.kind",
        cx.req("integrator.kind", &t.r.kind, t.line, "generalized-alpha | newmark | static")?,
        &["generalized-alpha", "newmark", "static"],
    )?;
    let (kind, time_step, duration, adaptive) = match kind {
        "generalized-alpha" => {
            t.only(cx, kind, &["rho_inf", "time_step", "duration", "adaptive", "accuracy"])?;
            let rho_inf =
                t.fraction(cx, "rho_inf", &t.r.rho_inf, 0.8, |x| (0.0..=1.0).contains(&x), "must lie in [0, 1]")?;
            let (dt, d, a) = t.dynamic(cx)?;
            (IntegratorKind::GeneralizedAlpha { rho_inf }, dt, d, a)
        }
        "newmark" => {
            let extra = [
                "beta",
                "gamma",
                "time_step",
                "duration",
                "adaptive",
                "accuracy",
                "energy_conserving",
                "energy_dissipation",
            ];
            t.only(cx, kind, &extra)?;
            let kind = t.newmark(cx)?;
            let (dt, d, a) = t.dynamic(cx)?;
            (kind, dt, d, a)
        }
        _ => {
            t.only(cx, kind, &["load_steps"])?;
            let load_steps = t.count(cx, "load_steps", &t.r.load_steps, 1, 1_000_000)?.unwrap_or(1);
            (IntegratorKind::Static { load_steps }, 0.0, 0.0, None)
        }
    };
    t.settings(cx, kind, (time_step, duration, adaptive))
}

impl Table<'_> {
    /// No key of another kind.
    fn only(&self, cx: &Cx, kind: &str, extra: &[&'static str]) -> Result<()> {
        let allowed: Vec<&str> = COMMON.iter().chain(extra).copied().collect();
        cx.only("integrator", kind, &self.r.keys(), &allowed)
    }

    /// An optional dimensionless parameter `name` (default `default`) that must pass `ok`.
    fn fraction(&self, cx: &Cx, name: &str, v: &V, default: f64, ok: fn(f64) -> bool, req: &str) -> Result<f64> {
        v.as_ref().map_or(Ok(default), |v| cx.checked(&format!("integrator.{name}"), v, Dimension::NONE, ok, req))
    }

    /// An optional count `name` in `lo..=hi`.
    fn count(&self, cx: &Cx, name: &str, v: &V, lo: u64, hi: u64) -> Result<Option<usize>> {
        v.as_ref().map(|v| cx.integer(&format!("integrator.{name}"), cx.line(v), v.get_ref(), lo, hi)).transpose()
    }

    /// Time step, duration and step control (the accuracy of an adaptive run) of the dynamic kinds.
    fn dynamic(&self, cx: &Cx) -> Result<(f64, f64, Option<f64>)> {
        let (line, r) = (self.line, self.r);
        let dt =
            cx.required_positive("integrator.time_step", &r.time_step, line, "e.g. \"0.1 ms\"", Dimension::TIME)?;
        let dur_v = cx.req("integrator.duration", &r.duration, line, "e.g. \"0.5 s\"")?;
        let duration = cx.positive("integrator.duration", dur_v, Dimension::TIME)?;
        if dt > duration {
            return Err(cx.invalid(
                "integrator.time_step",
                cx.line(r.time_step.as_ref().unwrap_or(dur_v)),
                "must not exceed the duration",
            ));
        }
        let adaptive = cx.boolean("integrator.adaptive", &r.adaptive, false)?;
        if let (Some(v), false) = (&r.accuracy, adaptive) {
            return Err(cx.invalid(
                "integrator.accuracy",
                cx.line(v),
                "needs adaptive = true (it is the target of the adaptive step control)",
            ));
        }
        let accuracy =
            self.fraction(cx, "accuracy", &r.accuracy, DEFAULT_ACCURACY, |x| x > 0.0 && x < 1.0, "must lie in (0, 1)")?;
        Ok((dt, duration, adaptive.then_some(accuracy)))
    }

    /// Newmark's β and γ, and its energy-conserving (or -decaying) mean-value form.
    fn newmark(&self, cx: &Cx) -> Result<IntegratorKind> {
        let r = self.r;
        let beta = self.fraction(cx, "beta", &r.beta, 0.25, |x| x > 0.0 && x <= 0.5, "must lie in (0, 0.5]")?;
        let gamma = self.fraction(cx, "gamma", &r.gamma, 0.5, |x| (0.5..=1.0).contains(&x), "must lie in [0.5, 1]")?;
        let energy_conserving = cx.boolean("integrator.energy_conserving", &r.energy_conserving, false)?;
        if energy_conserving && (beta != 0.25 || gamma != 0.5) {
            let at = r.energy_conserving.as_ref().map_or(self.line, |v| cx.line(v));
            return Err(cx.invalid(
                "integrator.energy_conserving",
                at,
                format!(
                    "the energy-conserving form is average acceleration (beta = 0.25, gamma = 0.5), \
                     got beta = {beta}, gamma = {gamma}"
                ),
            ));
        }
        if let (Some(v), false) = (&r.energy_dissipation, energy_conserving) {
            return Err(cx.invalid(
                "integrator.energy_dissipation",
                cx.line(v),
                "needs energy_conserving = true (it is the decay of the energy-conserving form)",
            ));
        }
        let energy_dissipation = self.fraction(
            cx,
            "energy_dissipation",
            &r.energy_dissipation,
            0.0,
            |x| (0.0..=0.5).contains(&x),
            "must lie in [0, 0.5]",
        )?;
        Ok(IntegratorKind::Newmark { beta, gamma, energy_conserving, energy_dissipation })
    }

    /// The Newton settings every kind has, with the kind's step data.
    fn settings(&self, cx: &Cx, kind: IntegratorKind, step: (f64, f64, Option<f64>)) -> Result<IntegratorSettings> {
        let r = self.r;
        let newton = match &r.newton {
            // Modified Newton (docs/solver.md): with the mass-scaled residual test it matches full
            // Newton on every validated scene, including the stiff rigid pendulum, at a third of the cost.
            None => NewtonKind::Modified,
            Some(v) => match cx.choice("integrator.newton", v, &["full", "modified"])? {
                "full" => NewtonKind::Full,
                _ => NewtonKind::Modified,
            },
        };
        let default_tolerance = match kind {
            IntegratorKind::Newmark { energy_conserving: true, .. } => MEAN_VALUE_TOLERANCE,
            _ => DEFAULT_TOLERANCE,
        };
        let tolerance = self.fraction(
            cx,
            "tolerance",
            &r.tolerance,
            default_tolerance,
            |x| x > 0.0 && x < 1.0,
            "must lie in (0, 1)",
        )?;
        Ok(IntegratorSettings {
            kind,
            time_step: step.0,
            duration: step.1,
            adaptive: step.2.is_some(),
            accuracy: step.2.unwrap_or(DEFAULT_ACCURACY),
            newton,
            tolerance,
            max_iterations: self.count(cx, "max_iterations", &r.max_iterations, 1, 10_000)?.unwrap_or(25),
            max_step_halvings: self.count(cx, "max_step_halvings", &r.max_step_halvings, 0, 60)?.unwrap_or(8),
            max_backtracks: self.count(cx, "max_backtracks", &r.max_backtracks, 0, 60)?,
            corotate: cx.boolean("integrator.corotate", &r.corotate, true)?,
        })
    }
}

/// Default relative accuracy of an adaptive run (`integrator.accuracy`): the 1 % answer the
/// work-precision study aims at (docs/performance.md).
pub const DEFAULT_ACCURACY: f64 = 0.01;

/// Default Newton tolerance (scaled increment and residual) of a scene. Chosen from the
/// validated scenes' data (docs/solver.md): against full Newton at 1e-10, modified Newton at 1e-6
/// (Anderson-mixed, refreshes deferred to the residual) moves the main job's marker history by
/// 1.1e-6 and its fold angle by 6.5e-6 of their ranges, the rigid pendulum's tip by 1.8e-6. At
/// 1e-5 the rigid pendulum's tip moves 2.9e-4 of its range, more than the 1e-4 a default may.
pub const DEFAULT_TOLERANCE: f64 = 1e-6;

/// Default Newton tolerance of the energy-conserving and energy-decaying Newmark forms
/// (`energy_conserving = true`): their energy balance holds to the Newton tolerance, and it drifts
/// in proportion to it — on the undamped soft pendulum of `validation/stress/long-run.toml`, 1 s:
/// 9.3e-9, 7.5e-10 and 4.6e-11 J at 1e-6, 1e-7 and 1e-8, for 10,618, 10,939 and 11,367 Newton
/// iterations. A scene that asks for a conserving scheme asks for the balance: 1e-8.
pub const MEAN_VALUE_TOLERANCE: f64 = 1e-8;
