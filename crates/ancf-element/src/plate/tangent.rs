//! The element tangent `∂²U/∂e² = Σ_g W_g (A_g ⊗ I₃)ᵀ H_g (A_g ⊗ I₃)` (§4.6 in the
//! per-Gauss-point form, `H_g` from [`super::hessian`]).
//!
//! The Kronecker product is done Cartesian component pair by component pair:
//! `K^{cd} = Σ_g A_gᵀ (W_g H_g^{cd}) A_g` (12×12, `H_g^{cd}[i][j] = H_g[3i+c][3j+d]`), which is
//! the 36×36 tangent at rows `3k + c`, columns `3l + d`. Only the pairs `c ≤ d` are formed
//! (`K^{dc} = (K^{cd})ᵀ`), and of `K^{cc}` only the upper triangle (in 2×2 tiles), so each entry of
//! the symmetric tangent is computed once and mirrored. All loops have fixed lengths so that they
//! vectorise; on x86-64 CPUs with AVX the same code runs 4-wide, chosen at run time.

use super::gauss_point::U_ROWS;
use super::hessian::DensityHessian;
use super::PLATE_DOF;
use crate::shape::SLOTS;

/// The component pairs `(c, d)`, `c ≤ d`, whose blocks `K^{cd}` are formed.
const PAIRS: [(usize, usize); 6] = [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)];

/// Running sums `K^{cd}` over the Gauss points, in the order of [`PAIRS`].
pub(super) struct TangentAccumulator {
    blocks: [[[f64; SLOTS]; SLOTS]; PAIRS.len()],
}

/// `M = H^{cd} A` (5×12), with `H^{cd}[i][j] = H[3i+c][3j+d]`.
#[inline(always)]
fn hessian_times_a<const C: usize, const D: usize>(
    h: &DensityHessian,
    a: &[[f64; SLOTS]; U_ROWS],
) -> [[f64; SLOTS]; U_ROWS] {
    let mut m = [[0.0; SLOTS]; U_ROWS];
    for i in 0..U_ROWS {
        let mut row = [0.0; SLOTS];
        for j in 0..U_ROWS {
            let hij = h[3 * i + C][3 * j + D];
            for l in 0..SLOTS {
                row[l] += hij * a[j][l];
            }
        }
        m[i] = row;
    }
    m
}

/// `K[k][FROM..] += Σ_i A[i][k] M[i][FROM..]` for the rows `k` in `rows`.
#[inline(always)]
fn add_rows<const FROM: usize>(
    kcd: &mut [[f64; SLOTS]; SLOTS],
    rows: std::ops::Range<usize>,
    a: &[[f64; SLOTS]; U_ROWS],
    m: &[[f64; SLOTS]; U_ROWS],
) {
    for k in rows {
        let mut row = [0.0; SLOTS];
        row[FROM..].copy_from_slice(&kcd[k][FROM..]);
        for i in 0..U_ROWS {
            let aik = a[i][k];
            for l in FROM..SLOTS {
                row[l] += aik * m[i][l];
            }
        }
        kcd[k][FROM..].copy_from_slice(&row[FROM..]);
    }
}

/// `K^{cd} += Aᵀ H^{cd} A`, all of it for `c ≠ d`, the upper triangle in 2×2 tiles for `c = d`.
#[inline(always)]
fn add_pair<const C: usize, const D: usize>(
    kcd: &mut [[f64; SLOTS]; SLOTS],
    a: &[[f64; SLOTS]; U_ROWS],
    h: &DensityHessian,
) {
    let m = hessian_times_a::<C, D>(h, a);
    if C != D {
        add_rows::<0>(kcd, 0..SLOTS, a, &m);
    } else {
        add_rows::<0>(kcd, 0..2, a, &m);
        add_rows::<2>(kcd, 2..4, a, &m);
        add_rows::<4>(kcd, 4..6, a, &m);
        add_rows::<6>(kcd, 6..8, a, &m);
        add_rows::<8>(kcd, 8..10, a, &m);
        add_rows::<10>(kcd, 10..12, a, &m);
    }
}

impl TangentAccumulator {
    pub(super) fn new() -> Self {
        TangentAccumulator { blocks: [[[0.0; SLOTS]; SLOTS]; PAIRS.len()] }
    }

    /// Adds `(A ⊗ I₃)ᵀ H (A ⊗ I₃)` for one Gauss point (`H` already times `W_g`).
    pub(super) fn add(&mut self, a: &[[f64; SLOTS]; U_ROWS], h: &DensityHessian) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx") {
            // SAFETY: the CPU supports AVX (checked just above).
            unsafe { self.add_avx(a, h) };
            return;
        }
        self.add_any(a, h);
    }

    /// [`Self::add`] compiled for 4-wide vectors. Every entry is the same sequence of IEEE
    /// multiplications and additions as in the portable build (no FMA, no reassociation), so the
    /// tangent is bitwise identical on machines with and without AVX.
    ///
    /// # Safety
    /// The CPU must support AVX.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx")]
    unsafe fn add_avx(&mut self, a: &[[f64; SLOTS]; U_ROWS], h: &DensityHessian) {
        self.add_any(a, h);
    }

    #[inline(always)]
    fn add_any(&mut self, a: &[[f64; SLOTS]; U_ROWS], h: &DensityHessian) {
        let [k00, k01, k02, k11, k12, k22] = &mut self.blocks; // the order of PAIRS
        add_pair::<0, 0>(k00, a, h);
        add_pair::<0, 1>(k01, a, h);
        add_pair::<0, 2>(k02, a, h);
        add_pair::<1, 1>(k11, a, h);
        add_pair::<1, 2>(k12, a, h);
        add_pair::<2, 2>(k22, a, h);
    }

    /// Writes the full 36×36 row-major tangent (every entry overwritten).
    pub(super) fn write(&self, kt: &mut [f64]) {
        let kt = &mut kt[..PLATE_DOF * PLATE_DOF];
        for (kcd, &(c, d)) in self.blocks.iter().zip(&PAIRS) {
            for k in 0..SLOTS {
                for l in 0..SLOTS {
                    let v = if c == d && l < k { kcd[l][k] } else { kcd[k][l] };
                    kt[(3 * k + c) * PLATE_DOF + 3 * l + d] = v;
                    kt[(3 * l + d) * PLATE_DOF + 3 * k + c] = v;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::array::from_fn;

    /// The kernel chosen at run time (4-wide with AVX) gives bitwise the portable result.
    #[test]
    fn run_time_kernel_choice_does_not_change_the_tangent() {
        let mut x = 0.3_f64;
        let mut next = || {
            x = (x * 3.7 + 0.1).fract();
            x - 0.5
        };
        let a: [[f64; SLOTS]; U_ROWS] = from_fn(|_| from_fn(|_| next()));
        let h: DensityHessian = from_fn(|_| from_fn(|_| next()));
        let (mut portable, mut chosen) = (TangentAccumulator::new(), TangentAccumulator::new());
        for _ in 0..3 {
            portable.add_any(&a, &h);
            chosen.add(&a, &h);
        }
        assert_eq!(portable.blocks, chosen.blocks);
    }
}
