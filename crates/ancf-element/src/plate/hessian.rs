//! The Hessian `H_g = ∂²W/∂u²` of the energy density at one Gauss point.
//!
//! The energy density `W = ½ εᵀE_eε + ½ κᵀE_κκ` of Eq. 6 (§4.4) depends on `e` only through
//! `u = (r_x, r_y, ρ₁, ρ₂, ρ₃) = (A_g ⊗ I₃) e` (§4.3). `H_g` (15×15) collects the four parts of
//! design note §4.6 — membrane and bending, material and geometric — by these five kinematic
//! quantities instead of by slot pairs, from the same ingredients (`f_α`, `p_i`, `q_i`, `n̂`, `N^α`,
//! `H_αβ`, `[w_μ]×`); [`super::tangent`] turns it into the element tangent.

use super::gauss_point::{GaussPoint, PointState, U_ROWS};
use super::PlateTerms;
use crate::Vec3;
use nalgebra::{Matrix3, Vector3};

/// Dimension of `u`.
pub(super) const U_DIM: usize = 3 * U_ROWS;
/// Offsets of `r_x`, `r_y` and `ρ₁` in `u`.
const RX: usize = 0;
const RY: usize = 3;
const RHO: usize = 6;

/// `H_g = ∂²W/∂u²`, 15×15.
pub(super) type DensityHessian = [[f64; U_DIM]; U_DIM];

/// A 6-vector on `(r_x, r_y)`.
type Pair = [f64; 6];

fn pair(x: &Vec3, y: &Vec3) -> Pair {
    [x[0], x[1], x[2], y[0], y[1], y[2]]
}

/// `Σ_j D_ij v_j` for a symmetric 3×3 `D` (already times `W_g`).
fn contract(d: &Matrix3<f64>, v: &[Pair; 3]) -> [Pair; 3] {
    std::array::from_fn(|i| std::array::from_fn(|s| d[(i, 0)] * v[0][s] + d[(i, 1)] * v[1][s] + d[(i, 2)] * v[2][s]))
}

/// `h[r][s] += Σ_i v_i[r] dv_i[s]` on the `(r_x, r_y)` block.
fn add_dyads(h: &mut DensityHessian, v: &[Pair; 3], dv: &[Pair; 3]) {
    for r in 0..6 {
        for s in 0..6 {
            h[r][s] += v[0][r] * dv[0][s] + v[1][r] * dv[1][s] + v[2][r] * dv[2][s];
        }
    }
}

/// Adds `m` to the block of `h` at `(r, s)` and, if `mirror`, `mᵀ` to the block at `(s, r)`.
fn add_block(h: &mut DensityHessian, (r, s): (usize, usize), m: &Matrix3<f64>, mirror: bool) {
    for c in 0..3 {
        for d in 0..3 {
            h[r + c][s + d] += m[(c, d)];
            if mirror {
                h[s + d][r + c] += m[(c, d)];
            }
        }
    }
}

/// `W_g H_g`: the Hessian `H_g = ∂²W/∂u²` of the energy density at one Gauss point (Eq. 6, §4.6)
/// times the point's weight, for the stresses `σ = E_e ε` and moments `μ = E_κ κ` (§4.4) of `st`.
pub(super) fn density_hessian(
    gp: &GaussPoint,
    st: &PointState,
    (sig, mu): (&Vector3<f64>, &Vector3<f64>),
    (ee, ek): (&Matrix3<f64>, &Matrix3<f64>),
    terms: PlateTerms,
) -> DensityHessian {
    let w = gp.weight;
    let mut h = [[0.0; U_DIM]; U_DIM];
    if terms.membrane {
        add_membrane(&mut h, gp, st, &(w * ee), &(w * sig));
    }
    if terms.bending {
        add_bending_material(&mut h, st, &(w * ek));
        add_bending_geometric(&mut h, st, &(w * mu));
    }
    h
}

/// Membrane part on `(r_x, r_y)`, with `f₁ = P₁₁ r_x`, `f₂ = P₁₂ r_x + P₂₂ r_y` (§4.3): material
/// `Σ_ij E_e,ij (∂ε_i/∂u)(∂ε_j/∂u)ᵀ` and geometric `Σ_i σ_i ∂²ε_i/∂u² = G ⊗ I₃` (§4.6).
fn add_membrane(h: &mut DensityHessian, gp: &GaussPoint, st: &PointState, ee: &Matrix3<f64>, sig: &Vector3<f64>) {
    let ([p11, p12, p22], f1, f2) = (gp.p, &st.f1, &st.f2);
    // ∂ε/∂u from ∂ε₁/∂f₁ = f₁, ∂ε₂/∂f₂ = f₂, ∂ε₃/∂f_α = f_β (β ≠ α).
    let b =
        [pair(&(p11 * f1), &Vec3::zeros()), pair(&(p12 * f2), &(p22 * f2)), pair(&(p11 * f2 + p12 * f1), &(p22 * f1))];
    add_dyads(h, &b, &contract(ee, &b));
    let gxx = sig[0] * p11 * p11 + sig[1] * p12 * p12 + 2.0 * sig[2] * p11 * p12;
    let gxy = sig[1] * p12 * p22 + sig[2] * p11 * p22;
    let gyy = sig[1] * p22 * p22;
    for c in 0..3 {
        h[RX + c][RX + c] += gxx;
        h[RX + c][RY + c] += gxy;
        h[RY + c][RX + c] += gxy;
        h[RY + c][RY + c] += gyy;
    }
}

/// Bending, material part `Σ_ij E_κ,ij (∂κ_i/∂u)(∂κ_j/∂u)ᵀ` (§4.6), with
/// `∂κ_i/∂u = (p_i, q_i, n̂ on ρ_i)`, `p_i = r_y × w_i`, `q_i = w_i × r_x` (§4.5).
fn add_bending_material(h: &mut DensityHessian, st: &PointState, ek: &Matrix3<f64>) {
    let nh = st.unit_normal;
    let c: [Pair; 3] = std::array::from_fn(|i| {
        let wi = st.tangential(&st.rho[i]);
        pair(&st.ry.cross(&wi), &wi.cross(&st.rx))
    });
    let dc = contract(ek, &c);
    add_dyads(h, &c, &dc);
    for i in 0..3 {
        for a in 0..3 {
            let r = RHO + 3 * i + a;
            for s in 0..6 {
                h[r][s] += nh[a] * dc[i][s];
                h[s][r] += nh[a] * dc[i][s];
            }
            for j in 0..3 {
                for b in 0..3 {
                    h[r][RHO + 3 * j + b] += ek[(i, j)] * nh[a] * nh[b];
                }
            }
        }
    }
}

/// The 3×3 ingredients of the bending geometric stiffness (§4.6), contracted with the moments:
/// `N^x = Π A_x`, `N^y = Π A_y`, `H_αβ = A_αᵀ H_n A_β`, and `[w_μ]×`, with `A_x = −[r_y]×`,
/// `A_y = [r_x]×`, `Π = (I − n̂n̂ᵀ)/|n|`, `H_n` the Hessian of `ρ_μ·n̂` in `n`.
pub(super) struct BendingGeometric {
    pub(super) nx: Matrix3<f64>,
    pub(super) ny: Matrix3<f64>,
    pub(super) hxx: Matrix3<f64>,
    pub(super) hxy: Matrix3<f64>,
    pub(super) hyy: Matrix3<f64>,
    pub(super) skew_w: Matrix3<f64>,
}

impl BendingGeometric {
    pub(super) fn new(st: &PointState, mu: &Vector3<f64>) -> Self {
        let nh = st.unit_normal;
        let inv_nn = 1.0 / st.normal_norm;
        let rho_mu = st.rho_mu(mu);
        let pi = (Matrix3::identity() - nh * nh.transpose()) * inv_nn;
        let ax = -st.ry.cross_matrix(); // ∂n/∂r_x
        let ay = st.rx.cross_matrix(); // ∂n/∂r_y
        let rn = rho_mu.dot(&nh);
        let hn = (-rho_mu * nh.transpose()
            - nh * rho_mu.transpose()
            - rn * (Matrix3::identity() - 3.0 * nh * nh.transpose()))
            * (inv_nn * inv_nn);
        BendingGeometric {
            nx: pi * ax,
            ny: pi * ay,
            hxx: ax.transpose() * hn * ax,
            hxy: ax.transpose() * hn * ay,
            hyy: ay.transpose() * hn * ay,
            skew_w: st.tangential(&rho_mu).cross_matrix(),
        }
    }
}

/// Bending, geometric part `Σ_i μ_i ∂²κ_i/∂u²` (§4.6): `H_αβ − [w_μ]×` on `(r_x, r_y)`, and
/// `μ_i N^α` on `(ρ_i, r_α)`.
fn add_bending_geometric(h: &mut DensityHessian, st: &PointState, mu: &Vector3<f64>) {
    let g = BendingGeometric::new(st, mu);
    add_block(h, (RX, RX), &g.hxx, false);
    add_block(h, (RX, RY), &(g.hxy - g.skew_w), true);
    add_block(h, (RY, RY), &g.hyy, false);
    for i in 0..3 {
        add_block(h, (RHO + 3 * i, RX), &(mu[i] * g.nx), true);
        add_block(h, (RHO + 3 * i, RY), &(mu[i] * g.ny), true);
    }
}
