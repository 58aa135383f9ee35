//! Small numerical helpers: the rigid-pendulum reference, history comparison, log-log fits.

/// Parameters of the one-degree-of-freedom rigid pendulum (seed §2.3, Fig. 2a).
#[derive(Clone, Copy, Debug)]
pub struct Pendulum {
    /// Length L (m).
    pub length: f64,
    /// Width w (m).
    pub width: f64,
    /// Thickness t (m).
    pub thickness: f64,
    /// Density ρ (kg/m³).
    pub density: f64,
    /// Ground TSDA stiffness k (N·m/rad).
    pub stiffness: f64,
    /// |g| (m/s²).
    pub gravity: f64,
}

impl Pendulum {
    /// The paper's link: 1 m × 0.1 m × 0.01 m steel, k = 1000 N·m/rad.
    pub const PAPER: Pendulum =
        Pendulum { length: 1.0, width: 0.1, thickness: 0.01, density: 7850.0, stiffness: 1000.0, gravity: 9.81 };

    /// Mass m = ρ L w t.
    pub fn mass(&self) -> f64 {
        self.density * self.length * self.width * self.thickness
    }

    /// Moment of inertia about the pivot, I = m (L²/3 + w²/12).
    pub fn inertia(&self) -> f64 {
        self.mass() * (self.length * self.length / 3.0 + self.width * self.width / 12.0)
    }

    /// Tip vertical displacement L sin φ at each of `times` (increasing), from
    /// I φ̈ = −k φ − m g (L/2) cos φ, φ(0) = φ̇(0) = 0, RK4 with steps of at most `h`.
    pub fn tip_vertical(&self, times: &[f64], h: f64) -> Vec<f64> {
        let (m, inertia) = (self.mass(), self.inertia());
        let rhs = |phi: f64, omega: f64| {
            (omega, (-self.stiffness * phi - m * self.gravity * 0.5 * self.length * phi.cos()) / inertia)
        };
        let (mut phi, mut omega, mut t) = (0.0_f64, 0.0_f64, 0.0_f64);
        let mut out = Vec::with_capacity(times.len());
        for &target in times {
            while t < target - 1e-12 {
                let dt = h.min(target - t);
                let (k1p, k1w) = rhs(phi, omega);
                let (k2p, k2w) = rhs(phi + 0.5 * dt * k1p, omega + 0.5 * dt * k1w);
                let (k3p, k3w) = rhs(phi + 0.5 * dt * k2p, omega + 0.5 * dt * k2w);
                let (k4p, k4w) = rhs(phi + dt * k3p, omega + dt * k3w);
                phi += dt / 6.0 * (k1p + 2.0 * k2p + 2.0 * k3p + k4p);
                omega += dt / 6.0 * (k1w + 2.0 * k2w + 2.0 * k3w + k4w);
                t += dt;
            }
            out.push(self.length * phi.sin());
        }
        out
    }
}

/// Linear interpolation of the history (`ts`, `ys`) at `t` (clamped at the ends; `ts` increasing).
pub fn interp(ts: &[f64], ys: &[f64], t: f64) -> f64 {
    if ts.is_empty() {
        return f64::NAN;
    }
    if t <= ts[0] {
        return ys[0];
    }
    if t >= ts[ts.len() - 1] {
        return ys[ys.len() - 1];
    }
    let i = ts.partition_point(|&x| x <= t);
    let (t0, t1, y0, y1) = (ts[i - 1], ts[i], ys[i - 1], ys[i]);
    if t1 <= t0 {
        return y1;
    }
    y0 + (y1 - y0) * (t - t0) / (t1 - t0)
}

/// Difference of a history to a reference history.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Difference {
    /// max |y − y_ref| over the compared times.
    pub max_abs: f64,
    /// RMS of y − y_ref over the compared times.
    pub rms_abs: f64,
    /// Peak-to-peak range of the reference over the compared times.
    pub range: f64,
    /// Number of compared samples.
    pub samples: usize,
}

impl Difference {
    /// max |Δ| in percent of the reference's range.
    pub fn max_pct(&self) -> f64 {
        100.0 * self.max_abs / self.range
    }
    /// RMS Δ in percent of the reference's range.
    pub fn rms_pct(&self) -> f64 {
        100.0 * self.rms_abs / self.range
    }
}

/// Compare the history (`ts`, `ys`) with a reference (`tr`, `yr`) at the history's own sample times
/// that lie inside the reference's time span (the reference is interpolated linearly).
pub fn compare(ts: &[f64], ys: &[f64], tr: &[f64], yr: &[f64]) -> Difference {
    let (Some(&r0), Some(&r1)) = (tr.first(), tr.last()) else {
        return Difference { max_abs: f64::NAN, rms_abs: f64::NAN, range: f64::NAN, samples: 0 };
    };
    let (mut max_abs, mut sq, mut n) = (0.0_f64, 0.0_f64, 0usize);
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for (&t, &y) in ts.iter().zip(ys) {
        if t < r0 - 1e-12 || t > r1 + 1e-12 {
            continue;
        }
        let r = interp(tr, yr, t);
        let d = y - r;
        if !d.is_finite() {
            return Difference { max_abs: f64::INFINITY, rms_abs: f64::INFINITY, range: 1.0, samples: n };
        }
        max_abs = max_abs.max(d.abs());
        sq += d * d;
        n += 1;
    }
    for (&t, &y) in tr.iter().zip(yr) {
        if t >= ts.first().copied().unwrap_or(r0) - 1e-12 && t <= ts.last().copied().unwrap_or(r1) + 1e-12 {
            lo = lo.min(y);
            hi = hi.max(y);
        }
    }
    let range = if hi > lo { hi - lo } else { f64::NAN };
    Difference { max_abs, rms_abs: if n > 0 { (sq / n as f64).sqrt() } else { f64::NAN }, range, samples: n }
}

/// The first of the history's sample times at which it differs from the reference (interpolated
/// linearly) by more than `limit`; `None` if it never does.
pub fn first_departure(ts: &[f64], ys: &[f64], tr: &[f64], yr: &[f64], limit: f64) -> Option<f64> {
    let (&r0, &r1) = (tr.first()?, tr.last()?);
    ts.iter()
        .zip(ys)
        .filter(|(t, _)| **t >= r0 - 1e-12 && **t <= r1 + 1e-12)
        .find(|(t, y)| {
            let d = (**y - interp(tr, yr, **t)).abs();
            d.is_nan() || d > limit
        })
        .map(|(t, _)| *t)
}

/// Least-squares fit of log y = log c + p log x; returns (p, c). Needs ≥ 2 positive points.
pub fn loglog_fit(xs: &[f64], ys: &[f64]) -> Option<(f64, f64)> {
    let pts: Vec<(f64, f64)> =
        xs.iter().zip(ys).filter(|(x, y)| **x > 0.0 && **y > 0.0).map(|(x, y)| (x.ln(), y.ln())).collect();
    if pts.len() < 2 {
        return None;
    }
    let n = pts.len() as f64;
    let mx = pts.iter().map(|p| p.0).sum::<f64>() / n;
    let my = pts.iter().map(|p| p.1).sum::<f64>() / n;
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    if sxx <= 0.0 {
        return None;
    }
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let p = sxy / sxx;
    Some((p, (my - p * mx).exp()))
}

/// Observed convergence factors of successive differences to the finest: d[i] / d[i+1].
pub fn factors(diffs: &[f64]) -> Vec<f64> {
    diffs.windows(2).map(|w| w[0] / w[1]).collect()
}

/// The cheapest (smallest cost) entry whose error is at most `target`.
pub fn cheapest<T>(items: &[T], cost: impl Fn(&T) -> f64, err: impl Fn(&T) -> f64, target: f64) -> Option<&T> {
    items
        .iter()
        .filter(|i| err(i) <= target && cost(i).is_finite())
        .min_by(|a, b| cost(a).partial_cmp(&cost(b)).unwrap_or(std::cmp::Ordering::Equal))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rk4_pendulum_matches_small_angle_limit_and_converges() {
        // With g = 0 the equation is linear: φ ≡ 0. With small gravity and stiff spring the static
        // angle is φ* ≈ −m g L/2 / k and the motion oscillates about it with ω = √(k/I):
        // φ(t) = φ*(1 − cos ωt) to first order.
        let p = Pendulum { gravity: 1e-3, ..Pendulum::PAPER };
        let omega = (p.stiffness / p.inertia()).sqrt();
        let phis = -p.mass() * p.gravity * 0.5 * p.length / p.stiffness;
        let times: Vec<f64> = (0..=100).map(|i| i as f64 * 0.01).collect();
        let y = p.tip_vertical(&times, 1e-4);
        for (t, y) in times.iter().zip(&y) {
            let exact = p.length * (phis * (1.0 - (omega * t).cos())).sin();
            assert!((y - exact).abs() < 1e-6 * phis.abs(), "t {t}: {y} vs {exact}");
        }
        // The paper's case: the RK4 solution at 1e-4 and 1e-5 s agree to < 1e-9 m (4th order).
        let a = Pendulum::PAPER.tip_vertical(&times, 1e-4);
        let b = Pendulum::PAPER.tip_vertical(&times, 1e-5);
        let worst = a.iter().zip(&b).fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()));
        assert!(worst < 1e-9, "RK4 step refinement changed the tip by {worst}");
        let range = b.iter().fold(0.0_f64, |m, y| m.max(y.abs()));
        assert!(range > 0.05 && range < 1.0, "the pendulum swings: {range}");
    }

    #[test]
    fn first_departure_is_the_first_sample_beyond_the_limit() {
        // The reference on a coarser grid, interpolated: y − r = 0, 0, 0.05, 0.2, 0.02 at t = 0…4.
        let (tr, yr) = ([0.0, 2.0, 4.0], [0.0, 2.0, 4.0]);
        let ts = [0.0, 1.0, 2.0, 3.0, 4.0];
        let ys = [0.0, 1.0, 2.05, 3.2, 4.02];
        assert_eq!(first_departure(&ts, &ys, &tr, &yr, 0.1), Some(3.0));
        assert_eq!(first_departure(&ts, &ys, &tr, &yr, 0.01), Some(2.0));
        assert_eq!(first_departure(&ts, &ys, &tr, &yr, 0.5), None);
        // A non-finite sample departs; samples outside the reference's span are not compared.
        assert_eq!(first_departure(&[1.0, 5.0], &[f64::NAN, 9.0], &tr, &yr, 0.5), Some(1.0));
        assert_eq!(first_departure(&[5.0], &[9.0], &tr, &yr, 0.5), None);
    }

    #[test]
    fn interpolation_and_comparison() {
        let ts = [0.0, 1.0, 2.0];
        let ys = [0.0, 2.0, 0.0];
        assert_eq!(interp(&ts, &ys, 0.5), 1.0);
        assert_eq!(interp(&ts, &ys, 1.5), 1.0);
        assert_eq!(interp(&ts, &ys, -1.0), 0.0);
        assert_eq!(interp(&ts, &ys, 3.0), 0.0);
        // A history offset by 0.1 everywhere: max 0.1, RMS 0.1, range 2 → 5 %.
        let tr: Vec<f64> = (0..=20).map(|i| i as f64 * 0.1).collect();
        let yr: Vec<f64> = tr.iter().map(|t| interp(&ts, &ys, *t)).collect();
        let y: Vec<f64> = yr.iter().map(|v| v + 0.1).collect();
        let d = compare(&tr, &y, &tr, &yr);
        assert!((d.max_abs - 0.1).abs() < 1e-12 && (d.rms_abs - 0.1).abs() < 1e-12);
        assert!((d.range - 2.0).abs() < 1e-12 && (d.max_pct() - 5.0).abs() < 1e-9);
        assert_eq!(d.samples, 21);
        // One spike of 0.21 among 21 samples: RMS = 0.21/√21.
        let mut y2 = yr.clone();
        y2[7] += 0.21;
        let d2 = compare(&tr, &y2, &tr, &yr);
        assert!((d2.max_abs - 0.21).abs() < 1e-12);
        assert!((d2.rms_abs - 0.21 / 21f64.sqrt()).abs() < 1e-12);
        // A coarse history compared on its own (coarse) times against a fine reference.
        let d3 = compare(&ts, &ys, &tr, &yr);
        assert_eq!(d3.samples, 3);
        assert!(d3.max_abs < 1e-12);
        // A non-finite history is an infinite error, never a pass.
        let d4 = compare(&ts, &[0.0, f64::NAN, 0.0], &tr, &yr);
        assert!(d4.max_pct().is_infinite());
    }

    #[test]
    fn loglog_fit_recovers_exponent() {
        let xs = [10.0, 100.0, 1000.0, 10000.0];
        let ys: Vec<f64> = xs.iter().map(|x: &f64| 3.0 * x.powf(1.5)).collect();
        let (p, c) = loglog_fit(&xs, &ys).unwrap();
        assert!((p - 1.5).abs() < 1e-12 && (c - 3.0).abs() < 1e-9);
        assert!(loglog_fit(&[1.0], &[1.0]).is_none());
        assert!(loglog_fit(&[2.0, 2.0], &[1.0, 3.0]).is_none());
        assert_eq!(factors(&[8.0, 2.0, 1.0]), vec![4.0, 2.0]);
    }

    #[test]
    fn cheapest_picks_lowest_cost_within_target() {
        let runs = [(1.0, 5.0), (2.0, 0.9), (3.0, 0.5), (0.5, 2.0), (10.0, 0.05)];
        let c = cheapest(&runs, |r| r.0, |r| r.1, 1.0).unwrap();
        assert_eq!(*c, (2.0, 0.9));
        let c = cheapest(&runs, |r| r.0, |r| r.1, 0.1).unwrap();
        assert_eq!(*c, (10.0, 0.05));
        assert!(cheapest(&runs, |r| r.0, |r| r.1, 0.01).is_none());
    }
}
