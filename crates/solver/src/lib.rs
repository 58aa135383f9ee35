//! # solver — time integration and static equilibrium of second-order systems
//!
//! This crate owns the numerical machinery that advances a second-order system
//!
//! ```text
//!     M q̈ = Q(q, q̇, t),          M constant, symmetric positive definite,
//!     K = −∂Q/∂q,  C = −∂Q/∂q̇    (tangents, may be non-symmetric),
//! ```
//!
//! in time, and that solves its static equilibrium `Q(q, 0, λ) = 0`. It knows nothing of ANCF
//! plates, creases or scenes: a model enters only through the [`SecondOrderSystem`] trait
//! (design note `ancf-thin-plate.md` §7.1).
//!
//! What lives here:
//!
//! * [`linear`] — the sparse LU wrapper over faer: symbolic analysis once per pattern, numeric
//!   factorizations many times, in-place solves into preallocated scratch, the iteration matrix
//!   `S = m·M + d·C + k·K` on the shared pattern, and a 1-norm condition estimate.
//! * [`cholesky`] — sparse supernodal LLᵀ (AMD ordering) of the symmetrised iteration matrix.
//! * [`corotation`] — groups of 3-vector unknowns that turn together
//!   ([`SecondOrderSystem::corotation`]), so that modified Newton solves with its held
//!   factorization rotated to the current iterate, `T S₀⁻¹ Tᵀ`.
//! * [`ordering`] — nested dissection of the pattern's graph, and the flop count by which the
//!   Cholesky keeps it or AMD.
//! * [`iteration_solver`] — the solver the Newton iterations use: Cholesky first, LU for any
//!   factorization whose matrix is not positive definite, with counts of each path.
//! * [`integrator`] — the [`Integrator`](integrator::Integrator) trait, the Newmark family
//!   ([`Newmark`](integrator::Newmark), design note §7.2, with an energy-conserving mean-value
//!   form for nonlinear undamped energy checks) and generalized-α
//!   ([`GeneralizedAlpha`](integrator::GeneralizedAlpha); Chung & Hulbert 1993 — balance at
//!   shifted times, second-order condition γ = ½ − α_m + α_f (their Eq. (17)), parameters from ρ∞
//!   (their Eq. (25)); Arnold & Brüls 2007; design note §7.3), consistent start (§7.5), full and
//!   modified Newton (§7.4), step rejection/halving, and the [`simulate`](integrator::simulate)
//!   driver with observer and progress callbacks and run statistics. The Newton engine is
//!   public: [`ImplicitIntegrator`](integrator::ImplicitIntegrator) carries out the iteration
//!   of any [`ImplicitScheme`](integrator::ImplicitScheme), so an implicit scheme written
//!   elsewhere (HHT-α in `tests/hht_alpha.rs`) reuses its tests, strategies and rejection.
//! * [`statics`] — static Newton with load stepping, automatic sub-stepping and a backtracking
//!   line search. In static mode the time argument of [`SecondOrderSystem::evaluate`] carries the
//!   **load factor λ ∈ [0, 1]**.
//!
//! Errors are typed ([`SolverError`]); invalid input returns an error, never a panic.
#![warn(missing_docs)]

pub mod cholesky;
pub mod corotation;
pub mod integrator;
pub mod iteration_solver;
pub mod linear;
pub mod ordering;
pub mod statics;

mod error;

pub(crate) use error::AttemptError;
pub use error::{NewtonFailure, SolverError};

/// Error type returned by [`SecondOrderSystem::evaluate`].
pub type SystemError = Box<dyn std::error::Error + Send + Sync>;

/// Sparse pattern shared by M, K and C: compressed sparse columns, rows sorted within each column.
///
/// `col_ptr` has `dof + 1` entries starting at 0; the row indices of column `j` are
/// `row_idx[col_ptr[j]..col_ptr[j + 1]]`, strictly increasing. The diagonal must be part of the
/// pattern (M is positive definite). Value arrays (mass, stiffness, damping, iteration matrix)
/// are stored in the same order as `row_idx`.
#[derive(Clone, Copy, Debug)]
pub struct Pattern<'a> {
    /// Column pointers, length `dof + 1`.
    pub col_ptr: &'a [usize],
    /// Row indices, length `nnz`, sorted within each column.
    pub row_idx: &'a [usize],
}

impl Pattern<'_> {
    /// Number of stored entries.
    pub fn nnz(&self) -> usize {
        self.row_idx.len()
    }
}

/// What the integrator asks for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Request {
    /// Also compute the tangents K = −∂Q/∂q and C = −∂Q/∂v.
    pub tangent: bool,
}

/// Caller-owned output buffers (allocated once by [`Evaluation::new`]).
#[derive(Clone, Debug)]
pub struct Evaluation {
    /// Generalized force Q, length `dof`.
    pub force: Vec<f64>,
    /// Tangent stiffness K = −∂Q/∂q on the pattern, length `nnz`.
    pub stiffness: Vec<f64>,
    /// Tangent damping C = −∂Q/∂v on the pattern, length `nnz`.
    pub damping: Vec<f64>,
}

impl Evaluation {
    /// Zero-filled buffers for a system with `dof` unknowns and `nnz` pattern entries.
    pub fn new(dof: usize, nnz: usize) -> Self {
        Self { force: vec![0.0; dof], stiffness: vec![0.0; nnz], damping: vec![0.0; nnz] }
    }
}

/// A second-order system `M q̈ = Q(q, q̇, t)` with constant mass matrix.
pub trait SecondOrderSystem {
    /// Number of unknowns.
    fn dof(&self) -> usize;
    /// Sparse pattern shared by M, K and C.
    fn pattern(&self) -> Pattern<'_>;
    /// Constant mass matrix values on the pattern (symmetric positive definite).
    fn mass(&self) -> &[f64];
    /// Generalized force Q(q, v, t) into out.force; if request.tangent, K = −∂Q/∂q into out.stiffness and
    /// C = −∂Q/∂v into out.damping (values on the pattern; may be non-symmetric).
    ///
    /// In static mode ([`statics`]) `v` is zero and `t` is the load factor λ.
    fn evaluate(
        &mut self,
        q: &[f64],
        v: &[f64],
        t: f64,
        request: Request,
        out: &mut Evaluation,
    ) -> Result<(), SystemError>;
    /// The conservative part of the force: writes `Q_c(q) = −∂V/∂q` into `force` and returns the
    /// potential energy `V(q)`; `Q − Q_c` is the rest (damping, actuation, time-dependent loads).
    /// `V` must not depend on time or velocity. Needed by energy-conserving schemes
    /// ([`Newmark::energy_conserving`](crate::integrator::Newmark::energy_conserving)), which
    /// refuse a system that returns `Ok(None)` (the default: "no split known").
    ///
    /// ```
    /// # use solver::{Evaluation, Request, SecondOrderSystem, SystemError};
    /// // A Duffing oscillator q̈ = −q − q³ − c q̇: V = q²/2 + q⁴/4, damping is not conservative.
    /// struct Duffing { c: f64 }
    /// impl SecondOrderSystem for Duffing {
    ///     fn dof(&self) -> usize { 1 }
    ///     fn pattern(&self) -> solver::Pattern<'_> { solver::Pattern { col_ptr: &[0, 1], row_idx: &[0] } }
    ///     fn mass(&self) -> &[f64] { &[1.0] }
    ///     fn evaluate(&mut self, q: &[f64], v: &[f64], _t: f64, _r: Request, out: &mut Evaluation)
    ///         -> Result<(), SystemError> {
    ///         out.force[0] = -q[0] - q[0].powi(3) - self.c * v[0];
    ///         out.stiffness[0] = 1.0 + 3.0 * q[0] * q[0];
    ///         out.damping[0] = self.c;
    ///         Ok(())
    ///     }
    ///     fn potential(&mut self, q: &[f64], force: &mut [f64]) -> Result<Option<f64>, SystemError> {
    ///         force[0] = -q[0] - q[0].powi(3);
    ///         Ok(Some(0.5 * q[0] * q[0] + 0.25 * q[0].powi(4)))
    ///     }
    /// }
    /// let mut f = [0.0];
    /// assert_eq!(Duffing { c: 0.1 }.potential(&[1.0], &mut f).unwrap(), Some(0.75));
    /// assert_eq!(f[0], -2.0);
    /// ```
    fn potential(&mut self, _q: &[f64], _force: &mut [f64]) -> Result<Option<f64>, SystemError> {
        Ok(None)
    }
    /// Called by the drivers ([`integrator::simulate`], [`statics`]) with every accepted state —
    /// the end of an accepted step or load level, never a Newton iterate or a rejected attempt —
    /// so that a system with memory updates it (a crease's turn count: `tsda::CreaseTsda`).
    /// Default: nothing.
    fn accept_step(&mut self, _q: &[f64], _v: &[f64], _t: f64) {}
    /// Characteristic magnitude of each DOF for scale-aware convergence tests (default 1).
    fn dof_scale(&self, _dof: usize) -> f64 {
        1.0
    }
    /// Groups of 3-vector unknowns that turn together, so that modified Newton can corotate its
    /// held factorization ([`corotation`]); default `None` (the held matrix is used as formed).
    fn corotation(&self) -> Option<corotation::Corotation> {
        None
    }
    /// Human-readable description of a DOF for diagnostics (default "dof N").
    fn describe_dof(&self, dof: usize) -> String {
        format!("dof {dof}")
    }
}

/// Validated structural data of a system, shared by the integrators and the static solver.
#[derive(Clone, Debug)]
pub(crate) struct SystemLayout {
    pub(crate) dof: usize,
    pub(crate) nnz: usize,
    /// Position of the diagonal entry of each column in the value arrays.
    pub(crate) diag: Vec<usize>,
    /// 1 / dof_scale(i).
    pub(crate) inv_scale: Vec<f64>,
    /// Validated copy of the pattern.
    pub(crate) col_ptr: Vec<usize>,
    /// Validated copy of the pattern.
    pub(crate) row_idx: Vec<usize>,
}

impl SystemLayout {
    /// Validates the pattern and the DOF scales (and, if `check_mass`, the mass values).
    pub(crate) fn new(system: &dyn SecondOrderSystem, check_mass: bool) -> Result<Self, SolverError> {
        let dof = system.dof();
        let pattern = system.pattern();
        let diag = linear::validate_pattern(dof, pattern)?;
        let nnz = pattern.nnz();
        let mut inv_scale = Vec::with_capacity(dof);
        for i in 0..dof {
            let s = system.dof_scale(i);
            if !(s.is_finite() && s > 0.0) {
                return Err(SolverError::InvalidParameter {
                    name: "dof_scale",
                    value: s,
                    reason: "DOF scales must be finite and positive",
                });
            }
            inv_scale.push(1.0 / s);
        }
        if check_mass {
            let mass = system.mass();
            if mass.len() != nnz {
                return Err(SolverError::DimensionMismatch { what: "mass values", expected: nnz, got: mass.len() });
            }
            if let Some(k) = mass.iter().position(|m| !m.is_finite()) {
                return Err(SolverError::InvalidMass { dof: col_of(pattern, k), reason: "non-finite entry" });
            }
            for (j, &d) in diag.iter().enumerate() {
                if mass[d] <= 0.0 {
                    return Err(SolverError::InvalidMass { dof: j, reason: "non-positive diagonal entry" });
                }
            }
        }
        Ok(Self { dof, nnz, diag, inv_scale, col_ptr: pattern.col_ptr.to_vec(), row_idx: pattern.row_idx.to_vec() })
    }

    /// The validated pattern.
    pub(crate) fn pattern(&self) -> Pattern<'_> {
        Pattern { col_ptr: &self.col_ptr, row_idx: &self.row_idx }
    }

    /// Checks that the system still has the validated shape.
    pub(crate) fn check_same(&self, system: &dyn SecondOrderSystem) -> Result<(), SolverError> {
        if system.dof() != self.dof {
            return Err(SolverError::DimensionMismatch { what: "system dof", expected: self.dof, got: system.dof() });
        }
        let nnz = system.pattern().nnz();
        if nnz != self.nnz {
            return Err(SolverError::DimensionMismatch { what: "pattern nnz", expected: self.nnz, got: nnz });
        }
        Ok(())
    }
}

fn col_of(pattern: Pattern<'_>, k: usize) -> usize {
    pattern.col_ptr.partition_point(|&p| p <= k).saturating_sub(1)
}

/// The constant mass matrix with its structural zeros dropped: `M` shares the iteration
/// matrix's pattern, but an ANCF mass couples only equal coordinate directions and no connector
/// adds mass, so most of that pattern is zero in `M`. The product visits the nonzeros in the same
/// column order as [`csc_matvec`] on the full pattern, so the sums are bitwise the same.
#[derive(Clone, Debug, Default)]
pub(crate) struct SparseMass {
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    values: Vec<f64>,
}

impl SparseMass {
    /// Keeps the nonzero entries of `values` on `pattern`.
    pub(crate) fn new(pattern: Pattern<'_>, values: &[f64]) -> Self {
        let mut out = Self { col_ptr: vec![0], ..Self::default() };
        for j in 0..pattern.col_ptr.len().saturating_sub(1) {
            for k in pattern.col_ptr[j]..pattern.col_ptr[j + 1] {
                if values[k] != 0.0 {
                    out.row_idx.push(pattern.row_idx[k]);
                    out.values.push(values[k]);
                }
            }
            out.col_ptr.push(out.row_idx.len());
        }
        out
    }

    /// `y = M x`. No allocation.
    pub(crate) fn apply(&self, x: &[f64], y: &mut [f64]) {
        csc_matvec(Pattern { col_ptr: &self.col_ptr, row_idx: &self.row_idx }, &self.values, x, y);
    }
}

/// y = A x for a matrix with values `values` on `pattern` (CSC). No allocation.
pub(crate) fn csc_matvec(pattern: Pattern<'_>, values: &[f64], x: &[f64], y: &mut [f64]) {
    y.fill(0.0);
    for (j, &xj) in x.iter().enumerate() {
        if xj == 0.0 {
            continue;
        }
        for k in pattern.col_ptr[j]..pattern.col_ptr[j + 1] {
            y[pattern.row_idx[k]] += values[k] * xj;
        }
    }
}
