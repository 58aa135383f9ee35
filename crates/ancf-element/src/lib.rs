//! # ancf-element — the gradient-deficient ANCF thin plate and the element trait
//!
//! This crate owns everything that happens inside one finite element and nothing about meshes:
//!
//! * the 12 shape functions of the seed's Appendix A.1 ([`shape`]), node order 1 = (0,0),
//!   2 = (a,0), 3 = (a,b), 4 = (0,b), each node carrying `r`, `r_x`, `r_y` (36 DOF, seed Eq. 1);
//! * tensor-product Gauss rules ([`quadrature`]);
//! * the plane-stress section law ([`PlateSection`], seed Eq. 7);
//! * the thin plate ([`ThinPlate`]): constant consistent mass (Eq. 5), Green–Lagrange membrane strain
//!   (Eq. 4, corrected), curvature (Eq. 8, corrected), elastic energy (Eq. 6), internal force
//!   (Eq. 9) and analytic tangent stiffness, with membrane and bending separately switchable;
//! * the [`Element`] trait through which assembly sees any element type.
//!
//! ## The three configurations (seed Fig. 1b)
//! *straight* `x ∈ [0,a]×[0,b]` (where integration happens), *reference* (stress-free)
//! `X = S(x) e_o` (may be tilted, skewed, curved), *current* `r = S(x) e`.
//!
//! ## Corrections to the seed (design note §4, §10)
//! * Eq. 4 prints `½(J_oᵀ⁻¹ J_eᵀ J_e J_o − I)`; the Green–Lagrange strain needs `J_o⁻¹` on the right.
//! * Eqs. 4 and 8 take the 11/22/12 tensor components in the global frame, which is only right for a
//!   rectangular reference lying in the global XY plane (a 50°-tilted stretch would give ×0.17 of the
//!   energy, a vertical facet zero; a 60° parallelogram's bending ×2.78). Here strain and curvature are
//!   measured in an orthonormal material frame `(a₁, a₂)` of the reference at every Gauss point, and the
//!   reference curvature is subtracted, so any reference has zero strain and curvature.
//!
//! ## Example
//! ```
//! use ancf_element::{Element, PlateSection, ThinPlate, Vec3};
//! let section = PlateSection::new(7.09e9, 0.187, 1.27e-4, 1384.0).unwrap();
//! // A 10 mm × 5 mm element whose stress-free reference is its straight configuration.
//! let reference = ThinPlate::flat_reference(0.010, 0.005);
//! let plate = ThinPlate::new(0.010, 0.005, &reference, section, Default::default()).unwrap();
//! let mut e = reference;
//! for slot in e.iter_mut().step_by(3) { slot.x *= 1.01; } // stretch positions 1 % along x …
//! for slot in e.iter_mut().skip(1).step_by(3) { slot.x *= 1.01; } // … and r_x with them
//! let energy = plate.energy(&e);
//! assert!(energy.membrane > 0.0 && energy.bending.abs() < 1e-12 * energy.membrane);
//! ```
#![warn(missing_docs)]

pub mod plate;
pub mod quadrature;
pub mod shape;

pub use plate::{PlateSection, PlateSettings, PlateTerms, ThinPlate, PLATE_DOF};
pub use quadrature::GaussOrder;

/// 3-vector of global coordinates (a position or a position gradient).
pub type Vec3 = nalgebra::Vector3<f64>;

/// Errors raised when an element cannot be built or evaluated.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum ElementError {
    /// A scalar parameter is out of its physical or numerical range.
    #[error("invalid {name} = {value}: {reason}")]
    InvalidParameter {
        /// Parameter name.
        name: &'static str,
        /// Offending value.
        value: f64,
        /// What is required of it.
        reason: &'static str,
    },
    /// The stress-free reference is degenerate (zero area, collapsed gradient, non-finite values).
    #[error("degenerate reference configuration: {0}")]
    DegenerateReference(String),
    /// A caller-provided buffer has the wrong length.
    #[error("buffer `{name}` has length {got}, expected {expected}")]
    BufferLength {
        /// Buffer name.
        name: &'static str,
        /// Length given.
        got: usize,
        /// Length needed.
        expected: usize,
    },
}

/// What a coordinate slot of an element is: assembly needs this to apply gravity, supports and
/// to share coordinates between elements.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SlotKind {
    /// Position `r` of the element's node `node`.
    Position {
        /// Local node index.
        node: usize,
    },
    /// Position gradient along the element's straight coordinate `direction` (0 = x, 1 = y) at `node`.
    Gradient {
        /// Local node index.
        node: usize,
        /// Straight-coordinate direction.
        direction: usize,
    },
}

/// Elastic energy of an element split by mechanism.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ElasticEnergy {
    /// Stretching / in-plane (membrane) energy; an axial bar reports its energy here.
    pub membrane: f64,
    /// Bending energy.
    pub bending: f64,
}

impl ElasticEnergy {
    /// Membrane plus bending.
    pub fn total(&self) -> f64 {
        self.membrane + self.bending
    }
}

/// An element as the assembly sees it: a set of 3-vector coordinate slots `E_k` and a potential
/// `U(E)` with its gradient and Hessian, plus a constant mass.
///
/// Conventions:
/// * Interpolation is isoparametric, `r(ξ) = Σ_k s_k(ξ) E_k`, so the mass matrix is a scalar
///   `slot_count × slot_count` matrix `m` with `M = m ⊗ I₃` (true for ANCF plates, beams and bars).
/// * `internal_force` returns the gradient `∂U/∂E` (the seed's `Q_s = −∂U/∂e`, Eq. 9, is its negative).
/// * The tangent is the dense `(3n)×(3n)` row-major matrix `∂²U/∂e²`, with `e` the slots flattened
///   slot-major (`E_0.x, E_0.y, E_0.z, E_1.x, …`).
/// * Outputs go into caller-owned buffers; implementations should not allocate.
///
/// The default [`Element::internal_force_and_tangent`] differentiates the force by central differences
/// so a new element works before its analytic tangent exists (it allocates; override it for speed).
///
/// # Example: an axial bar between two node positions
/// ```
/// use ancf_element::{ElasticEnergy, Element, SlotKind, Vec3};
/// struct Bar { rest_length: f64, axial_stiffness: f64, mass: f64 }
/// impl Element for Bar {
///     fn slot_count(&self) -> usize { 2 }
///     fn slot_kind(&self, slot: usize) -> SlotKind { SlotKind::Position { node: slot } }
///     fn mass_matrix(&self, m: &mut [f64]) {
///         // consistent mass of a linear bar: (m/6) [[2, 1], [1, 2]]
///         m.copy_from_slice(&[self.mass / 3.0, self.mass / 6.0, self.mass / 6.0, self.mass / 3.0]);
///     }
///     fn energy(&self, e: &[Vec3]) -> ElasticEnergy {
///         let stretch = (e[1] - e[0]).norm() - self.rest_length;
///         ElasticEnergy { membrane: 0.5 * self.axial_stiffness / self.rest_length * stretch * stretch, bending: 0.0 }
///     }
///     fn internal_force(&self, e: &[Vec3], f: &mut [Vec3]) {
///         let d = e[1] - e[0];
///         let l = d.norm();
///         let g = self.axial_stiffness / self.rest_length * (l - self.rest_length) * d / l;
///         f[0] = -g;
///         f[1] = g;
///     }
///     fn position(&self, e: &[Vec3], local: [f64; 2]) -> Vec3 { e[0] * (1.0 - local[0]) + e[1] * local[0] }
/// }
/// let bar = Bar { rest_length: 1.0, axial_stiffness: 10.0, mass: 1.0 };
/// let e = [Vec3::zeros(), Vec3::new(1.1, 0.0, 0.0)];
/// let mut k = vec![0.0; 36];
/// let mut f = [Vec3::zeros(); 2];
/// bar.internal_force_and_tangent(&e, &mut f, &mut k); // finite-difference default
/// assert!((k[0] - 10.0).abs() < 1e-5); // ∂²U/∂x₀² = EA/L along the bar
/// ```
pub trait Element: Send + Sync {
    /// Number of 3-vector coordinate slots (the plate: 12).
    fn slot_count(&self) -> usize;

    /// What slot `slot` is.
    fn slot_kind(&self, slot: usize) -> SlotKind;

    /// The constant scalar mass matrix `m` (row-major, `slot_count²`), `M = m ⊗ I₃` (seed Eq. 5).
    fn mass_matrix(&self, m: &mut [f64]);

    /// Elastic energy `U(e)` (seed Eq. 6), split by mechanism.
    fn energy(&self, e: &[Vec3]) -> ElasticEnergy;

    /// Gradient `∂U/∂E_k` of the elastic energy, written into `force` (overwritten).
    fn internal_force(&self, e: &[Vec3], force: &mut [Vec3]);

    /// Gradient and Hessian of `U`. `tangent` has `(3·slot_count)²` entries, row-major, overwritten.
    fn internal_force_and_tangent(&self, e: &[Vec3], force: &mut [Vec3], tangent: &mut [f64]) {
        finite_difference_tangent(self, e, force, tangent);
    }

    /// Current position of the material point at local coordinates `local ∈ [0,1]²`.
    fn position(&self, e: &[Vec3], local: [f64; 2]) -> Vec3;

    /// Generalized-force weights `w_k = ∫ ρ s_k dV` of a uniform body force: a field `g` contributes
    /// `w_k g` to slot `k`. The default computes `m·ḡ` with `ḡ` = 1 on position slots, 0 on
    /// gradients, which is exact whenever the interpolation reproduces constants.
    fn body_force_weights(&self, weights: &mut [f64]) {
        let n = self.slot_count();
        let mut m = vec![0.0; n * n];
        self.mass_matrix(&mut m);
        for (k, w) in weights.iter_mut().enumerate().take(n) {
            *w = (0..n).filter(|&l| matches!(self.slot_kind(l), SlotKind::Position { .. })).map(|l| m[k * n + l]).sum();
        }
    }
}

/// Central-difference tangent of [`Element::internal_force`] (symmetrised), with a step scaled to
/// the coordinates. Used by the trait default and by tests.
pub fn finite_difference_tangent<E: Element + ?Sized>(
    element: &E,
    e: &[Vec3],
    force: &mut [Vec3],
    tangent: &mut [f64],
) {
    let n = element.slot_count();
    let dof = 3 * n;
    element.internal_force(e, force);
    let scale = e.iter().map(|v| v.amax()).fold(0.0_f64, f64::max).max(1e-12);
    let h = 1e-6 * scale;
    let mut ep = e.to_vec();
    let mut fp = vec![Vec3::zeros(); n];
    let mut fm = vec![Vec3::zeros(); n];
    for j in 0..dof {
        let (slot, c) = (j / 3, j % 3);
        let orig = ep[slot][c];
        ep[slot][c] = orig + h;
        element.internal_force(&ep, &mut fp);
        ep[slot][c] = orig - h;
        element.internal_force(&ep, &mut fm);
        ep[slot][c] = orig;
        for i in 0..dof {
            tangent[i * dof + j] = (fp[i / 3][i % 3] - fm[i / 3][i % 3]) / (2.0 * h);
        }
    }
    for i in 0..dof {
        for j in 0..i {
            let s = 0.5 * (tangent[i * dof + j] + tangent[j * dof + i]);
            tangent[i * dof + j] = s;
            tangent[j * dof + i] = s;
        }
    }
}
