//! Reference data and current kinematics of one Gauss point (design note §4.3, Appendix B).
//!
//! The energy density at a Gauss point depends on the nodal coordinates `e` only through
//! `u = (r_x, r_y, ρ₁, ρ₂, ρ₃) = (A_g ⊗ I₃) e`, where the rows of the 5×12 matrix `A_g` are the
//! straight-coordinate derivatives `s_x`, `s_y` and the material-frame curvature operators
//! `χ₁, χ₂, χ₃` of §4.3. `A_g` depends only on the reference and is stored here.

use crate::shape::{ShapeValues, SLOTS};
use crate::{ElementError, Vec3};
use nalgebra::Vector3;

/// Rows of `A_g`: `u = (A_g ⊗ I₃) e`.
pub(super) const U_ROWS: usize = 5;
/// Row of `A_g` holding `s_x` (gives `r_x`).
pub(super) const ROW_SX: usize = 0;
/// Row of `A_g` holding `s_y` (gives `r_y`).
pub(super) const ROW_SY: usize = 1;
/// First of the three rows of `A_g` holding `χ_i` (gives `ρ_i`).
pub(super) const ROW_CHI: usize = 2;

/// Reference data of one Gauss point (design note §4.3, Appendix B).
#[derive(Clone, Debug)]
pub(super) struct GaussPoint {
    /// `w_g · a · b · |J_o| · t`: reference volume represented by the point.
    pub(super) weight: f64,
    /// `P = T⁻¹` entries `P₁₁, P₁₂, P₂₂` (§4.3; `P₂₁ = 0`).
    pub(super) p: [f64; 3],
    /// `A_g`: rows `s_x`, `s_y`, then the material-frame curvature operators `χ_i` (Voigt rows
    /// K₁₁, K₂₂, 2K₁₂ of `Pᵀ b P`, corrected Eq. 8).
    pub(super) a: [[f64; SLOTS]; U_ROWS],
    /// Reference curvature `κ_o` (zero for flat facets).
    pub(super) reference_curvature: [f64; 3],
}

/// One Gauss point's current kinematics (§4.3), as the tangent needs them.
pub(super) struct PointState {
    pub(super) f1: Vec3,
    pub(super) f2: Vec3,
    pub(super) rx: Vec3,
    pub(super) ry: Vec3,
    pub(super) normal_norm: f64,
    pub(super) unit_normal: Vec3,
    pub(super) rho: [Vec3; 3],
}

impl PointState {
    /// `w = (I − n̂n̂ᵀ) v / |n|`: the change of `v·n̂` per change of `n` (§4.5).
    pub(super) fn tangential(&self, v: &Vec3) -> Vec3 {
        let nh = self.unit_normal;
        (v - nh * v.dot(&nh)) * (1.0 / self.normal_norm)
    }

    /// `ρ_μ = Σ_i μ_i ρ_i` (§4.5).
    pub(super) fn rho_mu(&self, mu: &Vector3<f64>) -> Vec3 {
        self.rho[0] * mu[0] + self.rho[1] * mu[1] + self.rho[2] * mu[2]
    }
}

/// `Σ_k c_k E_k`.
pub(super) fn dot12(c: &[f64; SLOTS], e: &[Vec3]) -> Vec3 {
    let mut v = Vec3::zeros();
    for k in 0..SLOTS {
        v += c[k] * e[k];
    }
    v
}

impl GaussPoint {
    /// Reference data at local point `(ξ, η)` with Gauss weight `w` of an `a × b` element with
    /// reference `e_o` and thickness `t`.
    pub(super) fn new(
        (xi, eta, w): (f64, f64, f64),
        (a, b, t): (f64, f64, f64),
        reference: &[Vec3; SLOTS],
    ) -> Result<Self, ElementError> {
        let sv = ShapeValues::at(xi, eta, a, b);
        // J_o columns: reference gradients X_x, X_y; |J_o| = |X_x × X_y|.
        let xx = dot12(&sv.sx, reference);
        let xy = dot12(&sv.sy, reference);
        let n = xx.cross(&xy);
        let j0 = n.norm();
        let scale = xx.norm() * xy.norm();
        if !(j0 > 1e-10 * scale && scale > 0.0 && j0.is_finite()) {
            return Err(ElementError::DegenerateReference(format!(
                "zero reference area at local point ({xi:.3}, {eta:.3}): |X_x × X_y| = {j0:e}"
            )));
        }
        let nh = n / j0;
        // Orthonormal material frame: a1 along X_x, a2 = N̂ × a1; [X_x X_y] = [a1 a2] T.
        let a1 = xx / xx.norm();
        let a2 = nh.cross(&a1);
        let (t11, t12, t22) = (a1.dot(&xx), a1.dot(&xy), a2.dot(&xy));
        // P = T⁻¹ (upper triangular): the seed's J_o⁻¹ (Eq. 4, corrected) in the local basis.
        let (p11, p12, p22) = (1.0 / t11, -t12 / (t11 * t22), 1.0 / t22);
        let mut gp = GaussPoint {
            weight: w * a * b * j0 * t,
            p: [p11, p12, p22],
            a: [sv.sx, sv.sy, [0.0; SLOTS], [0.0; SLOTS], [0.0; SLOTS]],
            reference_curvature: [0.0; 3],
        };
        for k in 0..SLOTS {
            // κ_loc = Pᵀ b P in Voigt form (corrected Eq. 8).
            gp.a[ROW_CHI][k] = p11 * p11 * sv.sxx[k];
            gp.a[ROW_CHI + 1][k] = p12 * p12 * sv.sxx[k] + 2.0 * p12 * p22 * sv.sxy[k] + p22 * p22 * sv.syy[k];
            gp.a[ROW_CHI + 2][k] = 2.0 * p11 * p12 * sv.sxx[k] + 2.0 * p11 * p22 * sv.sxy[k];
        }
        for i in 0..3 {
            gp.reference_curvature[i] = dot12(gp.chi(i), reference).dot(&nh);
        }
        Ok(gp)
    }

    /// `∂s_k/∂x`.
    #[cfg(test)]
    pub(super) fn sx(&self) -> &[f64; SLOTS] {
        &self.a[ROW_SX]
    }
    /// `∂s_k/∂y`.
    #[cfg(test)]
    pub(super) fn sy(&self) -> &[f64; SLOTS] {
        &self.a[ROW_SY]
    }
    /// Curvature operator `χ_i` (i = 0, 1, 2 for Voigt K₁₁, K₂₂, 2K₁₂).
    pub(super) fn chi(&self, i: usize) -> &[f64; SLOTS] {
        &self.a[ROW_CHI + i]
    }
}
