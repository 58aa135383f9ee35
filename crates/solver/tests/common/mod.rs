//! Hand-written sparse test systems.
#![allow(dead_code)]

use solver::{Evaluation, Pattern, Request, SecondOrderSystem};

/// External forcing of a chain.
#[derive(Clone, Copy, Debug)]
pub enum Forcing {
    /// None.
    None,
    /// `amp · sin(omega t)` on one DOF.
    Sine { dof: usize, amp: f64, omega: f64 },
    /// Static load `t · amp` on one DOF (t is the load factor λ).
    Ramp { dof: usize, amp: f64 },
}

/// Fixed–free chain of masses: spring/damper `s` joins DOF `s−1` (the wall for s = 0) and DOF `s`.
/// Spring force `k δ + k3 δ³ + c δ̇` with δ the elongation. Optional consistent-like mass coupling
/// between neighbours makes M non-diagonal. Tridiagonal CSC pattern.
pub struct Chain {
    pub n: usize,
    pub col_ptr: Vec<usize>,
    pub row_idx: Vec<usize>,
    pub mass: Vec<f64>,
    pub k: Vec<f64>,
    pub k3: Vec<f64>,
    pub c: Vec<f64>,
    /// atan springs: force `ka · atan(δ)` added (softening).
    pub ka: Vec<f64>,
    pub forcing: Forcing,
    /// Return NaN forces when some |q| exceeds this.
    pub nan_above: Option<f64>,
    pub evaluations: usize,
    pub tangent_evaluations: usize,
    /// Corotation groups handed to the solver (`None`: none), e.g. to exercise the corotated
    /// solve in the allocation test (a chain is not objective: the rotation means nothing).
    pub corotation: Option<solver::corotation::Corotation>,
}

impl Chain {
    pub fn new(masses: &[f64], k: &[f64]) -> Self {
        let n = masses.len();
        assert_eq!(k.len(), n);
        let mut col_ptr = vec![0];
        let mut row_idx = vec![];
        for j in 0..n {
            for i in j.saturating_sub(1)..(j + 2).min(n) {
                row_idx.push(i);
            }
            col_ptr.push(row_idx.len());
        }
        let nnz = row_idx.len();
        let mut s = Self {
            n,
            col_ptr,
            row_idx,
            mass: vec![0.0; nnz],
            k: k.to_vec(),
            k3: vec![0.0; n],
            c: vec![0.0; n],
            ka: vec![0.0; n],
            forcing: Forcing::None,
            nan_above: None,
            evaluations: 0,
            tangent_evaluations: 0,
            corotation: None,
        };
        for j in 0..n {
            let p = s.pos(j, j);
            s.mass[p] = masses[j];
        }
        s
    }

    /// Adds a symmetric mass coupling `mu` between neighbours (keeps M SPD if small).
    pub fn with_mass_coupling(mut self, mu: f64) -> Self {
        for j in 1..self.n {
            let (a, b) = (self.pos(j - 1, j), self.pos(j, j - 1));
            self.mass[a] = mu;
            self.mass[b] = mu;
        }
        self
    }

    /// Position of entry (i, j) in the value arrays.
    pub fn pos(&self, i: usize, j: usize) -> usize {
        let first = j.saturating_sub(1);
        assert!(i >= first && i <= j + 1 && i < self.n);
        self.col_ptr[j] + (i - first)
    }

    pub fn nnz(&self) -> usize {
        self.row_idx.len()
    }

    pub fn dense(&self, vals: &[f64]) -> Vec<Vec<f64>> {
        let mut a = vec![vec![0.0; self.n]; self.n];
        for j in 0..self.n {
            for p in self.col_ptr[j]..self.col_ptr[j + 1] {
                a[self.row_idx[p]][j] = vals[p];
            }
        }
        a
    }

    /// Linear stiffness matrix values (k only).
    pub fn linear_stiffness(&self) -> Vec<f64> {
        let mut kv = vec![0.0; self.nnz()];
        for s in 0..self.n {
            self.add_spring(&mut kv, s, self.k[s]);
        }
        kv
    }

    fn add_spring(&self, vals: &mut [f64], s: usize, kt: f64) {
        let p = self.pos(s, s);
        vals[p] += kt;
        if s > 0 {
            let (a, b, c) = (self.pos(s - 1, s - 1), self.pos(s, s - 1), self.pos(s - 1, s));
            vals[a] += kt;
            vals[b] -= kt;
            vals[c] -= kt;
        }
    }

    /// ½vᵀMv + ½qᵀKq for the linear chain.
    pub fn energy(&self, q: &[f64], v: &[f64]) -> f64 {
        let m = self.dense(&self.mass);
        let k = self.dense(&self.linear_stiffness());
        let mut e = 0.0;
        for i in 0..self.n {
            for j in 0..self.n {
                e += 0.5 * (v[i] * m[i][j] * v[j] + q[i] * k[i][j] * q[j]);
            }
        }
        e
    }
}

impl SecondOrderSystem for Chain {
    fn dof(&self) -> usize {
        self.n
    }
    fn pattern(&self) -> Pattern<'_> {
        Pattern { col_ptr: &self.col_ptr, row_idx: &self.row_idx }
    }
    fn mass(&self) -> &[f64] {
        &self.mass
    }
    fn evaluate(
        &mut self,
        q: &[f64],
        v: &[f64],
        t: f64,
        request: Request,
        out: &mut Evaluation,
    ) -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
        self.evaluations += 1;
        out.force.fill(0.0);
        if request.tangent {
            self.tangent_evaluations += 1;
            out.stiffness.fill(0.0);
            out.damping.fill(0.0);
        }
        for s in 0..self.n {
            let (d, dd) = if s == 0 { (q[0], v[0]) } else { (q[s] - q[s - 1], v[s] - v[s - 1]) };
            let f = self.k[s] * d + self.k3[s] * d * d * d + self.c[s] * dd + self.ka[s] * d.atan();
            out.force[s] -= f;
            if s > 0 {
                out.force[s - 1] += f;
            }
            if request.tangent {
                let kt = self.k[s] + 3.0 * self.k3[s] * d * d + self.ka[s] / (1.0 + d * d);
                self.add_spring(&mut out.stiffness, s, kt);
                self.add_spring(&mut out.damping, s, self.c[s]);
            }
        }
        match self.forcing {
            Forcing::None => {}
            Forcing::Sine { dof, amp, omega } => out.force[dof] += amp * (omega * t).sin(),
            Forcing::Ramp { dof, amp } => out.force[dof] += amp * t,
        }
        if let Some(lim) = self.nan_above {
            if q.iter().any(|x| x.abs() > lim) {
                out.force[0] = f64::NAN;
            }
        }
        Ok(())
    }
    fn potential(
        &mut self,
        q: &[f64],
        force: &mut [f64],
    ) -> Result<Option<f64>, Box<dyn std::error::Error + Send + Sync>> {
        // Springs only: damping and forcing are not conservative.
        force.fill(0.0);
        let mut v = 0.0;
        for s in 0..self.n {
            let d = if s == 0 { q[0] } else { q[s] - q[s - 1] };
            v += 0.5 * self.k[s] * d * d
                + 0.25 * self.k3[s] * d.powi(4)
                + self.ka[s] * (d * d.atan() - 0.5 * (1.0 + d * d).ln());
            let f = self.k[s] * d + self.k3[s] * d * d * d + self.ka[s] * d.atan();
            force[s] -= f;
            if s > 0 {
                force[s - 1] += f;
            }
        }
        Ok(Some(v))
    }
    fn corotation(&self) -> Option<solver::corotation::Corotation> {
        self.corotation.clone()
    }
    fn describe_dof(&self, dof: usize) -> String {
        format!("mass {dof} displacement")
    }
}

impl Chain {
    /// Kinetic plus spring energy `½vᵀMv + V(q)` (nonlinear springs included).
    pub fn total_energy(&mut self, q: &[f64], v: &[f64]) -> f64 {
        let mut f = vec![0.0; self.n];
        let pot = self.potential(q, &mut f).unwrap().unwrap();
        let m = self.dense(&self.mass);
        let mut t = 0.0;
        for i in 0..self.n {
            for j in 0..self.n {
                t += 0.5 * v[i] * m[i][j] * v[j];
            }
        }
        t + pot
    }
}

/// Elastic pendulum in the plane: unit point mass on a spring of stiffness `k` and rest length
/// `length` hung from the origin, gravity `g` along −y. Cartesian unknowns (x, y), dense 2×2
/// pattern. With `k` large this is the classic stiff nonlinear test on which the trapezoidal rule
/// loses its energy balance (Simo & Tarnow 1992).
pub struct SpringPendulum {
    pub k: f64,
    pub length: f64,
    pub g: f64,
}

impl SpringPendulum {
    pub fn energy(&self, q: &[f64], v: &[f64]) -> f64 {
        let r = (q[0] * q[0] + q[1] * q[1]).sqrt();
        0.5 * (v[0] * v[0] + v[1] * v[1]) + 0.5 * self.k * (r - self.length).powi(2) + self.g * q[1]
    }
}

impl SecondOrderSystem for SpringPendulum {
    fn dof(&self) -> usize {
        2
    }
    fn pattern(&self) -> Pattern<'_> {
        Pattern { col_ptr: &[0, 2, 4], row_idx: &[0, 1, 0, 1] }
    }
    fn mass(&self) -> &[f64] {
        &[1.0, 0.0, 0.0, 1.0]
    }
    fn evaluate(
        &mut self,
        q: &[f64],
        _v: &[f64],
        _t: f64,
        _request: Request,
        out: &mut Evaluation,
    ) -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
        let r = (q[0] * q[0] + q[1] * q[1]).sqrt();
        let n = [q[0] / r, q[1] / r];
        let s = self.k * (r - self.length);
        out.force[0] = -s * n[0];
        out.force[1] = -s * n[1] - self.g;
        // K = k n nᵀ + (s / r)(I − n nᵀ), column-major on the dense pattern.
        for j in 0..2 {
            for i in 0..2 {
                let delta = if i == j { 1.0 } else { 0.0 };
                out.stiffness[2 * j + i] = self.k * n[i] * n[j] + s / r * (delta - n[i] * n[j]);
            }
        }
        out.damping.fill(0.0);
        Ok(())
    }
    fn potential(
        &mut self,
        q: &[f64],
        force: &mut [f64],
    ) -> Result<Option<f64>, Box<dyn std::error::Error + Send + Sync>> {
        let r = (q[0] * q[0] + q[1] * q[1]).sqrt();
        let s = self.k * (r - self.length);
        force[0] = -s * q[0] / r;
        force[1] = -s * q[1] / r - self.g;
        Ok(Some(0.5 * self.k * (r - self.length).powi(2) + self.g * q[1]))
    }
}

/// Simple pendulum θ̈ = −ω² sin θ (unit inertia).
pub struct Pendulum {
    pub omega2: f64,
}

impl SecondOrderSystem for Pendulum {
    fn dof(&self) -> usize {
        1
    }
    fn pattern(&self) -> Pattern<'_> {
        Pattern { col_ptr: &[0, 1], row_idx: &[0] }
    }
    fn mass(&self) -> &[f64] {
        &[1.0]
    }
    fn evaluate(
        &mut self,
        q: &[f64],
        _v: &[f64],
        _t: f64,
        _request: Request,
        out: &mut Evaluation,
    ) -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
        out.force[0] = -self.omega2 * q[0].sin();
        out.stiffness[0] = self.omega2 * q[0].cos();
        out.damping[0] = 0.0;
        Ok(())
    }
}

/// Least-squares slope of log(err) against log(h).
pub fn loglog_slope(h: &[f64], err: &[f64]) -> f64 {
    let x: Vec<f64> = h.iter().map(|v| v.ln()).collect();
    let y: Vec<f64> = err.iter().map(|v| v.ln()).collect();
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxy: f64 = x.iter().zip(&y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx) * (a - mx)).sum();
    sxy / sxx
}
