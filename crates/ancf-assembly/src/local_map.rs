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
    pub(crate) fn scatter_matrix(&self, values: &mut [f64], k: &[f64], slots: usize) {
        let (n3, m) = (3 * slots, self.rows.len());
        for i in 0..m {
            let ci = self.coeff[i / 3];
            let li = 3 * self.slot_of[i / 3] as usize + i % 3;
            for j in 0..m {
                let idx = self.scatter[i * m + j];
                if idx != NONE {
                    let lj = 3 * self.slot_of[j / 3] as usize + j % 3;
                    values[idx as usize] += ci * self.coeff[j / 3] * k[li * n3 + lj];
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
