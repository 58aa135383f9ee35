//! Division counts: every line (FOLD edge or ear-clipping diagonal) asks for
//! `ceil(length / element_size)`; the face splits tie lines into groups (union–find) and each
//! group takes its largest request, rounded up to even when a centroid split halves a member.
//! The rule and why it conforms are in the module docs ([`super`]).

use super::split::{FacePlan, LineRef};

/// Largest division count of one line.
pub(super) const MAX_DIVISIONS: f64 = 1e6;

/// Union–find with path halving.
struct Groups {
    parent: Vec<usize>,
}

impl Groups {
    fn find(&mut self, mut a: usize) -> usize {
        while self.parent[a] != a {
            self.parent[a] = self.parent[self.parent[a]];
            a = self.parent[a];
        }
        a
    }

    fn union(&mut self, a: usize, b: usize) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra != rb {
            self.parent[ra.max(rb)] = ra.min(rb);
        }
    }
}

/// Global line index of `line` on a face whose diagonals start at `diagonal_base`.
pub(super) fn line_index(line: LineRef, diagonal_base: usize) -> usize {
    match line {
        LineRef::Edge(e) => e,
        LineRef::Diagonal(d) => diagonal_base + d,
    }
}

/// `ceil(length / h)`, at least 1; `None` past [`MAX_DIVISIONS`].
fn request(length: f64, h: f64) -> Option<usize> {
    let n = (length / h).ceil();
    (n <= MAX_DIVISIONS).then_some(n.max(1.0) as usize)
}

/// The division count of every line (`lengths`: FOLD edges first, then each face's diagonals from
/// `bases[f]`), or `None` when one would exceed [`MAX_DIVISIONS`].
pub(super) fn division_counts(lengths: &[f64], plans: &[FacePlan], bases: &[usize], h: f64) -> Option<Vec<usize>> {
    let mut need = lengths.iter().map(|&l| request(l, h)).collect::<Option<Vec<usize>>>()?;
    let mut even = vec![false; lengths.len()];
    let mut groups = Groups { parent: (0..lengths.len()).collect() };
    for (plan, &base) in plans.iter().zip(bases) {
        for poly in &plan.polygons {
            let n = poly.sides.len();
            let line = |k: usize| line_index(poly.sides[k % n].line, base);
            if poly.centroid.is_none() {
                groups.union(line(0), line(2));
                groups.union(line(1), line(3));
                continue;
            }
            for k in 0..n {
                // Spoke k (centroid → midpoint of side k) is opposite half of side k − 1 in quad k
                // and half of side k + 1 in quad k + 1: those two sides are tied, at twice its count.
                let (before, after) = (line(k + n - 1), line(k + 1));
                even[line(k)] = true;
                groups.union(before, after);
                need[after] = need[after].max(2 * request(poly.spoke_lengths[k], h)?);
            }
        }
    }
    let mut group_need = vec![0usize; lengths.len()];
    let mut group_even = vec![false; lengths.len()];
    for l in 0..lengths.len() {
        let r = groups.find(l);
        group_need[r] = group_need[r].max(need[l]);
        group_even[r] |= even[l];
    }
    Some(
        (0..lengths.len())
            .map(|l| {
                let r = groups.find(l);
                group_need[r] + usize::from(group_even[r] && group_need[r] % 2 == 1)
            })
            .collect(),
    )
}
