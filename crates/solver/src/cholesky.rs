//! Sparse Cholesky (LLᵀ) of the symmetrised iteration matrix, over faer's supernodal solver, and
//! on the same symbolic analysis the intranodal Bunch–Kaufman LBLᵀ for a symmetric part that is
//! not positive definite.
//!
//! The dynamic iteration matrix `S = m·M + d·C + K` is symmetric up to the TSDA rate-stiffness
//! term (the damper moment's dependence on the node frames) and positive definite at the step
//! sizes dynamics uses (`m = O(1/h²)` dominates the geometric softening). [`SparseCholesky`]
//! factorizes its symmetric part `½(S + Sᵀ)`: the solution of Newton's iteration is unchanged (the
//! residual is exact), only the rate of convergence feels the dropped skew part, which is
//! negligible for creases (docs/solver.md measures both).
//!
//! The ordering is AMD on the symmetric pattern (COLAMD, which LU uses, orders for `SᵀS`: more
//! fill and flops) or, from [`NESTED_DISSECTION_MIN_DOF`] unknowns on, nested dissection of the
//! pattern's graph ([`crate::ordering`]) when its factorization needs fewer flops — on Miura-ori
//! sheets from about 30,000 DOF (docs/performance.md). Symbolic analysis — ordering, elimination tree, supernodes — happens once in
//! [`SparseCholesky::new`]; [`SparseCholesky::factorize`] reuses it, the factor storage and one
//! scratch buffer. A non-positive pivot is reported as [`SolverError::NotPositiveDefinite`], so
//! the caller ([`crate::linear::IterationSolver`]) can fall back to LU for that factorization.

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::cholesky::lblt::factor::LbltParams;
use faer::linalg::cholesky::llt::factor::{LltParams, LltRegularization};
use faer::perm::PermRef;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, IntranodeLbltRef, LltRef, SymbolicCholesky, SymmetricOrdering,
};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side, Spec};

use crate::linear::validate_pattern;
use crate::ordering::{factor_flops, nested_dissection};
use crate::{Pattern, SolverError};

/// Sparse LLᵀ of the symmetric part of a matrix with a fixed, structurally symmetric pattern.
pub struct SparseCholesky {
    n: usize,
    /// Lower triangle of the pattern (CSC, diagonal first in each column).
    lower_col_ptr: Vec<usize>,
    lower_row_idx: Vec<usize>,
    /// For each lower entry: the position of (i, j) and of (j, i) in the full pattern's values.
    lower_source: Vec<[usize; 2]>,
    lower_values: Vec<f64>,
    symbolic: SymbolicCholesky<usize>,
    factor: Vec<f64>,
    /// LBLᵀ only: the sub-diagonal of the 2×2 pivot blocks and the pivoting permutation.
    subdiag: Vec<f64>,
    pivot_forward: Vec<usize>,
    pivot_inverse: Vec<usize>,
    /// Right-hand side of the LBLᵀ's probe solve.
    probe: Vec<f64>,
    scratch: MemBuffer,
    held: Held,
    /// Threads of the numeric factorization (the solve stays sequential: it is memory bound).
    par: Par,
    /// Relative skew part of the last matrix factorized.
    last_skew: f64,
    /// The cost of each ordering analysed, the one used first.
    costs: Vec<OrderingCost>,
}

/// Which factor [`SparseCholesky`] holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Held {
    /// None (never factorized, invalidated, or the last factorization failed).
    None,
    /// LLᵀ of the symmetric part.
    Llt,
    /// Intranodal Bunch–Kaufman LBLᵀ of the symmetric part.
    Lblt,
}

/// A fill-reducing ordering of [`SparseCholesky`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ordering {
    /// Approximate minimum degree (faer's AMD).
    Amd,
    /// Nested dissection of the pattern's graph ([`nested_dissection`]).
    NestedDissection,
}

/// What one ordering costs: the factor's stored entries and one numeric factorization's flops.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrderingCost {
    /// The ordering.
    pub ordering: Ordering,
    /// Stored entries of L (supernodal: dense supernode blocks, explicit zeros included).
    pub factor_nnz: usize,
    /// [`factor_flops`] of the factorization.
    pub flops: f64,
}

/// Size from which nested dissection is tried beside AMD: below it the orderings differ little
/// and the second symbolic analysis is not worth its time.
pub const NESTED_DISSECTION_MIN_DOF: usize = 1_000;

/// Symbolic factorization of the lower triangle `lower` of `pattern` with `ordering`, or with AMD
/// and, from [`NESTED_DISSECTION_MIN_DOF`] on, nested dissection: the one with fewer
/// [`factor_flops`]. Also returns the cost of each ordering analysed, the kept one first.
fn symbolic_analysis(
    lower: SymbolicSparseColMatRef<'_, usize>,
    pattern: Pattern<'_>,
    ordering: Option<Ordering>,
) -> Result<(SymbolicCholesky<usize>, Vec<OrderingCost>), SolverError> {
    // faer's AUTO threshold picks the simplicial path for these matrices, which measured 3–16×
    // slower than supernodal on sheets of 375–15,933 DOF (issue #11).
    let params = CholeskySymbolicParams {
        supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SUPERNODAL,
        ..Default::default()
    };
    let analyse = |ordering: Ordering| {
        let (fwd, inv);
        let order = match ordering {
            Ordering::Amd => SymmetricOrdering::Amd,
            Ordering::NestedDissection => {
                (fwd, inv) = nested_dissection(pattern);
                SymmetricOrdering::Custom(PermRef::new_checked(&fwd, &inv, lower.nrows()))
            }
        };
        let symbolic = factorize_symbolic_cholesky(lower, Side::Lower, order, params)
            .map_err(|e| SolverError::Factorization(format!("symbolic Cholesky ({ordering:?}): {e:?}")))?;
        let cost = OrderingCost { ordering, factor_nnz: symbolic.len_val(), flops: factor_flops(&symbolic) };
        Ok::<_, SolverError>((symbolic, cost))
    };
    let candidates = match ordering {
        Some(o) => vec![o],
        None if lower.nrows() < NESTED_DISSECTION_MIN_DOF => vec![Ordering::Amd],
        None => vec![Ordering::Amd, Ordering::NestedDissection],
    };
    let mut best: Option<SymbolicCholesky<usize>> = None;
    let mut costs: Vec<OrderingCost> = Vec::new();
    for o in candidates {
        let (symbolic, cost) = analyse(o)?;
        if costs.first().map_or(true, |kept| cost.flops < kept.flops) {
            best = Some(symbolic);
            costs.insert(0, cost);
        } else {
            costs.push(cost);
        }
    }
    best.map(|b| (b, costs)).ok_or_else(|| SolverError::Factorization("no ordering analysed".into()))
}

/// Factor size (stored entries of L) from which the numeric factorization runs on rayon's
/// threads. Below it the dense supernode updates are too small to pay for the scheduling (the
/// 375-DOF simple fold has ~5e4 entries; a 16×16-cell Miura-ori ~1e7).
pub const PARALLEL_FACTOR_NNZ: usize = 2_000_000;

impl std::fmt::Debug for SparseCholesky {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SparseCholesky")
            .field("dof", &self.n)
            .field("lower_nnz", &self.lower_row_idx.len())
            .field("factor_nnz", &self.factor.len())
            .field("held", &self.held)
            .finish_non_exhaustive()
    }
}

/// Position of each entry's transpose in a CSC pattern, or the first entry whose transpose is
/// missing (the pattern is not structurally symmetric).
pub fn transpose_positions(pattern: Pattern<'_>) -> Result<Vec<usize>, (usize, usize)> {
    let Pattern { col_ptr, row_idx } = pattern;
    let n = col_ptr.len().saturating_sub(1);
    let mut out = vec![usize::MAX; row_idx.len()];
    for j in 0..n {
        for k in col_ptr[j]..col_ptr[j + 1] {
            let i = row_idx[k];
            let column = &row_idx[col_ptr[i]..col_ptr[i + 1]];
            match column.binary_search(&j) {
                Ok(p) => out[k] = col_ptr[i] + p,
                Err(_) => return Err((i, j)),
            }
        }
    }
    Ok(out)
}

impl SparseCholesky {
    /// Symbolic analysis (ordering, supernodal structure) of a structurally symmetric
    /// `pattern` of size `dof`.
    pub fn new(dof: usize, pattern: Pattern<'_>) -> Result<Self, SolverError> {
        Self::with_threads(dof, pattern, None)
    }

    /// [`new`](Self::new) with the factorization's parallelism chosen by the caller
    /// (`Some(true)`: rayon, `Some(false)`: sequential) instead of by [`PARALLEL_FACTOR_NNZ`].
    /// Both give bitwise the same factor: faer's parallel supernodal kernels split the work by
    /// output block, not by the order of the sums (tested).
    pub fn with_threads(dof: usize, pattern: Pattern<'_>, parallel: Option<bool>) -> Result<Self, SolverError> {
        Self::with_options(dof, pattern, parallel, None)
    }

    /// [`with_threads`](Self::with_threads) with the ordering chosen by the caller instead of by
    /// flop count (`None`: the cheaper of AMD and nested dissection, see [`Ordering`]).
    pub fn with_options(
        dof: usize,
        pattern: Pattern<'_>,
        parallel: Option<bool>,
        ordering: Option<Ordering>,
    ) -> Result<Self, SolverError> {
        validate_pattern(dof, pattern)?;
        let mirror = transpose_positions(pattern).map_err(|(i, j)| {
            SolverError::InvalidPattern(format!("pattern is not symmetric: ({j}, {i}) present, ({i}, {j}) missing"))
        })?;
        let mut lower_col_ptr = Vec::with_capacity(dof + 1);
        let mut lower_row_idx = Vec::new();
        let mut lower_source = Vec::new();
        lower_col_ptr.push(0);
        for j in 0..dof {
            for k in pattern.col_ptr[j]..pattern.col_ptr[j + 1] {
                if pattern.row_idx[k] >= j {
                    lower_row_idx.push(pattern.row_idx[k]);
                    lower_source.push([k, mirror[k]]);
                }
            }
            lower_col_ptr.push(lower_row_idx.len());
        }
        let sym = SymbolicSparseColMatRef::new_checked(dof, dof, &lower_col_ptr, None, &lower_row_idx);
        let (symbolic, costs) = symbolic_analysis(sym, pattern, ordering)?;
        let parallel = parallel.unwrap_or(symbolic.len_val() >= PARALLEL_FACTOR_NNZ);
        let par = if parallel { Par::rayon(0) } else { Par::Seq };
        let req = StackReq::any_of(&[
            symbolic.factorize_numeric_llt_scratch::<f64>(par, Spec::<LltParams, f64>::default()),
            symbolic.factorize_numeric_intranode_lblt_scratch::<f64>(par, Spec::<LbltParams, f64>::default()),
            symbolic.solve_in_place_scratch::<f64>(1, Par::Seq),
        ]);
        let scratch = MemBuffer::try_new(req)
            .map_err(|_| SolverError::Factorization("out of memory for Cholesky scratch".into()))?;
        let factor = vec![0.0; symbolic.len_val()];
        let lower_values = vec![0.0; lower_row_idx.len()];
        Ok(Self {
            n: dof,
            lower_col_ptr,
            lower_row_idx,
            lower_source,
            lower_values,
            symbolic,
            factor,
            subdiag: vec![0.0; dof],
            pivot_forward: (0..dof).collect(),
            pivot_inverse: (0..dof).collect(),
            probe: vec![0.0; dof],
            scratch,
            held: Held::None,
            par,
            last_skew: 0.0,
            costs,
        })
    }

    /// Matrix size.
    pub fn dof(&self) -> usize {
        self.n
    }

    /// Stored entries of the factor L.
    pub fn factor_nnz(&self) -> usize {
        self.factor.len()
    }

    /// The fill-reducing ordering chosen by the symbolic analysis.
    pub fn ordering(&self) -> Ordering {
        self.costs[0].ordering
    }

    /// Floating-point operations of one numeric factorization ([`factor_flops`]).
    pub fn factor_flops(&self) -> f64 {
        self.costs[0].flops
    }

    /// Stored entries of the lower triangle of the matrix (diagonal included).
    pub fn lower_nnz(&self) -> usize {
        self.lower_row_idx.len()
    }

    /// The cost of each ordering the symbolic analysis compared, the one used first.
    pub fn ordering_costs(&self) -> &[OrderingCost] {
        &self.costs
    }

    /// Whether a valid factorization is held.
    pub fn is_factored(&self) -> bool {
        self.held != Held::None
    }

    /// Which factor is held.
    pub fn held(&self) -> Held {
        self.held
    }

    /// Drops the current factorization.
    pub fn invalidate(&mut self) {
        self.held = Held::None;
    }

    /// [`relative_skew`](Self::relative_skew) of the matrix last given to
    /// [`factorize`](Self::factorize) (what the symmetric factorization dropped), measured in the
    /// same pass that symmetrises it.
    pub fn last_relative_skew(&self) -> f64 {
        self.last_skew
    }

    /// Largest relative skew part `max |S_ij − S_ji| / max |S_ij|` of `values` on the pattern.
    pub fn relative_skew(&self, values: &[f64]) -> f64 {
        let (mut skew, mut size) = (0.0f64, 0.0f64);
        for &[k, kt] in &self.lower_source {
            skew = skew.max((values[k] - values[kt]).abs());
            size = size.max(values[k].abs());
        }
        if size > 0.0 {
            skew / size
        } else {
            0.0
        }
    }

    /// Numeric LLᵀ of `½(S + Sᵀ)` for the values `values` on the full pattern given to `new`.
    /// Allocates nothing. A non-positive pivot gives [`SolverError::NotPositiveDefinite`].
    pub fn factorize(&mut self, values: &[f64]) -> Result<(), SolverError> {
        self.symmetrize(values);
        self.factorize_symmetrized()
    }

    /// First half of [`factorize`](Self::factorize): drops the held factor, stores `½(S + Sᵀ)`
    /// of `values` and returns its relative skew (also [`last_relative_skew`](Self::last_relative_skew)),
    /// so a caller can decline the numeric factorization of a matrix that is far from symmetric.
    pub fn symmetrize(&mut self, values: &[f64]) -> f64 {
        self.held = Held::None;
        let (mut skew, mut size) = (0.0f64, 0.0f64);
        for (out, &[k, kt]) in self.lower_values.iter_mut().zip(&self.lower_source) {
            *out = if k == kt { values[k] } else { 0.5 * (values[k] + values[kt]) };
            skew = skew.max((values[k] - values[kt]).abs());
            size = size.max(values[k].abs());
        }
        self.last_skew = if size > 0.0 { skew / size } else { 0.0 };
        self.last_skew
    }

    /// Second half of [`factorize`](Self::factorize): the numeric LLᵀ of the matrix stored by
    /// the last [`symmetrize`](Self::symmetrize).
    pub fn factorize_symmetrized(&mut self) -> Result<(), SolverError> {
        let sym = SymbolicSparseColMatRef::new_checked(self.n, self.n, &self.lower_col_ptr, None, &self.lower_row_idx);
        let a = SparseColMatRef::new(sym, &self.lower_values);
        let stack = MemStack::new(&mut self.scratch);
        let result = self.symbolic.factorize_numeric_llt(
            &mut self.factor,
            a,
            Side::Lower,
            LltRegularization::default(),
            self.par,
            stack,
            Spec::default(),
        );
        match result {
            Ok(_) => {
                self.held = Held::Llt;
                Ok(())
            }
            Err(e) => Err(SolverError::NotPositiveDefinite(format!("{e:?}"))),
        }
    }

    /// The numeric intranodal Bunch–Kaufman LBLᵀ of the matrix stored by the last
    /// [`symmetrize`](Self::symmetrize), on the same symbolic analysis as the LLᵀ (pivoting within
    /// supernodes only, so the fill stays that of the ordering). For a symmetric part that is not
    /// positive definite — statics past a limit point, a compressed facet's buckling modes, a
    /// snap-through — at about the cost of the LLᵀ plus one solve. Allocates nothing. A factor
    /// with a zero or non-finite pivot (found by a probe solve) gives
    /// [`SolverError::SingularMatrix`]; the caller then tries LU, whose pivoting is not confined
    /// to supernodes.
    pub fn factorize_symmetrized_lblt(&mut self) -> Result<(), SolverError> {
        self.held = Held::None;
        let sym = SymbolicSparseColMatRef::new_checked(self.n, self.n, &self.lower_col_ptr, None, &self.lower_row_idx);
        let a = SparseColMatRef::new(sym, &self.lower_values);
        let stack = MemStack::new(&mut self.scratch);
        self.symbolic.factorize_numeric_intranode_lblt(
            &mut self.factor,
            &mut self.subdiag,
            &mut self.pivot_forward,
            &mut self.pivot_inverse,
            a,
            Side::Lower,
            self.par,
            stack,
            Spec::default(),
        );
        if !self.factor.iter().chain(&self.subdiag).all(|v| v.is_finite()) {
            return Err(SolverError::SingularMatrix);
        }
        // A zero pivot leaves the factor finite and shows only in a solve: one probe solve.
        self.held = Held::Lblt;
        let mut probe = std::mem::take(&mut self.probe);
        probe.fill(1.0);
        let result = self.solve_in_place(&mut probe);
        self.probe = probe;
        if result.is_err() {
            self.held = Held::None;
        }
        result
    }

    /// Solves `½(S + Sᵀ) x = rhs` in place with the held factorization (LLᵀ or LBLᵀ).
    pub fn solve_in_place(&mut self, rhs: &mut [f64]) -> Result<(), SolverError> {
        if rhs.len() != self.n {
            return Err(SolverError::DimensionMismatch { what: "right-hand side", expected: self.n, got: rhs.len() });
        }
        let x = MatMut::from_column_major_slice_mut(rhs, self.n, 1);
        let stack = MemStack::new(&mut self.scratch);
        match self.held {
            Held::None => {
                return Err(SolverError::Factorization("solve requested without a valid factorization".into()))
            }
            Held::Llt => {
                LltRef::new(&self.symbolic, &self.factor).solve_in_place_with_conj(Conj::No, x, Par::Seq, stack)
            }
            Held::Lblt => {
                let perm = PermRef::new_checked(&self.pivot_forward, &self.pivot_inverse, self.n);
                IntranodeLbltRef::new(&self.symbolic, &self.factor, &self.subdiag, perm).solve_in_place_with_conj(
                    Conj::No,
                    x,
                    Par::Seq,
                    stack,
                )
            }
        }
        if rhs.iter().all(|v| v.is_finite()) {
            Ok(())
        } else {
            Err(SolverError::SingularMatrix)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Tridiagonal 1D Laplacian plus `shift` on the diagonal and `skew` above/below.
    fn tridiagonal(n: usize, shift: f64, skew: f64) -> (Vec<usize>, Vec<usize>, Vec<f64>) {
        let (mut cp, mut ri, mut v) = (vec![0], vec![], vec![]);
        for j in 0..n {
            for i in j.saturating_sub(1)..(j + 2).min(n) {
                ri.push(i);
                v.push(if i == j {
                    2.0 + shift
                } else if i < j {
                    -1.0 + skew
                } else {
                    -1.0 - skew
                });
            }
            cp.push(ri.len());
        }
        (cp, ri, v)
    }

    fn matvec(cp: &[usize], ri: &[usize], v: &[f64], x: &[f64]) -> Vec<f64> {
        let mut y = vec![0.0; x.len()];
        for j in 0..x.len() {
            for k in cp[j]..cp[j + 1] {
                y[ri[k]] += v[k] * x[j];
            }
        }
        y
    }

    /// A `g × g` grid of nodes with `b` unknowns each, every node coupled to its 8 neighbours
    /// (a plate-like stencil): SPD, with dense supernodes once ordered.
    fn grid_blocks(g: usize, b: usize) -> (usize, Vec<usize>, Vec<usize>, Vec<f64>) {
        let n = g * g * b;
        let (mut cp, mut ri, mut v) = (vec![0], vec![], vec![]);
        for j in 0..n {
            let node = j / b;
            let (xj, yj) = ((node % g) as i64, (node / g) as i64);
            let mut rows = vec![];
            for dy in -1..=1i64 {
                for dx in -1..=1i64 {
                    let (x, y) = (xj + dx, yj + dy);
                    if (0..g as i64).contains(&x) && (0..g as i64).contains(&y) {
                        let m = (y as usize) * g + x as usize;
                        rows.extend((0..b).map(|c| m * b + c));
                    }
                }
            }
            rows.sort_unstable();
            for i in rows {
                ri.push(i);
                let h = ((i * 7919 + j * 104_729) % 1000) as f64 / 1000.0;
                v.push(if i == j { 40.0 * b as f64 } else { -0.5 + 0.1 * h });
            }
            cp.push(ri.len());
        }
        // Symmetrise the off-diagonal values (the pattern is symmetric).
        let mirror = transpose_positions(Pattern { col_ptr: &cp, row_idx: &ri }).unwrap();
        let sym: Vec<f64> = (0..v.len()).map(|k| 0.5 * (v[k] + v[mirror[k]])).collect();
        (n, cp, ri, sym)
    }

    #[test]
    fn parallel_factorization_is_bitwise_the_sequential_one() {
        // 40 × 40 nodes × 9 unknowns = 14,400 DOF: supernodes of hundreds of columns, so faer's
        // parallel kernels really split the work.
        let (n, cp, ri, v) = grid_blocks(40, 9);
        let pattern = Pattern { col_ptr: &cp, row_idx: &ri };
        let mut seq = SparseCholesky::with_threads(n, pattern, Some(false)).unwrap();
        let mut par = SparseCholesky::with_threads(n, pattern, Some(true)).unwrap();
        seq.factorize(&v).unwrap();
        par.factorize(&v).unwrap();
        assert!(seq.factor_nnz() > 1_000_000, "factor too small to test threads: {}", seq.factor_nnz());
        assert!(seq.factor.iter().zip(&par.factor).all(|(a, b)| a.to_bits() == b.to_bits()), "factors differ");
        let rhs: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin()).collect();
        let (mut a, mut b) = (rhs.clone(), rhs);
        seq.solve_in_place(&mut a).unwrap();
        par.solve_in_place(&mut b).unwrap();
        assert!(a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()), "solutions differ");
    }

    #[test]
    fn keeps_the_cheaper_ordering_and_both_solve() {
        // 20 × 20 nodes × 9 unknowns = 3,600 DOF: above NESTED_DISSECTION_MIN_DOF.
        let (n, cp, ri, v) = grid_blocks(20, 9);
        let pattern = Pattern { col_ptr: &cp, row_idx: &ri };
        let auto = SparseCholesky::new(n, pattern).unwrap();
        let costs = auto.ordering_costs();
        assert_eq!(costs.len(), 2);
        assert!(costs[0].flops <= costs[1].flops, "{costs:?}");
        assert_eq!(
            (auto.ordering(), auto.factor_flops(), auto.factor_nnz()),
            (costs[0].ordering, costs[0].flops, costs[0].factor_nnz)
        );
        let x_true: Vec<f64> = (0..n).map(|i| (i as f64 * 0.11).cos()).collect();
        let b = matvec(&cp, &ri, &v, &x_true);
        for ordering in [Ordering::Amd, Ordering::NestedDissection] {
            let mut ch = SparseCholesky::with_options(n, pattern, None, Some(ordering)).unwrap();
            assert_eq!(ch.ordering(), ordering);
            assert_eq!(ch.ordering_costs().len(), 1);
            let cost = costs.iter().find(|c| c.ordering == ordering).unwrap();
            assert_eq!((ch.factor_nnz(), ch.factor_flops()), (cost.factor_nnz, cost.flops));
            // The factor holds at least the matrix's lower triangle.
            assert!(ch.factor_nnz() >= ch.lower_nnz());
            ch.factorize(&v).unwrap();
            let mut x = b.clone();
            ch.solve_in_place(&mut x).unwrap();
            // Diagonally dominant (diagonal 360 against 80 off-diagonal entries of ≤ 0.5 per
            // column): κ < 2, so the solution is good to a few ulps of its entries (≤ 1).
            for (a, e) in x.iter().zip(&x_true) {
                approx::assert_abs_diff_eq!(a, e, epsilon = 1e-13);
            }
        }
    }

    #[test]
    fn small_systems_use_amd_only() {
        let (cp, ri, _) = tridiagonal(50, 1.0, 0.0);
        let ch = SparseCholesky::new(50, Pattern { col_ptr: &cp, row_idx: &ri }).unwrap();
        assert_eq!(ch.ordering(), Ordering::Amd);
        assert_eq!(ch.ordering_costs().len(), 1);
    }

    #[test]
    fn solves_spd_and_refactorizes() {
        let n = 30;
        for shift in [0.1, 1.0, 10.0] {
            let (cp, ri, v) = tridiagonal(n, shift, 0.0);
            let mut ch = SparseCholesky::new(n, Pattern { col_ptr: &cp, row_idx: &ri }).unwrap();
            ch.factorize(&v).unwrap();
            let x_true: Vec<f64> = (0..n).map(|i| (i as f64 * 0.3).sin()).collect();
            let mut x = matvec(&cp, &ri, &v, &x_true);
            ch.solve_in_place(&mut x).unwrap();
            for (a, b) in x.iter().zip(&x_true) {
                // κ ≤ 4/shift + 1 ≤ 41: residual-level error of 1e-13 relative is ample.
                approx::assert_abs_diff_eq!(a, b, epsilon = 1e-12);
            }
        }
    }

    #[test]
    fn factorizes_the_symmetric_part() {
        let n = 12;
        let (cp, ri, v) = tridiagonal(n, 1.0, 0.3);
        let (_, _, sym) = tridiagonal(n, 1.0, 0.0);
        let mut ch = SparseCholesky::new(n, Pattern { col_ptr: &cp, row_idx: &ri }).unwrap();
        approx::assert_relative_eq!(ch.relative_skew(&v), 0.6 / 3.0, max_relative = 1e-14);
        ch.factorize(&v).unwrap();
        assert_eq!(ch.last_relative_skew(), ch.relative_skew(&v));
        let x_true = vec![1.0; n];
        let mut x = matvec(&cp, &ri, &sym, &x_true);
        ch.solve_in_place(&mut x).unwrap();
        for a in &x {
            approx::assert_abs_diff_eq!(*a, 1.0, epsilon = 1e-12);
        }
    }

    #[test]
    fn indefinite_matrix_is_reported_not_solved() {
        let n = 10;
        let (cp, ri, v) = tridiagonal(n, -3.0, 0.0);
        let mut ch = SparseCholesky::new(n, Pattern { col_ptr: &cp, row_idx: &ri }).unwrap();
        assert!(matches!(ch.factorize(&v), Err(SolverError::NotPositiveDefinite(_))));
        assert!(!ch.is_factored());
        let mut x = vec![1.0; n];
        assert!(ch.solve_in_place(&mut x).is_err());
    }

    #[test]
    fn unsymmetric_pattern_is_rejected() {
        // [[1, 0], [1, 1]]: (1, 0) present, (0, 1) missing.
        let r = SparseCholesky::new(2, Pattern { col_ptr: &[0, 2, 3], row_idx: &[0, 1, 1] });
        assert!(matches!(r, Err(SolverError::InvalidPattern(_))));
    }
}
