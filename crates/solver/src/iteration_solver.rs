//! The linear solver of the Newton iterations: Cholesky first, Bunch–Kaufman LBLᵀ where the
//! symmetric part is not positive definite, LU where the matrix is far from symmetric.
//!
//! [`IterationSolver`] factorizes the iteration matrix with the method of
//! [`FactorizationMethod`]. With [`FactorizationMethod::Cholesky`] (the default) each numeric
//! factorization is tried as a supernodal LLᵀ of the symmetric part ([`SparseCholesky`]); when a
//! pivot is not positive — statics past a limit point, a snap-through, a large step that lets
//! geometric softening win, a compressed facet's buckling modes — that factorization is redone
//! as an intranodal Bunch–Kaufman LBLᵀ on the same symbolic analysis (about the cost of the
//! LLᵀ), and where that meets a zero pivot as a sparse LU of the full matrix (built on first
//! need, then reused). Each fallback is counted ([`SolverCounts`]) so `summary.json` can report
//! it. A matrix whose skew part is larger than [`SKEW_LIMIT`] of its
//! largest entry (regularised friction, follower loads) is redone as LU too: Newton with the
//! symmetric part of such a matrix converges only linearly. The rate stiffness of crease
//! dampers (a relative skew of ~1e-12) stays on the Cholesky path. The next factorization tries
//! Cholesky again.

use crate::cholesky::SparseCholesky;
use crate::linear::{check_values, inverse_norm1_estimate, norm1, FactorizationKind, SparseLu};
use crate::{Pattern, SolverError};

/// Largest relative skew `max |S_ij − S_ji| / max |S_ij|` that the Cholesky path accepts; above
/// it the factorization is redone as LU of the full matrix and counted as an LU fallback.
pub const SKEW_LIMIT: f64 = 1e-6;

/// How the iteration matrix is factorized.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub enum FactorizationMethod {
    /// Supernodal LLᵀ of `½(S + Sᵀ)` with AMD ordering; LU of S for any factorization whose
    /// matrix is not positive definite (default).
    #[default]
    Cholesky,
    /// Sparse LU of S with partial pivoting (COLAMD ordering) for every factorization.
    Lu,
}

/// Which factorization currently holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FactorPath {
    /// The Cholesky factor of the symmetric part.
    Cholesky,
    /// The Bunch–Kaufman LBLᵀ factor of the symmetric part (it was not positive definite).
    Lblt,
    /// The LU factors of the full matrix.
    Lu,
}

/// Work counts of an [`IterationSolver`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SolverCounts {
    /// Numeric factorizations requested (successful or not).
    pub factorizations: usize,
    /// Successful Cholesky factorizations.
    pub cholesky: usize,
    /// Factorizations redone as LBLᵀ of the symmetric part because it was not positive definite.
    pub lblt_fallbacks: usize,
    /// Factorizations redone as LU of the full matrix: far from symmetric, or an LBLᵀ with a
    /// zero pivot.
    pub lu_fallbacks: usize,
    /// Solves performed (including those of the condition estimate).
    pub solves: usize,
}

/// Factorize-once, solve-many linear solver for a fixed pattern (see the [module docs](self)).
#[derive(Debug)]
pub struct IterationSolver {
    n: usize,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    lu_kind: FactorizationKind,
    cholesky: Option<SparseCholesky>,
    lu: Option<SparseLu>,
    path: Option<FactorPath>,
    norm1: f64,
    /// Largest relative skew part of the matrices the Cholesky path factorized (what it dropped).
    max_skew: f64,
    counts: SolverCounts,
    work: [Vec<f64>; 2],
}

impl IterationSolver {
    /// Symbolic analysis of `pattern` (size `dof`) for `method`; `lu_kind` is the LU variant used
    /// by [`FactorizationMethod::Lu`] and by the fallback. A structurally unsymmetric pattern
    /// uses LU throughout.
    pub fn new(
        dof: usize,
        pattern: Pattern<'_>,
        method: FactorizationMethod,
        lu_kind: FactorizationKind,
    ) -> Result<Self, SolverError> {
        crate::linear::validate_pattern(dof, pattern)?;
        let cholesky = match method {
            FactorizationMethod::Cholesky => match SparseCholesky::new(dof, pattern) {
                Ok(c) => Some(c),
                Err(SolverError::InvalidPattern(_)) => None,
                Err(e) => return Err(e),
            },
            FactorizationMethod::Lu => None,
        };
        let lu = if cholesky.is_none() { Some(SparseLu::with_kind(dof, pattern, lu_kind)?) } else { None };
        Ok(Self {
            n: dof,
            col_ptr: pattern.col_ptr.to_vec(),
            row_idx: pattern.row_idx.to_vec(),
            lu_kind,
            cholesky,
            lu,
            path: None,
            norm1: 0.0,
            max_skew: 0.0,
            counts: SolverCounts::default(),
            work: [vec![0.0; dof], vec![0.0; dof]],
        })
    }

    /// Matrix size.
    pub fn dof(&self) -> usize {
        self.n
    }

    /// Whether a valid factorization is held.
    pub fn is_factored(&self) -> bool {
        self.path.is_some()
    }

    /// Which factorization holds, if any.
    pub fn path(&self) -> Option<FactorPath> {
        self.path
    }

    /// The Cholesky solver (its ordering, fill and flops), if the method uses one.
    pub fn cholesky(&self) -> Option<&SparseCholesky> {
        self.cholesky.as_ref()
    }

    /// Work counts so far.
    pub fn counts(&self) -> SolverCounts {
        self.counts
    }

    /// Numeric factorizations requested so far.
    pub fn factorizations(&self) -> usize {
        self.counts.factorizations
    }

    /// Solves performed so far.
    pub fn solves(&self) -> usize {
        self.counts.solves
    }

    /// 1-norm of the last factorized matrix.
    pub fn norm1(&self) -> f64 {
        self.norm1
    }

    /// Largest relative skew part `max |S_ij − S_ji| / max |S_ij|` of the matrices factorized on
    /// the Cholesky path so far: the size of what the symmetric factorization left out.
    pub fn max_relative_skew(&self) -> f64 {
        self.max_skew
    }

    /// Drops the current factorization.
    pub fn invalidate(&mut self) {
        self.path = None;
    }

    /// Numeric factorization of the matrix with `values` on the pattern (Cholesky first when the
    /// method allows it, LU otherwise or on a non-positive pivot).
    pub fn factorize(&mut self, values: &[f64]) -> Result<(), SolverError> {
        self.path = None;
        check_values(values, self.row_idx.len())?;
        self.counts.factorizations += 1;
        self.norm1 = norm1(&self.col_ptr, values);
        if let Some(ch) = self.cholesky.as_mut() {
            let skew = ch.symmetrize(values);
            self.max_skew = self.max_skew.max(skew);
            // A matrix far from symmetric goes to LU without a numeric Cholesky it would not use.
            if skew <= SKEW_LIMIT {
                match ch.factorize_symmetrized() {
                    Ok(()) => {
                        self.counts.cholesky += 1;
                        self.path = Some(FactorPath::Cholesky);
                        return Ok(());
                    }
                    Err(SolverError::NotPositiveDefinite(_)) => {}
                    Err(e) => return Err(e),
                }
                // Symmetric but indefinite: Bunch–Kaufman on the same analysis, LU if it
                // meets a zero pivot.
                self.counts.lblt_fallbacks += 1;
                if ch.factorize_symmetrized_lblt().is_ok() {
                    self.path = Some(FactorPath::Lblt);
                    return Ok(());
                }
            }
            self.counts.lu_fallbacks += 1;
        }
        let lu = match self.lu.as_mut() {
            Some(lu) => lu,
            None => {
                let pattern = Pattern { col_ptr: &self.col_ptr, row_idx: &self.row_idx };
                self.lu.insert(SparseLu::with_kind(self.n, pattern, self.lu_kind)?)
            }
        };
        lu.factorize(values)?;
        self.path = Some(FactorPath::Lu);
        Ok(())
    }

    /// Solves `S x = rhs` in place with the held factorization (for the Cholesky path, S is the
    /// symmetric part).
    pub fn solve_in_place(&mut self, rhs: &mut [f64]) -> Result<(), SolverError> {
        self.solve_with(rhs, false)
    }

    fn solve_with(&mut self, rhs: &mut [f64], transpose: bool) -> Result<(), SolverError> {
        let result = match (self.path, self.cholesky.as_mut(), self.lu.as_mut()) {
            (Some(FactorPath::Cholesky | FactorPath::Lblt), Some(ch), _) => ch.solve_in_place(rhs),
            (Some(FactorPath::Lu), _, Some(lu)) if transpose => lu.solve_transpose_in_place(rhs),
            (Some(FactorPath::Lu), _, Some(lu)) => lu.solve_in_place(rhs),
            _ => Err(SolverError::Factorization("solve requested without a valid factorization".into())),
        };
        if result.is_ok() {
            self.counts.solves += 1;
        }
        result
    }

    /// Estimate of the 1-norm condition number of the factorized matrix
    /// ([`inverse_norm1_estimate`]; for the Cholesky path, of the symmetric part). No allocation.
    pub fn condition_estimate(&mut self) -> Result<f64, SolverError> {
        if self.path.is_none() {
            return Err(SolverError::Factorization("condition estimate requested without a factorization".into()));
        }
        let [mut x, mut y] = std::mem::take(&mut self.work);
        let result = inverse_norm1_estimate(&mut x, &mut y, |v, transpose| self.solve_with(v, transpose));
        self.work = [x, y];
        Ok(self.norm1 * result?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A = [[4, 1, 0], [1, s, 1], [0, 1, 2]] with s chosen by the test, plus `skew` on (0, 1).
    fn matrix(s: f64, skew: f64) -> (Vec<usize>, Vec<usize>, Vec<f64>) {
        (vec![0, 2, 5, 7], vec![0, 1, 0, 1, 2, 1, 2], vec![4.0, 1.0, 1.0 + skew, s, 1.0, 1.0, 2.0])
    }

    fn apply(v: &[f64], x: [f64; 3]) -> [f64; 3] {
        let (cp, ri) = ([0, 2, 5, 7], [0, 1, 0, 1, 2, 1, 2]);
        let mut y = [0.0; 3];
        for j in 0..3 {
            for k in cp[j]..cp[j + 1] {
                y[ri[k]] += v[k] * x[j];
            }
        }
        y
    }

    /// The default solver (Cholesky first) on a CSC pattern.
    fn cholesky_first(cp: &[usize], ri: &[usize]) -> IterationSolver {
        IterationSolver::new(
            cp.len() - 1,
            Pattern { col_ptr: cp, row_idx: ri },
            FactorizationMethod::Cholesky,
            FactorizationKind::Auto,
        )
        .unwrap()
    }

    fn solve(method: FactorizationMethod, s: f64, skew: f64) -> (IterationSolver, [f64; 3], [f64; 3]) {
        let (cp, ri, v) = matrix(s, skew);
        let mut solver =
            IterationSolver::new(3, Pattern { col_ptr: &cp, row_idx: &ri }, method, FactorizationKind::Auto).unwrap();
        solver.factorize(&v).unwrap();
        let x_true = [1.0, -2.0, 0.5];
        let mut x = apply(&v, x_true);
        solver.solve_in_place(&mut x).unwrap();
        (solver, x, x_true)
    }

    #[test]
    fn positive_definite_takes_cholesky() {
        let (solver, x, x_true) = solve(FactorizationMethod::Cholesky, 5.0, 0.0);
        assert_eq!(solver.path(), Some(FactorPath::Cholesky));
        assert_eq!(
            solver.counts(),
            SolverCounts { factorizations: 1, cholesky: 1, lblt_fallbacks: 0, lu_fallbacks: 0, solves: 1 }
        );
        for i in 0..3 {
            approx::assert_abs_diff_eq!(x[i], x_true[i], epsilon = 1e-14);
        }
    }

    #[test]
    fn symmetric_indefinite_falls_back_to_lblt() {
        // s = −3: the leading 2×2 block has determinant −13 < 0.
        let (solver, x, x_true) = solve(FactorizationMethod::Cholesky, -3.0, 0.0);
        assert_eq!(solver.path(), Some(FactorPath::Lblt));
        assert_eq!((solver.counts().lblt_fallbacks, solver.counts().lu_fallbacks), (1, 0));
        for i in 0..3 {
            approx::assert_abs_diff_eq!(x[i], x_true[i], epsilon = 1e-13);
        }
    }

    /// A symmetric matrix whose LBLᵀ meets a zero pivot goes on to LU (both fallbacks counted);
    /// a singular one fails there too.
    #[test]
    fn singular_symmetric_tries_lblt_then_lu_and_fails() {
        let (cp, ri) = (vec![0, 2, 4], vec![0, 1, 0, 1]);
        let mut solver = cholesky_first(&cp, &ri);
        // LBLᵀ's probe solve finds the zero pivot; LU takes over, and its solve reports the
        // singular matrix.
        let _ = solver.factorize(&[1.0, 1.0, 1.0, 1.0]);
        assert_eq!((solver.counts().lblt_fallbacks, solver.counts().lu_fallbacks), (1, 1));
        assert_eq!(solver.path(), Some(FactorPath::Lu));
        let mut x = vec![1.0, 2.0];
        assert!(matches!(solver.solve_in_place(&mut x), Err(SolverError::SingularMatrix)));
    }

    /// A larger symmetric indefinite matrix (a 1-D Laplacian shifted into the middle of its
    /// spectrum, pivots of both signs): LBLᵀ solves it to rounding.
    #[test]
    fn shifted_laplacian_is_solved_by_lblt() {
        let n: usize = 60;
        let (mut cp, mut ri, mut v) = (vec![0], vec![], vec![]);
        for j in 0..n {
            for i in j.saturating_sub(1)..(j + 2).min(n) {
                ri.push(i);
                v.push(if i == j { 2.0 - 1.5 } else { -1.0 });
            }
            cp.push(ri.len());
        }
        let mut solver = cholesky_first(&cp, &ri);
        solver.factorize(&v).unwrap();
        assert_eq!(solver.path(), Some(FactorPath::Lblt));
        let x_true: Vec<f64> = (0..n).map(|i| (0.3 * i as f64).sin()).collect();
        let mut b = vec![0.0; n];
        for j in 0..n {
            for k in cp[j]..cp[j + 1] {
                b[ri[k]] += v[k] * x_true[j];
            }
        }
        solver.solve_in_place(&mut b).unwrap();
        // Eigenvalues 0.5 − 2cos(kπ/61): from −1.5 to 2.5, smallest modulus ≈ 0.04, so the
        // condition number is ≈ 60 and 1e-11 is a thousand times the expected error.
        for (x, t) in b.iter().zip(&x_true) {
            approx::assert_abs_diff_eq!(*x, *t, epsilon = 1e-11);
        }
    }

    #[test]
    fn nonsymmetric_indefinite_falls_back_to_exact_lu() {
        let (solver, x, x_true) = solve(FactorizationMethod::Cholesky, -3.0, 0.7);
        assert_eq!(solver.path(), Some(FactorPath::Lu));
        for i in 0..3 {
            approx::assert_abs_diff_eq!(x[i], x_true[i], epsilon = 1e-13);
        }
    }

    #[test]
    fn large_skew_falls_back_to_exact_lu() {
        // A definite matrix with a skew part of 0.4 / 5 of its largest entry: LU solves A itself.
        let (solver, x, x_true) = solve(FactorizationMethod::Cholesky, 5.0, 0.4);
        assert_eq!(solver.path(), Some(FactorPath::Lu));
        assert_eq!(solver.counts().lu_fallbacks, 1);
        for i in 0..3 {
            approx::assert_abs_diff_eq!(x[i], x_true[i], epsilon = 1e-13);
        }
    }

    #[test]
    fn nonsymmetric_definite_solves_the_symmetric_part() {
        // Below SKEW_LIMIT, Cholesky solves ½(A + Aᵀ) x = b: not A's solution, which is what
        // Newton tolerates.
        let skew = 0.5 * SKEW_LIMIT;
        let (solver, x, x_true) = solve(FactorizationMethod::Cholesky, 5.0, skew);
        assert_eq!(solver.path(), Some(FactorPath::Cholesky));
        let (_, _, mut sym) = matrix(5.0, 0.0);
        sym[1] = 1.0 + 0.5 * skew;
        sym[2] = 1.0 + 0.5 * skew;
        let b = apply(&matrix(5.0, skew).2, x_true);
        let back = apply(&sym, x);
        for i in 0..3 {
            approx::assert_abs_diff_eq!(back[i], b[i], epsilon = 1e-13);
        }
        // LU solves A itself.
        let (lu, x_lu, _) = solve(FactorizationMethod::Lu, 5.0, skew);
        assert_eq!(lu.path(), Some(FactorPath::Lu));
        for i in 0..3 {
            approx::assert_abs_diff_eq!(x_lu[i], x_true[i], epsilon = 1e-14);
        }
    }

    #[test]
    fn condition_estimate_on_both_paths() {
        let cp = [0, 1, 2, 3];
        let ri = [0, 1, 2];
        for (values, path) in [([1e3, 1.0, 1e-3], FactorPath::Cholesky), ([1e3, -1.0, 1e-3], FactorPath::Lblt)] {
            let mut s = cholesky_first(&cp, &ri);
            s.factorize(&values).unwrap();
            assert_eq!(s.path(), Some(path));
            approx::assert_relative_eq!(s.condition_estimate().unwrap(), 1e6, max_relative = 1e-12);
        }
    }
}
