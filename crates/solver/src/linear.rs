//! Sparse linear algebra: the LU wrapper over faer, the iteration matrix, the condition estimate.
//!
//! # LU beside Cholesky
//!
//! Every implicit scheme in this crate solves with the iteration matrix
//!
//! ```text
//!     S = m·M + d·C + k·K        (design note §7.4: m = (1−α_m)/(β h² (1−α_f)), d = γ/(β h), k = 1)
//! ```
//!
//! on the pattern shared by M, K and C. S is symmetric except for the TSDA rate-stiffness terms
//! (∂Q_tsda/∂q contains the angular-velocity-dependent part of the damper moment) and
//! follower-moment terms, and near snap-through or under compressive membrane stress K — and
//! hence S at large h, or the static tangent — may be **indefinite**. The Newton iterations
//! therefore factorize through [`crate::iteration_solver::IterationSolver`]: a supernodal
//! Cholesky of the symmetric part ([`crate::cholesky`]) where S is positive definite — nearly
//! always in dynamics — and this module's sparse **LU with partial pivoting** (COLAMD column
//! ordering) for the factorizations where it is not, or for every factorization when
//! [`crate::iteration_solver::FactorizationMethod::Lu`] is chosen.
//!
//! # Reuse
//!
//! [`SparseLu::new`] performs the symbolic analysis (fill-reducing column ordering and, for the
//! supernodal variant, the structure of the factors) **once** per pattern. [`SparseLu::factorize`]
//! then computes numeric factorizations as often as needed, reusing the symbolic part, the
//! storage of the factors and a scratch buffer (faer `MemBuffer`/`MemStack`) allocated once in
//! `new`. With the simplicial variant the numeric factorization and the solves allocate nothing
//! once the factor storage has reached its size (first factorization; a change of pivot sequence
//! that increases fill may grow it once more). The supernodal variant of faer allocates a few
//! small temporaries inside each numeric factorization (measured: 7 per factorization on a 40-DOF
//! chain with [`FactorizationKind::Supernodal`]); [`FactorizationKind::Auto`] picks it when the
//! factors are dense enough for BLAS-3 to pay off. Use [`FactorizationKind::Simplicial`] where
//! strictly allocation-free refactorization matters more than speed.

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::lu::partial_pivoting::factor::PartialPivLuParams;
use faer::sparse::linalg::lu::{factorize_symbolic_lu, LuRef, LuSymbolicParams, NumericLu, SymbolicLu};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Spec};

use crate::{Pattern, SolverError};

/// Which variant of faer's sparse LU to use.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub enum FactorizationKind {
    /// Let faer decide from the estimated flop/nnz ratio of the factors (default).
    #[default]
    Auto,
    /// Always the simplicial (column-by-column, left-looking) LU; allocation-free after the first
    /// factorization.
    Simplicial,
    /// Always the supernodal LU.
    Supernodal,
}

/// Coefficients of the iteration matrix `S = mass·M + damping·C + stiffness·K`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IterationCoefficients {
    /// Factor of M.
    pub mass: f64,
    /// Factor of C.
    pub damping: f64,
    /// Factor of K.
    pub stiffness: f64,
}

/// Forms `out = c.mass·M + c.damping·C + c.stiffness·K` value by value on the shared pattern.
/// Allocates nothing. A zero coefficient skips its matrix entirely (so it may hold stale values).
pub fn iteration_matrix(
    coeffs: IterationCoefficients,
    mass: &[f64],
    damping: &[f64],
    stiffness: &[f64],
    out: &mut [f64],
) -> Result<(), SolverError> {
    let n = out.len();
    for (what, len) in
        [("mass values", mass.len()), ("damping values", damping.len()), ("stiffness values", stiffness.len())]
    {
        if len != n {
            return Err(SolverError::DimensionMismatch { what, expected: n, got: len });
        }
    }
    let IterationCoefficients { mass: cm, damping: cd, stiffness: ck } = coeffs;
    match (cd != 0.0, ck != 0.0) {
        (true, true) => {
            for k in 0..n {
                out[k] = cm * mass[k] + cd * damping[k] + ck * stiffness[k];
            }
        }
        (false, true) => {
            for k in 0..n {
                out[k] = cm * mass[k] + ck * stiffness[k];
            }
        }
        (true, false) => {
            for k in 0..n {
                out[k] = cm * mass[k] + cd * damping[k];
            }
        }
        (false, false) => {
            for k in 0..n {
                out[k] = cm * mass[k];
            }
        }
    }
    Ok(())
}

/// Validates a CSC pattern for a square matrix of size `dof`: column pointers, sorted in-range
/// row indices, diagonal present in every column. Returns the position of each diagonal entry.
pub fn validate_pattern(dof: usize, pattern: Pattern<'_>) -> Result<Vec<usize>, SolverError> {
    let Pattern { col_ptr, row_idx } = pattern;
    if dof == 0 {
        return Err(SolverError::InvalidPattern("system has no degrees of freedom".into()));
    }
    if col_ptr.len() != dof + 1 {
        return Err(SolverError::InvalidPattern(format!(
            "col_ptr has length {}, expected dof + 1 = {}",
            col_ptr.len(),
            dof + 1
        )));
    }
    if col_ptr[0] != 0 {
        return Err(SolverError::InvalidPattern("col_ptr[0] must be 0".into()));
    }
    if col_ptr[dof] != row_idx.len() {
        return Err(SolverError::InvalidPattern(format!(
            "col_ptr[dof] = {} but row_idx has length {}",
            col_ptr[dof],
            row_idx.len()
        )));
    }
    let mut diag = Vec::with_capacity(dof);
    for j in 0..dof {
        let (start, end) = (col_ptr[j], col_ptr[j + 1]);
        if start > end {
            return Err(SolverError::InvalidPattern(format!("col_ptr decreases at column {j}")));
        }
        let rows = &row_idx[start..end];
        let mut d = None;
        for (k, &i) in rows.iter().enumerate() {
            if i >= dof {
                return Err(SolverError::InvalidPattern(format!("row index {i} out of range in column {j}")));
            }
            if k > 0 && rows[k - 1] >= i {
                return Err(SolverError::InvalidPattern(format!(
                    "row indices of column {j} are not strictly increasing"
                )));
            }
            if i == j {
                d = Some(start + k);
            }
        }
        match d {
            Some(d) => diag.push(d),
            None => {
                return Err(SolverError::InvalidPattern(format!("diagonal entry of column {j} missing from pattern")))
            }
        }
    }
    Ok(diag)
}

/// Sparse LU of a square matrix with a fixed pattern: symbolic analysis once, numeric
/// factorizations and solves many times, without allocation (see the [module docs](self)).
pub struct SparseLu {
    n: usize,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    symbolic: SymbolicLu<usize>,
    numeric: NumericLu<usize, f64>,
    factored: bool,
    scratch: MemBuffer,
    norm1: f64,
    work_x: Vec<f64>,
    work_y: Vec<f64>,
    factorizations: usize,
    solves: usize,
}

impl std::fmt::Debug for SparseLu {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SparseLu")
            .field("dof", &self.n)
            .field("nnz", &self.row_idx.len())
            .field("factored", &self.factored)
            .field("factorizations", &self.factorizations)
            .field("solves", &self.solves)
            .finish_non_exhaustive()
    }
}

fn lu_params() -> Spec<PartialPivLuParams, f64> {
    Spec::default()
}

impl SparseLu {
    /// Symbolic analysis of `pattern` (size `dof`) with [`FactorizationKind::Auto`].
    pub fn new(dof: usize, pattern: Pattern<'_>) -> Result<Self, SolverError> {
        Self::with_kind(dof, pattern, FactorizationKind::Auto)
    }

    /// Symbolic analysis of `pattern` (size `dof`) with the chosen LU variant.
    pub fn with_kind(dof: usize, pattern: Pattern<'_>, kind: FactorizationKind) -> Result<Self, SolverError> {
        validate_pattern(dof, pattern)?;
        let col_ptr = pattern.col_ptr.to_vec();
        let row_idx = pattern.row_idx.to_vec();
        let threshold = match kind {
            FactorizationKind::Auto => SupernodalThreshold::AUTO,
            FactorizationKind::Simplicial => SupernodalThreshold::FORCE_SIMPLICIAL,
            FactorizationKind::Supernodal => SupernodalThreshold::FORCE_SUPERNODAL,
        };
        let symbolic = {
            let sym = SymbolicSparseColMatRef::new_checked(dof, dof, &col_ptr, None, &row_idx);
            let params = LuSymbolicParams { supernodal_flop_ratio_threshold: threshold, ..Default::default() };
            factorize_symbolic_lu(sym, params).map_err(|e| SolverError::Factorization(format!("{e:?}")))?
        };
        let req = StackReq::or(
            symbolic.factorize_numeric_lu_scratch::<f64>(Par::Seq, lu_params()),
            symbolic.solve_in_place_scratch::<f64>(1, Par::Seq),
        );
        let scratch =
            MemBuffer::try_new(req).map_err(|_| SolverError::Factorization("out of memory for LU scratch".into()))?;
        Ok(Self {
            n: dof,
            col_ptr,
            row_idx,
            symbolic,
            numeric: NumericLu::new(),
            factored: false,
            scratch,
            norm1: 0.0,
            work_x: vec![0.0; dof],
            work_y: vec![0.0; dof],
            factorizations: 0,
            solves: 0,
        })
    }

    /// Matrix size.
    pub fn dof(&self) -> usize {
        self.n
    }

    /// Number of pattern entries.
    pub fn nnz(&self) -> usize {
        self.row_idx.len()
    }

    /// Whether a valid numeric factorization is held.
    pub fn is_factored(&self) -> bool {
        self.factored
    }

    /// Numeric factorizations performed so far (successful or not).
    pub fn factorizations(&self) -> usize {
        self.factorizations
    }

    /// Solves performed so far (including those of the condition estimate).
    pub fn solves(&self) -> usize {
        self.solves
    }

    /// Drops the current numeric factorization (the next solve fails until `factorize`).
    pub fn invalidate(&mut self) {
        self.factored = false;
    }

    /// Numeric LU factorization of the matrix with `values` on the pattern, reusing the symbolic
    /// analysis, the factor storage and the scratch buffer.
    pub fn factorize(&mut self, values: &[f64]) -> Result<(), SolverError> {
        self.factored = false;
        check_values(values, self.row_idx.len())?;
        self.factorizations += 1;
        self.norm1 = norm1(&self.col_ptr, values);
        // The pattern was validated in `with_kind`; `new_checked` re-checks in O(nnz) without
        // allocating.
        let sym = SymbolicSparseColMatRef::new_checked(self.n, self.n, &self.col_ptr, None, &self.row_idx);
        let a = SparseColMatRef::new(sym, values);
        let stack = MemStack::new(&mut self.scratch);
        match self.symbolic.factorize_numeric_lu(&mut self.numeric, a, Par::Seq, stack, lu_params()) {
            Ok(_) => {
                self.factored = true;
                Ok(())
            }
            Err(e) => Err(SolverError::Factorization(format!("{e:?}"))),
        }
    }

    fn check_rhs(&self, rhs: &[f64]) -> Result<(), SolverError> {
        if !self.factored {
            return Err(SolverError::Factorization("solve requested without a valid factorization".into()));
        }
        if rhs.len() != self.n {
            return Err(SolverError::DimensionMismatch { what: "right-hand side", expected: self.n, got: rhs.len() });
        }
        Ok(())
    }

    /// Solves `A x = rhs` in place. Returns [`SolverError::SingularMatrix`] if the result is not
    /// finite.
    pub fn solve_in_place(&mut self, rhs: &mut [f64]) -> Result<(), SolverError> {
        self.solve_with(rhs, false)
    }

    /// Solves `Aᵀ x = rhs` in place.
    pub fn solve_transpose_in_place(&mut self, rhs: &mut [f64]) -> Result<(), SolverError> {
        self.solve_with(rhs, true)
    }

    fn solve_with(&mut self, rhs: &mut [f64], transpose: bool) -> Result<(), SolverError> {
        self.check_rhs(rhs)?;
        self.solves += 1;
        let lu = LuRef::new_unchecked(&self.symbolic, &self.numeric);
        let n = self.n;
        let x = MatMut::from_column_major_slice_mut(rhs, n, 1);
        let stack = MemStack::new(&mut self.scratch);
        if transpose {
            lu.solve_transpose_in_place_with_conj(Conj::No, x, Par::Seq, stack);
        } else {
            lu.solve_in_place_with_conj(Conj::No, x, Par::Seq, stack);
        }
        if rhs.iter().all(|x| x.is_finite()) {
            Ok(())
        } else {
            Err(SolverError::SingularMatrix)
        }
    }

    /// 1-norm of the last factorized matrix.
    pub fn norm1(&self) -> f64 {
        self.norm1
    }

    /// Estimate of the 1-norm condition number κ₁(A) = ‖A‖₁‖A⁻¹‖₁ of the factorized matrix:
    /// Hager's (1984) estimator of ‖A⁻¹‖₁ as refined by Higham (1988, Alg. 4.1; at most 5
    /// iterations, each one solve with A and one with Aᵀ, plus the alternating-sign test vector).
    /// The estimate is a lower bound, usually within a factor of 3. No allocation.
    pub fn condition_estimate(&mut self) -> Result<f64, SolverError> {
        if !self.factored {
            return Err(SolverError::Factorization("condition estimate requested without a factorization".into()));
        }
        let mut x = std::mem::take(&mut self.work_x);
        let mut y = std::mem::take(&mut self.work_y);
        let result = inverse_norm1_estimate(&mut x, &mut y, |v, transpose| self.solve_with(v, transpose));
        self.work_x = x;
        self.work_y = y;
        Ok(self.norm1 * result?)
    }
}

/// The checks every numeric factorization makes: one value per pattern entry, all finite.
pub fn check_values(values: &[f64], nnz: usize) -> Result<(), SolverError> {
    if values.len() != nnz {
        return Err(SolverError::DimensionMismatch { what: "matrix values", expected: nnz, got: values.len() });
    }
    if values.iter().any(|v| !v.is_finite()) {
        return Err(SolverError::Factorization("matrix has non-finite entries".into()));
    }
    Ok(())
}

/// Largest column sum of |values| on a CSC pattern: the matrix 1-norm.
pub fn norm1(col_ptr: &[usize], values: &[f64]) -> f64 {
    col_ptr.windows(2).map(|w| values[w[0]..w[1]].iter().map(|v| v.abs()).sum::<f64>()).fold(0.0, f64::max)
}

/// Hager's (1984) estimator of ‖A⁻¹‖₁ as refined by Higham (1988, Alg. 4.1; at most 5
/// iterations, each one solve with A and one with Aᵀ, plus the alternating-sign test vector).
/// `solve(v, transpose)` overwrites `v` with `A⁻¹v` (or `A⁻ᵀv`); `x` and `y` are scratch of
/// length n. The estimate is a lower bound, usually within a factor of 3. No allocation.
pub fn inverse_norm1_estimate(
    x: &mut [f64],
    y: &mut [f64],
    mut solve: impl FnMut(&mut [f64], bool) -> Result<(), SolverError>,
) -> Result<f64, SolverError> {
    let n = x.len();
    x.fill(1.0 / n as f64);
    let mut est = 0.0f64;
    let mut last_j = usize::MAX;
    for iter in 0..5 {
        y.copy_from_slice(x);
        solve(y, false)?;
        let new_est: f64 = y.iter().map(|v| v.abs()).sum();
        if iter > 0 && new_est <= est {
            break;
        }
        est = new_est;
        for (xi, yi) in x.iter_mut().zip(y.iter()) {
            *xi = if *yi >= 0.0 { 1.0 } else { -1.0 };
        }
        solve(x, true)?;
        let (mut j, mut zmax) = (0, -1.0);
        for (i, zi) in x.iter().enumerate() {
            if zi.abs() > zmax {
                zmax = zi.abs();
                j = i;
            }
        }
        if iter > 0 && j == last_j {
            break;
        }
        last_j = j;
        x.fill(0.0);
        x[j] = 1.0;
    }
    // Higham's extra test vector guards against the estimator's worst cases.
    for (i, xi) in x.iter_mut().enumerate() {
        let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
        *xi = sign * (1.0 + i as f64 / (n.max(2) - 1) as f64);
    }
    solve(x, false)?;
    let alt: f64 = 2.0 * x.iter().map(|v| v.abs()).sum::<f64>() / (3.0 * n as f64);
    Ok(est.max(alt))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 3×3 non-symmetric, indefinite matrix in CSC.
    /// A = [[4, 1, 0], [2, -3, 1], [0, 1, 0.5]]
    fn sample() -> (Vec<usize>, Vec<usize>, Vec<f64>) {
        let col_ptr = vec![0, 2, 5, 7];
        let row_idx = vec![0, 1, 0, 1, 2, 1, 2];
        let vals = vec![4.0, 2.0, 1.0, -3.0, 1.0, 1.0, 0.5];
        (col_ptr, row_idx, vals)
    }

    fn dense(vals: &[f64]) -> [[f64; 3]; 3] {
        let (cp, ri, _) = sample();
        let mut a = [[0.0; 3]; 3];
        for j in 0..3 {
            for k in cp[j]..cp[j + 1] {
                a[ri[k]][j] = vals[k];
            }
        }
        a
    }

    #[test]
    fn lu_solves_nonsymmetric_indefinite_and_refactorizes() {
        for kind in [FactorizationKind::Auto, FactorizationKind::Simplicial, FactorizationKind::Supernodal] {
            let (cp, ri, mut vals) = sample();
            let mut lu = SparseLu::with_kind(3, Pattern { col_ptr: &cp, row_idx: &ri }, kind).unwrap();
            for round in 0..3 {
                lu.factorize(&vals).unwrap();
                let a = dense(&vals);
                let x_true = [1.0, -2.0, 3.0 + round as f64];
                let mut b = [0.0; 3];
                for i in 0..3 {
                    for j in 0..3 {
                        b[i] += a[i][j] * x_true[j];
                    }
                }
                let mut x = b;
                lu.solve_in_place(&mut x).unwrap();
                for i in 0..3 {
                    assert!((x[i] - x_true[i]).abs() < 1e-12, "{kind:?} {x:?}");
                }
                let mut bt = [0.0; 3];
                for i in 0..3 {
                    for j in 0..3 {
                        bt[i] += a[j][i] * x_true[j];
                    }
                }
                lu.solve_transpose_in_place(&mut bt).unwrap();
                for i in 0..3 {
                    assert!((bt[i] - x_true[i]).abs() < 1e-12);
                }
                for v in &mut vals {
                    *v *= 1.5;
                }
                vals[0] += 1.0;
            }
            assert_eq!(lu.factorizations(), 3);
        }
    }

    #[test]
    fn condition_estimate_matches_diagonal() {
        let cp = [0, 1, 2, 3];
        let ri = [0, 1, 2];
        let mut lu = SparseLu::new(3, Pattern { col_ptr: &cp, row_idx: &ri }).unwrap();
        lu.factorize(&[1e3, 1.0, 1e-3]).unwrap();
        let k = lu.condition_estimate().unwrap();
        assert!((k / 1e6 - 1.0).abs() < 1e-12, "{k}");
    }

    #[test]
    fn singular_and_bad_inputs_are_errors() {
        let cp = [0, 1, 2];
        let ri = [0, 1];
        let mut lu = SparseLu::new(2, Pattern { col_ptr: &cp, row_idx: &ri }).unwrap();
        let mut x = [1.0, 1.0];
        assert!(lu.solve_in_place(&mut x).is_err());
        assert!(lu.factorize(&[1.0]).is_err());
        assert!(lu.factorize(&[1.0, f64::NAN]).is_err());
        let r = lu.factorize(&[1.0, 0.0]).and_then(|_| lu.solve_in_place(&mut x));
        assert!(r.is_err());
        // malformed patterns
        assert!(SparseLu::new(2, Pattern { col_ptr: &[0, 1], row_idx: &[0] }).is_err());
        assert!(SparseLu::new(2, Pattern { col_ptr: &[0, 1, 2], row_idx: &[0, 0] }).is_err());
        assert!(SparseLu::new(2, Pattern { col_ptr: &[0, 2, 3], row_idx: &[1, 0, 1] }).is_err());
        assert!(SparseLu::new(2, Pattern { col_ptr: &[0, 1, 2], row_idx: &[0, 5] }).is_err());
        assert!(SparseLu::new(0, Pattern { col_ptr: &[0], row_idx: &[] }).is_err());
    }

    #[test]
    fn iteration_matrix_combines_values() {
        let mut out = [0.0; 3];
        let c = IterationCoefficients { mass: 2.0, damping: 3.0, stiffness: 1.0 };
        iteration_matrix(c, &[1.0, 2.0, 3.0], &[1.0, 0.0, -1.0], &[0.5, 0.5, 0.5], &mut out).unwrap();
        assert_eq!(out, [5.5, 4.5, 3.5]);
        assert!(iteration_matrix(c, &[1.0], &[1.0, 0.0, -1.0], &[0.5, 0.5, 0.5], &mut out).is_err());
    }
}
