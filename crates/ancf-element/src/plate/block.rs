//! The two linear maps of the internal force and energy, done for [`LANES`] Gauss points at once.
//!
//! At every Gauss point the energy density depends on `e` only through
//! `u = (r_x, r_y, ρ₁, ρ₂, ρ₃) = (A_g ⊗ I₃) e` (design note §4.3), and the force is the
//! back-projection `F = Σ_g W_g (A_g ⊗ I₃)ᵀ ∂W/∂u` (Eq. 9, §4.5). [`GaussBlock`] stores the `A_g` of
//! `LANES` consecutive points interleaved, `a[k][i][lane]`, so that both maps are small matrix
//! products whose innermost loop runs over the lanes: independent sums that the compiler turns into
//! 2-wide (SSE2) or 4-wide (AVX) vector arithmetic without reordering any sum. The last block of a
//! rule whose point count is not a multiple of `LANES` is padded with zero lanes.

use super::gauss_point::{GaussPoint, U_ROWS};
use crate::shape::SLOTS;
use crate::Vec3;

/// Gauss points per block.
pub(super) const LANES: usize = 4;

/// One value per lane.
pub(super) type Lanes = [f64; LANES];

/// `u` of every lane of a block, `u[i][c][lane]` (row `i` of `A_g`, Cartesian component `c`), and
/// equally the gradient `∂W/∂u` that goes back through the same matrices.
pub(super) type BlockU = [[Lanes; 3]; U_ROWS];

/// Per-lane partial sums of the 12 slot forces, `f[k][c][lane]`.
pub(super) type SlotLanes = [[Lanes; 3]; SLOTS];

/// `A_g` of up to [`LANES`] consecutive Gauss points, interleaved by lane.
#[derive(Clone, Debug)]
pub(super) struct GaussBlock {
    /// `a[k][i][lane] = A_g[i][k]` of the block's point `lane` (zero in padding lanes).
    a: [[Lanes; U_ROWS]; SLOTS],
    /// Index of the block's first point in the element's Gauss-point list.
    pub(super) first: usize,
    /// Number of real (not padding) lanes.
    pub(super) len: usize,
}

impl GaussBlock {
    /// The blocks of consecutive points of `gauss`, in order.
    pub(super) fn blocks(gauss: &[GaussPoint]) -> Vec<GaussBlock> {
        let mut blocks = Vec::with_capacity(gauss.len().div_ceil(LANES));
        for (b, chunk) in gauss.chunks(LANES).enumerate() {
            let mut a = [[[0.0; LANES]; U_ROWS]; SLOTS];
            for (lane, gp) in chunk.iter().enumerate() {
                for k in 0..SLOTS {
                    for i in 0..U_ROWS {
                        a[k][i][lane] = gp.a[i][k];
                    }
                }
            }
            blocks.push(GaussBlock { a, first: b * LANES, len: chunk.len() });
        }
        blocks
    }

    /// `u = (A_g ⊗ I₃) e` for every lane: `u[i][c] = Σ_k A_g[i][k] e_k[c]`, summed over `k` in
    /// slot order exactly as a dot product of one row would be.
    #[inline(always)]
    pub(super) fn project(&self, e: &[Vec3]) -> BlockU {
        let mut u = [[[0.0; LANES]; 3]; U_ROWS];
        for k in 0..SLOTS {
            let ek = e[k];
            for i in 0..U_ROWS {
                for c in 0..3 {
                    for lane in 0..LANES {
                        u[i][c][lane] += self.a[k][i][lane] * ek[c];
                    }
                }
            }
        }
        u
    }

    /// `f_k += Σ_i A_g[i][k] g_i` for every lane, with `g = W_g ∂W/∂u` (zero in padding lanes).
    #[inline(always)]
    pub(super) fn back_project(&self, g: &BlockU, f: &mut SlotLanes) {
        for k in 0..SLOTS {
            let ak = &self.a[k];
            for c in 0..3 {
                let mut s = f[k][c];
                for i in 0..U_ROWS {
                    for lane in 0..LANES {
                        s[lane] += ak[i][lane] * g[i][c][lane];
                    }
                }
                f[k][c] = s;
            }
        }
    }
}

/// `u` of one lane as the five vectors `r_x, r_y, ρ₁, ρ₂, ρ₃`.
#[inline(always)]
pub(super) fn lane(u: &BlockU, lane: usize) -> [Vec3; U_ROWS] {
    std::array::from_fn(|i| Vec3::new(u[i][0][lane], u[i][1][lane], u[i][2][lane]))
}

/// Stores the five vectors `g` into lane `lane` of `out`.
#[inline(always)]
pub(super) fn set_lane(out: &mut BlockU, lane: usize, g: &[Vec3; U_ROWS]) {
    for i in 0..U_ROWS {
        for c in 0..3 {
            out[i][c][lane] = g[i][c];
        }
    }
}

/// The slot forces: the lanes of `f` summed in lane order.
pub(super) fn sum_lanes(f: &SlotLanes, out: &mut [Vec3]) {
    for k in 0..SLOTS {
        for c in 0..3 {
            out[k][c] = f[k][c].iter().sum();
        }
    }
}
