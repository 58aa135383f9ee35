//! Anderson acceleration of modified Newton (Walker & Ni, SIAM J. Numer. Anal. 49, 2011, type II).
//!
//! Modified Newton on a held factorization is the fixed-point iteration `q ← q + f(q)` with
//! `f(q) = −S₀⁻¹ R(q) / f`: it converges linearly, at a rate set by how far the held `S₀` is
//! from the current tangent. Anderson mixing keeps the last `m` differences of iterates and of
//! their increments and takes, each iteration, the combination of them whose predicted increment
//! is least,
//!
//! ```text
//! γ = argmin ‖W (f_k − ΔF γ)‖₂,   q_{k+1} = q_k + f_k − (ΔX + ΔF) γ,
//! ```
//!
//! (`W` the DOF scaling of the convergence test). It costs `O(m² n)` flops an iteration — a few
//! per cent of one residual — and no evaluation, and turns the rotating sheet's slow contraction
//! into a secant (multi-Broyden) update of `S₀`, so a factorization survives more iterations and
//! steps. The history restarts with every factorization and every step attempt: the fixed-point
//! map changes with either.

/// Anderson mixing state of one factorization's iterations; buffers are allocated once.
#[derive(Debug, Clone)]
pub(crate) struct Anderson {
    depth: usize,
    /// Differences of iterates `ΔX` (column `j` at `j n .. (j+1) n`), a ring of `depth` columns.
    dx: Vec<f64>,
    /// Differences of increments `ΔF`, same layout.
    df: Vec<f64>,
    /// Weighted, orthonormalised `ΔF` (scratch for the least-squares problem).
    q: Vec<f64>,
    /// The previous increment `f_{k−1}` and the step that left `q_{k−1}` for `q_k`.
    prev_f: Vec<f64>,
    prev_step: Vec<f64>,
    /// Stored columns, and the ring slot of the next one.
    cols: usize,
    next: usize,
    has_prev: bool,
}

/// Columns whose weighted increment difference keeps less than this fraction of its norm after
/// orthogonalisation against the newer ones are dropped (the least-squares problem would be
/// ill-conditioned; Walker & Ni §5 drop or restart for the same reason).
const DROP_TOLERANCE: f64 = 1e-8;

/// An accelerated step longer than this multiple of the plain increment is not trusted; the plain
/// increment is taken and the history restarted.
const MAX_STEP_RATIO: f64 = 10.0;

impl Anderson {
    /// Mixing over the last `depth` iterations for `n` unknowns (`depth = 0`: plain iteration).
    pub(crate) fn new(n: usize, depth: usize) -> Self {
        let m = depth * n;
        Self {
            depth,
            dx: vec![0.0; m],
            df: vec![0.0; m],
            q: vec![0.0; m],
            prev_f: vec![0.0; if depth > 0 { n } else { 0 }],
            prev_step: vec![0.0; if depth > 0 { n } else { 0 }],
            cols: 0,
            next: 0,
            has_prev: false,
        }
    }

    /// Forget the history (new factorization or new attempt).
    pub(crate) fn restart(&mut self) {
        self.cols = 0;
        self.next = 0;
        self.has_prev = false;
    }

    /// Replaces the plain increment `f` (in `step`) by the accelerated step; `weight` is the DOF
    /// scaling `1/s_i`. Returns whether the step was changed.
    pub(crate) fn mix(&mut self, step: &mut [f64], weight: &[f64]) -> bool {
        if self.depth == 0 {
            return false;
        }
        let n = step.len();
        if self.has_prev {
            let base = self.next * n;
            for i in 0..n {
                self.df[base + i] = step[i] - self.prev_f[i];
                self.dx[base + i] = self.prev_step[i];
            }
            self.next = (self.next + 1) % self.depth;
            self.cols = (self.cols + 1).min(self.depth);
        }
        self.prev_f.copy_from_slice(step);
        self.has_prev = true;
        let changed = self.cols > 0 && self.accelerate(step, weight);
        self.prev_step.copy_from_slice(step);
        changed
    }

    /// `step ← f − (ΔX + ΔF) γ` with γ from a modified Gram–Schmidt QR of `W ΔF`, newest column
    /// first; `false` (step untouched, history restarted) when no column is usable or the step
    /// is not trusted.
    fn accelerate(&mut self, step: &mut [f64], weight: &[f64]) -> bool {
        let n = step.len();
        let mut gamma = [0.0f64; MAX_DEPTH];
        let mut r = [[0.0f64; MAX_DEPTH]; MAX_DEPTH];
        let mut rhs = [0.0f64; MAX_DEPTH];
        let mut kept = [usize::MAX; MAX_DEPTH];
        let mut k = 0;
        for age in 0..self.cols {
            let slot = (self.next + self.depth - 1 - age) % self.depth;
            let (done, cur) = self.q.split_at_mut(k * n);
            let cur = &mut cur[..n];
            let col = &self.df[slot * n..(slot + 1) * n];
            for i in 0..n {
                cur[i] = col[i] * weight[i];
            }
            let norm0 = dot(cur, cur).sqrt();
            for (j, rj) in r.iter_mut().enumerate().take(k) {
                let qj = &done[j * n..(j + 1) * n];
                rj[k] = dot(qj, cur);
                axpy(-rj[k], qj, cur);
            }
            let norm = dot(cur, cur).sqrt();
            // (NaN norms are dropped too.)
            if norm.is_nan() || norm <= DROP_TOLERANCE * norm0 {
                continue;
            }
            cur.iter_mut().for_each(|x| *x /= norm);
            r[k][k] = norm;
            kept[k] = slot;
            k += 1;
        }
        if k == 0 {
            self.restart();
            return false;
        }
        for (j, rj) in rhs.iter_mut().enumerate().take(k) {
            let qj = &self.q[j * n..(j + 1) * n];
            *rj = (0..n).map(|i| qj[i] * step[i] * weight[i]).sum();
        }
        for j in (0..k).rev() {
            let s: f64 = ((j + 1)..k).map(|l| r[j][l] * gamma[l]).sum();
            gamma[j] = (rhs[j] - s) / r[j][j];
        }
        let plain = weighted_max(step, weight);
        let mut longest = 0.0f64;
        for i in 0..n {
            let mut s = step[i];
            for j in 0..k {
                let slot = kept[j];
                s -= gamma[j] * (self.dx[slot * n + i] + self.df[slot * n + i]);
            }
            longest = longest.max((s * weight[i]).abs());
            self.q[i] = s;
        }
        if longest.is_nan() || longest > MAX_STEP_RATIO * plain {
            self.restart();
            self.prev_f.copy_from_slice(step);
            self.has_prev = true;
            return false;
        }
        step.copy_from_slice(&self.q[..n]);
        true
    }
}

/// Largest supported depth (the small least-squares arrays live on the stack).
pub(crate) const MAX_DEPTH: usize = 8;

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn axpy(c: f64, x: &[f64], y: &mut [f64]) {
    y.iter_mut().zip(x).for_each(|(y, x)| *y += c * x);
}

fn weighted_max(x: &[f64], w: &[f64]) -> f64 {
    x.iter().zip(w).map(|(x, w)| (x * w).abs()).fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Modified Newton `x ← x − S₀⁻¹ (A x − b)` on a linear 3×3 problem with a poor `S₀` (the
    /// diagonal of `A`): Anderson with depth ≥ n reaches the solution in n + 1 iterations
    /// (it is then a Krylov method, Walker & Ni Thm. 2.2); the plain iteration is still far off.
    fn run(depth: usize, iterations: usize) -> f64 {
        let a = [[4.0, 1.5, 0.8], [1.5, 3.0, 1.2], [0.8, 1.2, 2.0]];
        let b = [1.0, -2.0, 0.5];
        let x_star = solve3(a, b);
        let mut x = [0.0; 3];
        let w = [1.0; 3];
        let mut acc = Anderson::new(3, depth);
        for _ in 0..iterations {
            let mut f = [0.0; 3];
            for i in 0..3 {
                let ax: f64 = (0..3).map(|j| a[i][j] * x[j]).sum();
                f[i] = -(ax - b[i]) / a[i][i];
            }
            acc.mix(&mut f, &w);
            for i in 0..3 {
                x[i] += f[i];
            }
        }
        (0..3).map(|i| (x[i] - x_star[i]).abs()).fold(0.0, f64::max)
    }

    fn solve3(a: [[f64; 3]; 3], b: [f64; 3]) -> [f64; 3] {
        let det = |m: [[f64; 3]; 3]| {
            m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
                + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
        };
        let d = det(a);
        let mut x = [0.0; 3];
        for (k, xk) in x.iter_mut().enumerate() {
            let mut m = a;
            for i in 0..3 {
                m[i][k] = b[i];
            }
            *xk = det(m) / d;
        }
        x
    }

    #[test]
    fn anderson_solves_a_linear_problem_in_n_plus_one_iterations() {
        let plain = run(0, 4);
        let mixed = run(3, 4);
        assert!(plain > 1e-2, "plain Jacobi-like iteration {plain}");
        // Exact in exact arithmetic; 1e-12 leaves room for the QR's rounding on O(1) data.
        assert!(mixed < 1e-12, "Anderson(3) after 4 iterations {mixed}");
        // A shallower history still beats the plain iteration by orders of magnitude.
        // Shallower histories: each column of history helps (measured after 6 iterations:
        // plain 4.1e-2, depth 1 1.6e-2, depth 2 4.6e-4).
        let (d0, d1, d2) = (run(0, 6), run(1, 6), run(2, 6));
        assert!(d1 < 0.5 * d0 && d2 < 0.05 * d1, "{d0} {d1} {d2}");
    }

    #[test]
    fn restart_forgets_the_history() {
        let mut acc = Anderson::new(2, 2);
        let w = [1.0; 2];
        let mut f = [1.0, 0.0];
        assert!(!acc.mix(&mut f, &w));
        let mut f = [0.5, 0.1];
        assert!(acc.mix(&mut f, &w));
        acc.restart();
        let mut f = [0.25, 0.0];
        assert!(!acc.mix(&mut f, &w), "the first increment after a restart is taken as it is");
        assert_eq!(f, [0.25, 0.0]);
    }
}
