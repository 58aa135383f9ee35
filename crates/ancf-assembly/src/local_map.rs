//! The map of one element's (or connector's) local slots onto the free DOF: gather of the local
//! coordinates `e = G q`, scatter of the force `Gᵀ f` and of a matrix `Gᵀ K G` into the fixed
//! sparse pattern.
//!
//! `G` is a block matrix whose rows are slots and whose 3×3 blocks are `c·I₃`, one per term of a
//! [`SlotRef`]. The map is stored *term by term*: a slot with one term (every slot of today's
//! parallelogram sheets) yields exactly the operations of the former single-unknown map, in the
//! same order, so results on those sheets are bit-identical; a combination adds its terms.

use crate::dof::SlotRef;
use ancf_element::Vec3;

/// Marks a fixed DOF (no row) or a pattern entry that is not stored.
pub(crate) const NONE: u32 = u32::MAX;

/// Term-by-term map of one element or connector onto the free DOF.
pub(crate) struct LocalMap {
    /// Local slot of each term.
    slot_of: Box<[u32]>,
    /// Coefficient of each term.
    coeff: Box<[f64]>,
    /// Unknown of each term.
    gvec: Box<[usize]>,
    /// Free-DOF row of each (term, component), `NONE` when fixed.
    rows: Box<[u32]>,
    /// Pattern position of each (term·component)² pair, `NONE` outside the pattern.
    scatter: Box<[u32]>,
}

impl LocalMap {
    /// The map of `slots` given the free-DOF numbering (`NONE` for fixed components).
    pub(crate) fn new(dof_index: &[[u32; 3]], slots: &[SlotRef]) -> Self {
        let terms: Vec<(u32, usize, f64)> =
            slots.iter().enumerate().flat_map(|(k, s)| s.terms().map(move |(g, c)| (k as u32, g, c))).collect();
        LocalMap {
            slot_of: terms.iter().map(|t| t.0).collect(),
            coeff: terms.iter().map(|t| t.2).collect(),
            gvec: terms.iter().map(|t| t.1).collect(),
            rows: terms.iter().flat_map(|t| dof_index[t.1]).collect(),
            scatter: Box::new([]),
        }
    }

    /// Free-DOF rows, three per term.
    pub(crate) fn rows(&self) -> &[u32] {
        &self.rows
    }

    /// Store the pattern position of every (row, column) pair, `find(i, j)` (row-major).
    pub(crate) fn set_scatter(&mut self, find: impl Fn(u32, u32) -> u32) {
        let rows = &self.rows;
        self.scatter = rows.iter().flat_map(|&i| rows.iter().map(move |&j| (i, j))).map(|(i, j)| find(i, j)).collect();
    }

    /// Number of terms.
    pub(crate) fn term_count(&self) -> usize {
        self.coeff.len()
    }

    /// `(local slot, unknown, coefficient)` of term `t`.
    pub(crate) fn term(&self, t: usize) -> (usize, usize, f64) {
        (self.slot_of[t] as usize, self.gvec[t], self.coeff[t])
    }

    /// Pattern position of local (term·component) pair `(i, j)`.
    pub(crate) fn position(&self, i: usize, j: usize) -> u32 {
        self.scatter[i * self.rows.len() + j]
    }

    /// `force[row] += sign · c · f[slot]` for every term and component (the `Gᵀ f` scatter).
    pub(crate) fn scatter_force(&self, force: &mut [f64], f: &[Vec3], sign: f64) {
        for i in 0..self.rows.len() {
            if self.rows[i] != NONE {
                let t = i / 3;
                force[self.rows[i] as usize] += sign * self.coeff[t] * f[self.slot_of[t] as usize][i % 3];
            }
        }
    }

    /// `values += Gᵀ K G` on the pattern, `k` the dense row-major `(3n)²` local matrix of `n`
    /// slots.
    ///
    /// Loops by term and component, so no index is divided per entry; each entry gets
    /// `c_i · c_j · k` in the same order as an entry-by-entry loop (bitwise the same values).
    pub(crate) fn scatter_matrix(&self, values: &mut [f64], k: &[f64], slots: usize) {
        let (n3, m) = (3 * slots, self.rows.len());
        for (ti, (&ci, &si)) in self.coeff.iter().zip(self.slot_of.iter()).enumerate() {
            for a in 0..3 {
                let i = 3 * ti + a;
                let li = 3 * si as usize + a;
                let k_row = &k[li * n3..(li + 1) * n3];
                let positions = &self.scatter[i * m..(i + 1) * m];
                for (tj, (&cj, &sj)) in self.coeff.iter().zip(self.slot_of.iter()).enumerate() {
                    let cij = ci * cj;
                    let lj = 3 * sj as usize;
                    for b in 0..3 {
                        let idx = positions[3 * tj + b];
                        if idx != NONE {
                            values[idx as usize] += cij * k_row[lj + b];
                        }
                    }
                }
            }
        }
    }
}

/// Gather `e_k = Σ c q[g]` of every slot from a full state into `e`.
#[inline]
pub(crate) fn gather(slots: &[SlotRef], full: &[Vec3], e: &mut [Vec3]) {
    for (ek, s) in e.iter_mut().zip(slots) {
        *ek = s.value(full);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `Gᵀ K G` scattered into a dense pattern equals the dense product: three slots over four
    /// unknowns (a plain slot, a scaled one, a two-term combination), one unknown's z fixed.
    #[test]
    fn scatter_matrix_is_the_dense_triple_product() {
        let slots = [
            SlotRef::plain(0),
            SlotRef::scaled(2, -0.75),
            SlotRef::combination(&[(1, 0.5), (3, 1.5)]).expect("two terms fit"),
        ];
        // Free DOF: unknowns 0..4 × xyz, except unknown 3's z.
        let mut next = 0u32;
        let dof_index: Vec<[u32; 3]> = (0..4)
            .map(|g| {
                let mut row = [NONE; 3];
                for (c, r) in row.iter_mut().enumerate() {
                    if !(g == 3 && c == 2) {
                        *r = next;
                        next += 1;
                    }
                }
                row
            })
            .collect();
        let n = next as usize;
        let mut map = LocalMap::new(&dof_index, &slots);
        map.set_scatter(|i, j| if i == NONE || j == NONE { NONE } else { i * n as u32 + j });
        let n3 = 3 * slots.len();
        let k: Vec<f64> = (0..n3 * n3).map(|x| ((x * 37 % 101) as f64 - 50.0) / 7.0).collect();
        let mut values = vec![0.0; n * n];
        map.scatter_matrix(&mut values, &k, slots.len());
        // Dense G (n × 3·slots): column (slot, c) holds coefficient at (unknown, c).
        let mut g = vec![0.0; n * n3];
        for (s, slot) in slots.iter().enumerate() {
            for (u, c) in slot.terms() {
                for comp in 0..3 {
                    let row = dof_index[u][comp];
                    if row != NONE {
                        g[row as usize * n3 + 3 * s + comp] += c;
                    }
                }
            }
        }
        for r in 0..n {
            for col in 0..n {
                let mut expected = 0.0;
                for a in 0..n3 {
                    for b in 0..n3 {
                        expected += g[r * n3 + a] * k[a * n3 + b] * g[col * n3 + b];
                    }
                }
                // Sums of at most four O(10) products: rounding far below 1e-12.
                approx::assert_abs_diff_eq!(values[r * n + col], expected, epsilon = 1e-12);
            }
        }
    }
}
