//! Energy accounting of a run: the time integrals of damper and external power, and the monitor
//! of the energy balance that notices when the integration created energy.

use serde::{Deserialize, Serialize};

/// Trapezoidal time integrals of the dissipated power and of the external (actuator and load)
/// power over the recorded states.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PowerIntegrals {
    last: Option<(f64, f64, f64)>,
    /// Energy dissipated by the dampers so far (J).
    pub dissipated: f64,
    /// Work done by actuators and loads so far (J).
    pub work: f64,
}

impl PowerIntegrals {
    /// Add the state at `t` with its dissipated and external power (W).
    pub fn add(&mut self, t: f64, dissipated_power: f64, external_power: f64) {
        if let Some((t0, dp0, ep0)) = self.last {
            let dt = t - t0;
            self.dissipated += 0.5 * (dp0 + dissipated_power) * dt;
            self.work += 0.5 * (ep0 + external_power) * dt;
        }
        self.last = Some((t, dissipated_power, external_power));
    }
}

/// Growth beyond this fraction of the energy scale is reported as a warning.
pub const ENERGY_GROWTH_WARNING: f64 = 1e-2;

/// Watches the energy over the run (summary.json `energy_balance`): the largest growth of the
/// mechanical energy (kinetic + elastic + crease + gravity) beyond its initial value plus the
/// external work — which passive dampers can only lower, so growth means the integration created
/// energy — and the largest drift of `total_balance`, both relative to the energy scale (the
/// largest magnitude any term of the balance reaches).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BalanceMonitor {
    initial: Option<(f64, f64)>,
    max_growth: f64,
    max_growth_time: f64,
    max_drift: f64,
    scale: f64,
}

/// What the summary reports of the energy balance.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EnergyBalance {
    /// The energy scale: the largest magnitude any term of the balance reached (J).
    #[serde(rename = "scale_J")]
    pub scale: f64,
    /// Largest growth of the mechanical energy beyond its initial value plus the external work,
    /// relative to the scale.
    pub max_growth: f64,
    /// When that growth was reached (s).
    pub max_growth_time: f64,
    /// Largest drift of `total_balance`, relative to the scale.
    pub max_drift: f64,
    /// A warning when the growth exceeds [`ENERGY_GROWTH_WARNING`] (dynamic runs only).
    pub warning: Option<String>,
}

impl BalanceMonitor {
    /// `mechanical` = kinetic + elastic + crease + gravity; `work` = external work so far;
    /// `total` = the balance; `terms` = every term of it (for the scale).
    pub fn add(&mut self, t: f64, mechanical: f64, work: f64, total: f64, terms: [f64; 6]) {
        let (m0, b0) = *self.initial.get_or_insert((mechanical, total));
        for x in terms {
            if x.is_finite() {
                self.scale = self.scale.max(x.abs());
            }
        }
        let growth = mechanical - m0 - work;
        if growth.is_finite() && growth > self.max_growth {
            self.max_growth = growth;
            self.max_growth_time = t;
        }
        if (total - b0).is_finite() {
            self.max_drift = self.max_drift.max((total - b0).abs());
        }
    }

    fn relative(&self, x: f64) -> f64 {
        if self.scale > 0.0 {
            x / self.scale
        } else {
            0.0
        }
    }

    /// A warning when energy was created beyond [`ENERGY_GROWTH_WARNING`] of the scale.
    pub fn warning(&self) -> Option<String> {
        let g = self.relative(self.max_growth);
        (g > ENERGY_GROWTH_WARNING).then(|| {
            format!(
                "the mechanical energy grew beyond its initial value plus the external work by {g:.2e} of the \
                 energy scale ({:.3e} J, largest at t = {:.6} s): the integration created energy. Try a smaller \
                 time_step, a smaller rho_inf, or newmark with energy_conserving = true (and energy_dissipation \
                 = 0.05 to damp the fast modes; docs/robustness.md)",
                self.max_growth, self.max_growth_time
            )
        })
    }

    /// The summary of the balance; `warn` = whether a growth warning applies (not for static runs,
    /// where the load factor is no time).
    pub fn report(&self, warn: bool) -> EnergyBalance {
        EnergyBalance {
            scale: self.scale,
            max_growth: self.relative(self.max_growth),
            max_growth_time: self.max_growth_time,
            max_drift: self.relative(self.max_drift),
            warning: if warn { self.warning() } else { None },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trapezoidal_integrals() {
        let mut p = PowerIntegrals::default();
        p.add(0.0, 1.0, 2.0);
        p.add(0.5, 3.0, 2.0);
        assert_eq!((p.dissipated, p.work), (1.0, 1.0));
    }

    #[test]
    fn growth_beyond_the_work_warns_and_damping_does_not() {
        let mut m = BalanceMonitor::default();
        m.add(0.0, 1.0, 0.0, 1.0, [1.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        m.add(1.0, 0.5, 0.0, 1.0, [0.5, 0.0, 0.0, 0.0, 0.5, 0.0]);
        assert!(m.warning().is_none(), "damping lowers the energy");
        m.add(2.0, 1.5, 0.0, 2.0, [1.5, 0.0, 0.0, 0.0, 0.5, 0.0]);
        let r = m.report(true);
        assert_eq!((r.scale, r.max_growth_time), (1.5, 2.0));
        assert!((r.max_growth - 0.5 / 1.5).abs() < 1e-15 && r.warning.is_some());
        assert!(m.report(false).warning.is_none());
    }
}
