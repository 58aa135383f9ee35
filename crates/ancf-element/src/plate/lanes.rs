//! The nonlinear part of the energy and force, for the [`LANES`] Gauss points of a block at once:
//! kinematics (§4.3), section law (Eq. 7), energy density (Eq. 6) and its gradient `∂W/∂u` (§4.5).
//!
//! Every quantity is held as one value per lane (`Lanes`, or `LaneVec` for a 3-vector), and every
//! operation is written lane by lane over fixed-length arrays, so the compiler emits vector
//! instructions for all points of the block together (sqrt and division included).

use super::block::{BlockU, GaussBlock, Lanes, LANES};
use super::gauss_point::{PointState, ROW_CHI, ROW_SX, ROW_SY, U_ROWS};
use super::PlateTerms;
use crate::Vec3;
use nalgebra::{Matrix3, Vector3};
use std::array::from_fn;

/// A 3-vector per lane, `v[c][lane]`.
pub(super) type LaneVec = [Lanes; 3];

#[inline(always)]
fn dot(a: &LaneVec, b: &LaneVec) -> Lanes {
    from_fn(|l| a[0][l] * b[0][l] + a[1][l] * b[1][l] + a[2][l] * b[2][l])
}

#[inline(always)]
fn cross(a: &LaneVec, b: &LaneVec) -> LaneVec {
    [
        from_fn(|l| a[1][l] * b[2][l] - a[2][l] * b[1][l]),
        from_fn(|l| a[2][l] * b[0][l] - a[0][l] * b[2][l]),
        from_fn(|l| a[0][l] * b[1][l] - a[1][l] * b[0][l]),
    ]
}

/// `a s` per lane.
#[inline(always)]
fn scale(a: &LaneVec, s: &Lanes) -> LaneVec {
    from_fn(|c| from_fn(|l| a[c][l] * s[l]))
}

/// `a s + b t` per lane.
#[inline(always)]
fn combine(a: &LaneVec, s: &Lanes, b: &LaneVec, t: &Lanes) -> LaneVec {
    from_fn(|c| from_fn(|l| a[c][l] * s[l] + b[c][l] * t[l]))
}

#[inline(always)]
fn add(a: &LaneVec, b: &LaneVec) -> LaneVec {
    from_fn(|c| from_fn(|l| a[c][l] + b[c][l]))
}

/// Lane `l` of `v` as a vector.
#[inline(always)]
fn at(v: &LaneVec, l: usize) -> Vec3 {
    Vec3::new(v[0][l], v[1][l], v[2][l])
}

/// `D x` per lane for a 3×3 section matrix `D` (Eq. 7): stresses from strains, moments from
/// curvatures.
#[inline(always)]
pub(super) fn section_law(d: &Matrix3<f64>, x: &[Lanes; 3]) -> [Lanes; 3] {
    from_fn(|i| from_fn(|l| d[(i, 0)] * x[0][l] + d[(i, 1)] * x[1][l] + d[(i, 2)] * x[2][l]))
}

/// `½ Σ_i x_i y_i` per lane: the energy density `½ εᵀσ` or `½ κᵀμ` (Eq. 6).
#[inline(always)]
pub(super) fn half_dot(x: &[Lanes; 3], y: &[Lanes; 3]) -> Lanes {
    from_fn(|l| 0.5 * (x[0][l] * y[0][l] + x[1][l] * y[1][l] + x[2][l] * y[2][l]))
}

/// Current kinematics of the points of a block (§4.3), the lane-wise form of [`PointState`].
pub(super) struct BlockState {
    f1: LaneVec,
    f2: LaneVec,
    rx: LaneVec,
    ry: LaneVec,
    normal_norm: Lanes,
    unit_normal: LaneVec,
    rho: [LaneVec; 3],
    /// Green–Lagrange strain, Voigt `[ε₁₁, ε₂₂, 2ε₁₂]`, in the material frame.
    pub(super) strain: [Lanes; 3],
    /// Curvature `κ`, Voigt, in the material frame (zero without bending).
    pub(super) curvature: [Lanes; 3],
}

impl BlockState {
    /// From `u = (r_x, r_y, ρ₁, ρ₂, ρ₃)`: `F = [f₁ f₂] = [r_x r_y] P`, `ε = ½(FᵀF − I)` (Eq. 4,
    /// corrected) and, with `bending`, `n̂ = n/|n|`, `n = r_x × r_y`, `κ_i = ρ_i·n̂ − κ_o,i` (Eq. 8,
    /// corrected).
    #[inline(always)]
    pub(super) fn new(block: &GaussBlock, u: &BlockU, bending: bool) -> Self {
        let [p11, p12, p22] = &block.p;
        let (rx, ry) = (u[ROW_SX], u[ROW_SY]);
        let f1 = scale(&rx, p11);
        let f2 = combine(&rx, p12, &ry, p22);
        let (f11, f22, f12) = (dot(&f1, &f1), dot(&f2, &f2), dot(&f1, &f2));
        let strain = [from_fn(|l| 0.5 * (f11[l] - 1.0)), from_fn(|l| 0.5 * (f22[l] - 1.0)), f12];
        let mut s = BlockState {
            f1,
            f2,
            rx,
            ry,
            normal_norm: [1.0; LANES],
            unit_normal: [[0.0; LANES], [0.0; LANES], [1.0; LANES]],
            rho: [u[ROW_CHI], u[ROW_CHI + 1], u[ROW_CHI + 2]],
            strain,
            curvature: [[0.0; LANES]; 3],
        };
        if bending {
            let n = cross(&rx, &ry);
            let nn: Lanes = from_fn(|l| dot(&n, &n)[l].sqrt());
            s.unit_normal = from_fn(|c| from_fn(|l| n[c][l] / nn[l]));
            s.normal_norm = nn;
            for i in 0..3 {
                let rn = dot(&s.rho[i], &s.unit_normal);
                s.curvature[i] = from_fn(|l| rn[l] - block.reference_curvature[i][l]);
            }
        }
        s
    }

    /// The state of lane `l` alone, for the tangent.
    pub(super) fn point(&self, l: usize) -> PointState {
        PointState {
            f1: at(&self.f1, l),
            f2: at(&self.f2, l),
            rx: at(&self.rx, l),
            ry: at(&self.ry, l),
            normal_norm: self.normal_norm[l],
            unit_normal: at(&self.unit_normal, l),
            rho: from_fn(|i| at(&self.rho[i], l)),
        }
    }

    /// `W_g ∂W/∂u` of every lane, the points' shares of the internal force
    /// `F = Σ_g W_g (A_g ⊗ I₃)ᵀ ∂W/∂u` (Eq. 9 with `Q_s = −F`; design note §4.5). Membrane:
    /// `∂W/∂f₁ = σ₁₁ f₁ + σ₁₂ f₂`, `∂W/∂f₂ = σ₁₂ f₁ + σ₂₂ f₂`, taken back through
    /// `f₁ = P₁₁ r_x`, `f₂ = P₁₂ r_x + P₂₂ r_y`; bending: with `w_μ = (I − n̂n̂ᵀ) Σ_i μ_i ρ_i / |n|`,
    /// `r_y × w_μ` on `r_x`, `w_μ × r_x` on `r_y` and `μ_i n̂` on `ρ_i`.
    #[inline(always)]
    pub(super) fn gradient(&self, block: &GaussBlock, sig: &[Lanes; 3], mu: &[Lanes; 3], terms: PlateTerms) -> BlockU {
        let zero = [[0.0; LANES]; 3];
        let mut g: BlockU = [zero; U_ROWS];
        if terms.membrane {
            let [p11, p12, p22] = &block.p;
            let n1 = combine(&self.f1, &sig[0], &self.f2, &sig[2]);
            let n2 = combine(&self.f1, &sig[2], &self.f2, &sig[1]);
            g[ROW_SX] = combine(&n1, p11, &n2, p12);
            g[ROW_SY] = scale(&n2, p22);
        }
        if terms.bending {
            let nh = &self.unit_normal;
            let rho_mu = add(&combine(&self.rho[0], &mu[0], &self.rho[1], &mu[1]), &scale(&self.rho[2], &mu[2]));
            let rn = dot(&rho_mu, nh);
            let inv_nn: Lanes = from_fn(|l| 1.0 / self.normal_norm[l]);
            let w_mu: LaneVec = from_fn(|c| from_fn(|l| (rho_mu[c][l] - nh[c][l] * rn[l]) * inv_nn[l]));
            g[ROW_SX] = add(&g[ROW_SX], &cross(&self.ry, &w_mu));
            g[ROW_SY] = add(&g[ROW_SY], &cross(&w_mu, &self.rx));
            for i in 0..3 {
                g[ROW_CHI + i] = scale(nh, &mu[i]);
            }
        }
        g.map(|v| scale(&v, &block.weight))
    }
}

/// Lane `l` of per-lane stresses or moments as a vector.
pub(super) fn lane3(x: &[Lanes; 3], l: usize) -> Vector3<f64> {
    Vector3::new(x[0][l], x[1][l], x[2][l])
}
