//! The two linear maps of the internal force and energy, done for [`LANES`] Gauss points at once.
//!
//! At every Gauss point the energy density depends on `e` only through
//! `u = (r_x, r_y, ρ₁, ρ₂, ρ₃) = (A_g ⊗ I₃) e` (design note §4.3), and the force is the
//! back-projection `F = Σ_g W_g (A_g ⊗ I₃)ᵀ ∂W/∂u` (Eq. 9, §4.5). [`GaussBlock`] stores the `A_g` of
//! `LANES` consecutive points interleaved, `a[k][i][lane]`, so that both maps are small matrix
//! products whose innermost loop runs over the lanes: independent sums that the compiler turns into
//! 2-wide (SSE2) or 4-wide (AVX) vector arithmetic without reordering any sum. The last block of a
//! rule whose point count is not a multiple of `LANES` is padded with copies of its last point at
//! zero weight (finite, so they add exact zeros).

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
    /// `a[k][i][lane] = A_g[i][k]` of the block's point `lane`.
    a: [[Lanes; U_ROWS]; SLOTS],
    /// `P = T⁻¹` entries `P₁₁, P₁₂, P₂₂` per lane (§4.3).
    pub(super) p: [Lanes; 3],
    /// `W_g = w_g · a · b · |J_o| · t` per lane (zero in padding lanes).
    pub(super) weight: Lanes,
    /// Reference curvature `κ_o` per lane.
    pub(super) reference_curvature: [Lanes; 3],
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
            let mut block = GaussBlock {
                a: [[[0.0; LANES]; U_ROWS]; SLOTS],
                p: [[0.0; LANES]; 3],
                weight: [0.0; LANES],
                reference_curvature: [[0.0; LANES]; 3],
                first: b * LANES,
                len: chunk.len(),
            };
            for lane in 0..LANES {
                let gp = &chunk[lane.min(chunk.len() - 1)];
                for k in 0..SLOTS {
                    for i in 0..U_ROWS {
                        block.a[k][i][lane] = gp.a[i][k];
                    }
                }
                for i in 0..3 {
                    block.p[i][lane] = gp.p[i];
                    block.reference_curvature[i][lane] = gp.reference_curvature[i];
                }
                block.weight[lane] = if lane < chunk.len() { gp.weight } else { 0.0 };
            }
            blocks.push(block);
        }
        blocks
    }

    /// `u = (A_g ⊗ I₃) e` for every lane: `u[i][c] = Σ_k A_g[i][k] e_k[c]`, summed over `k` in
    /// slot order exactly as a dot product of one row would be.
    #[inline(always)]
    pub(super) fn project(&self, e: &[Vec3], u: &mut BlockU) {
        for i in 0..U_ROWS {
            for c in 0..3 {
                let mut s = [0.0; LANES];
                for k in 0..SLOTS {
                    let (a, x) = (&self.a[k][i], e[k][c]);
                    s = std::array::from_fn(|l| s[l] + a[l] * x);
                }
                u[i][c] = s;
            }
        }
    }

    /// `f_k += Σ_i A_g[i][k] g_i` for every lane, with `g = W_g ∂W/∂u` (zero in padding lanes).
    /// With AVX (chosen at run time) written with 4-wide intrinsics: left to itself the compiler
    /// vectorises these sums across slots instead of lanes and shuffles more than it computes.
    #[inline(always)]
    pub(super) fn back_project(&self, g: &BlockU, f: &mut SlotLanes) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx") {
            // SAFETY: the CPU supports AVX (checked just above).
            unsafe { self.back_project_avx(g, f) };
            return;
        }
        self.back_project_any(g, f);
    }

    /// [`Self::back_project`] in 4-wide vectors: the same multiplications and additions, lane by
    /// lane, in the same order (no FMA).
    ///
    /// # Safety
    /// The CPU must support AVX.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx")]
    unsafe fn back_project_avx(&self, g: &BlockU, f: &mut SlotLanes) {
        use std::arch::x86_64::{_mm256_add_pd, _mm256_loadu_pd, _mm256_mul_pd, _mm256_storeu_pd};
        for k in 0..SLOTS {
            for c in 0..3 {
                // SAFETY: every pointer is to a whole `[f64; 4]`; unaligned loads and stores.
                unsafe {
                    let mut s = _mm256_loadu_pd(f[k][c].as_ptr());
                    for i in 0..U_ROWS {
                        let a = _mm256_loadu_pd(self.a[k][i].as_ptr());
                        s = _mm256_add_pd(s, _mm256_mul_pd(a, _mm256_loadu_pd(g[i][c].as_ptr())));
                    }
                    _mm256_storeu_pd(f[k][c].as_mut_ptr(), s);
                }
            }
        }
    }

    #[inline(always)]
    fn back_project_any(&self, g: &BlockU, f: &mut SlotLanes) {
        for k in 0..SLOTS {
            for c in 0..3 {
                let mut s = f[k][c];
                for i in 0..U_ROWS {
                    let (a, x) = (&self.a[k][i], &g[i][c]);
                    s = std::array::from_fn(|l| s[l] + a[l] * x[l]);
                }
                f[k][c] = s;
            }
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plate::{PlateSection, PlateSettings, ThinPlate};

    /// The back-projection chosen at run time (AVX intrinsics where the CPU has them) gives bitwise
    /// the portable result.
    #[test]
    fn run_time_kernel_choice_does_not_change_the_back_projection() {
        let section = PlateSection::new(7090.0, 0.187, 0.127, 1.384e-9).unwrap();
        let plate = ThinPlate::new(10.0, 5.0, &ThinPlate::flat_reference(10.0, 5.0), section, PlateSettings::default())
            .unwrap();
        let mut x = 0.3_f64;
        let mut next = || {
            x = (x * 3.7 + 0.1).fract();
            x - 0.5
        };
        let g: BlockU = std::array::from_fn(|_| std::array::from_fn(|_| std::array::from_fn(|_| next())));
        let (mut portable, mut chosen) = ([[[0.0; LANES]; 3]; SLOTS], [[[0.0; LANES]; 3]; SLOTS]);
        for block in &plate.blocks {
            block.back_project_any(&g, &mut portable);
            block.back_project(&g, &mut chosen);
        }
        assert_eq!(portable, chosen);
    }
}
