//! Nested-dissection ordering of a structurally symmetric sparse pattern, from its graph alone.
//!
//! A plate mesh's iteration matrix is the graph of a 2D mesh whose nodes carry several unknowns
//! each (9 for an ANCF thin-plate node). [`nested_dissection`] first merges unknowns with
//! identical columns — the unknowns of one node — into one graph vertex weighted by their count,
//! then splits the vertex graph recursively: a breadth-first level structure from a
//! pseudo-peripheral vertex (George & Liu 1981, §4.3 and §8.2) gives as separator the level that
//! balances the two sides, trimmed of the vertices that touch only one side; the two sides are
//! numbered first, the separator last. Small parts are numbered in their level order. The result
//! is the permutation faer takes as
//! [`SymmetricOrdering::Custom`](faer::sparse::linalg::cholesky::SymmetricOrdering::Custom).
//!
//! [`factor_flops`] counts the work of a supernodal symbolic factorization, so that
//! [`crate::cholesky::SparseCholesky`] keeps whichever of AMD and nested dissection does less.

use std::collections::HashMap;

use faer::sparse::linalg::cholesky::{SymbolicCholesky, SymbolicCholeskyRaw};

use crate::Pattern;

/// Parts of at most this many vertices (mesh nodes) are not split further.
const LEAF_VERTICES: usize = 8;

/// The vertex graph of a pattern: unknowns with identical columns merged.
struct Graph {
    /// For each vertex, its unknowns (in increasing order).
    members: Vec<Vec<usize>>,
    adj_ptr: Vec<usize>,
    adj: Vec<usize>,
}

impl Graph {
    fn new(pattern: Pattern<'_>) -> Self {
        let n = pattern.col_ptr.len() - 1;
        let column = |j: usize| &pattern.row_idx[pattern.col_ptr[j]..pattern.col_ptr[j + 1]];
        let mut vertex_of = vec![0usize; n];
        let mut members: Vec<Vec<usize>> = Vec::new();
        let mut seen: HashMap<&[usize], usize> = HashMap::new();
        for j in 0..n {
            let v = *seen.entry(column(j)).or_insert_with(|| {
                members.push(Vec::new());
                members.len() - 1
            });
            members[v].push(j);
            vertex_of[j] = v;
        }
        let (mut adj_ptr, mut adj) = (vec![0], Vec::new());
        let mut mark = vec![usize::MAX; members.len()];
        for (v, unknowns) in members.iter().enumerate() {
            mark[v] = v;
            for &i in column(unknowns[0]) {
                let w = vertex_of[i];
                if mark[w] != v {
                    mark[w] = v;
                    adj.push(w);
                }
            }
            adj_ptr.push(adj.len());
        }
        Self { members, adj_ptr, adj }
    }

    fn neighbours(&self, v: usize) -> &[usize] {
        &self.adj[self.adj_ptr[v]..self.adj_ptr[v + 1]]
    }
}

/// Scratch of the recursion: which part each vertex belongs to, and breadth-first levels.
struct Dissection<'g> {
    graph: &'g Graph,
    /// Part label of each vertex (only vertices labelled with the current part are visited).
    part: Vec<usize>,
    /// Search stamp of each vertex (the stamp of the search that reached it).
    level: Vec<usize>,
    stamp: usize,
    next_label: usize,
    /// Vertices in elimination order.
    order: Vec<usize>,
}

impl Dissection<'_> {
    /// Breadth-first search from `root` within part `label`: the vertices in level order and the
    /// start of each level.
    fn levels(&mut self, root: usize, label: usize) -> (Vec<usize>, Vec<usize>) {
        let mut queue = vec![root];
        let mut starts = vec![0];
        self.stamp += 1;
        let stamp = self.stamp;
        self.level[root] = stamp;
        let mut head = 0;
        while head < queue.len() {
            let end = queue.len();
            for k in head..end {
                for &w in self.graph.neighbours(queue[k]) {
                    if self.part[w] == label && self.level[w] != stamp {
                        self.level[w] = stamp;
                        queue.push(w);
                    }
                }
            }
            head = end;
            if queue.len() > end {
                starts.push(end);
            }
        }
        starts.push(queue.len());
        (queue, starts)
    }

    /// Levels from a pseudo-peripheral vertex of the component of `start` (George & Liu's
    /// search: move to a vertex of least degree in the last level while the depth grows).
    fn peripheral_levels(&mut self, start: usize, label: usize) -> (Vec<usize>, Vec<usize>) {
        let (mut order, mut starts) = self.levels(start, label);
        loop {
            let last = &order[starts[starts.len() - 2]..];
            let degree = |v: &&usize| self.graph.neighbours(**v).iter().filter(|&&w| self.part[w] == label).count();
            let Some(&far) = last.iter().min_by_key(degree) else { break };
            let (o, s) = self.levels(far, label);
            if s.len() <= starts.len() {
                break;
            }
            (order, starts) = (o, s);
        }
        (order, starts)
    }

    fn weight(&self, vertices: &[usize]) -> usize {
        vertices.iter().map(|&v| self.graph.members[v].len()).sum()
    }

    /// Numbers the vertices of part `label` (listed in `vertices`), separators last.
    fn dissect(&mut self, vertices: Vec<usize>, label: usize) {
        if vertices.len() <= LEAF_VERTICES {
            self.order.extend(&vertices);
            return;
        }
        let (levels, starts) = self.peripheral_levels(vertices[0], label);
        if levels.len() < vertices.len() {
            // Disconnected: each component on its own (each is connected, so this recursion
            // is one level deep).
            for (component, c) in self.components(&vertices, label) {
                self.dissect(component, c);
            }
            return;
        }
        if starts.len() < 4 {
            self.order.extend(&levels);
            return;
        }
        let m = self.separator_level(&levels, &starts);
        let (before, sep_level, after) =
            (&levels[..starts[m]], &levels[starts[m]..starts[m + 1]], &levels[starts[m + 1]..]);
        let (a, b) = (self.new_label(), self.new_label());
        for &v in before {
            self.part[v] = a;
        }
        for &v in after {
            self.part[v] = b;
        }
        // Separator vertices with no neighbour on the far side join the near side.
        let (mut near, mut separator) = (before.to_vec(), Vec::new());
        for &v in sep_level {
            if self.graph.neighbours(v).iter().any(|&w| self.part[w] == b) {
                separator.push(v);
            } else {
                near.push(v);
            }
        }
        for &v in &near {
            self.part[v] = a;
        }
        for &v in &separator {
            self.part[v] = usize::MAX;
        }
        self.dissect(near, a);
        self.dissect(after.to_vec(), b);
        self.order.extend(&separator);
    }

    /// The level whose removal balances the weights on both sides best, preferring a small
    /// level among those that leave each side at least 40 % of the rest.
    fn separator_level(&self, levels: &[usize], starts: &[usize]) -> usize {
        let nlev = starts.len() - 1;
        let w: Vec<usize> = (0..nlev).map(|l| self.weight(&levels[starts[l]..starts[l + 1]])).collect();
        let total: usize = w.iter().sum();
        let mut before = w[0];
        let mut best: Option<(usize, usize, usize)> = None; // (level, separator weight, imbalance)
        let mut balanced: Option<(usize, usize)> = None;
        for (l, &wl) in w.iter().enumerate().take(nlev - 1).skip(1) {
            let after = total - before - wl;
            let (lo, hi) = (before.min(after), before.max(after));
            let imbalance = hi - lo;
            if balanced.map_or(true, |(_, i)| imbalance < i) {
                balanced = Some((l, imbalance));
            }
            if 5 * lo >= 2 * (lo + hi) && best.map_or(true, |(_, s, i)| (wl, imbalance) < (s, i)) {
                best = Some((l, wl, imbalance));
            }
            before += wl;
        }
        best.map(|b| b.0).or(balanced.map(|b| b.0)).unwrap_or(nlev / 2)
    }

    /// The connected components of part `label`, each moved to a part of its own.
    fn components(&mut self, vertices: &[usize], label: usize) -> Vec<(Vec<usize>, usize)> {
        let mut out = Vec::new();
        for &v in vertices {
            if self.part[v] != label {
                continue;
            }
            let c = self.new_label();
            self.part[v] = c;
            let mut component = vec![v];
            let mut head = 0;
            while head < component.len() {
                let u = component[head];
                head += 1;
                for &w in self.graph.neighbours(u) {
                    if self.part[w] == label {
                        self.part[w] = c;
                        component.push(w);
                    }
                }
            }
            out.push((component, c));
        }
        out
    }

    fn new_label(&mut self) -> usize {
        self.next_label += 1;
        self.next_label
    }
}

/// Nested-dissection permutation of a structurally symmetric `pattern` (see the
/// [module docs](self)): `(fwd, inv)` with `fwd[k]` the unknown eliminated `k`-th and
/// `inv[fwd[k]] = k`.
pub fn nested_dissection(pattern: Pattern<'_>) -> (Vec<usize>, Vec<usize>) {
    let graph = Graph::new(pattern);
    let nv = graph.members.len();
    let mut d =
        Dissection { graph: &graph, part: vec![0; nv], level: vec![0; nv], stamp: 0, next_label: 0, order: Vec::new() };
    d.dissect((0..nv).collect(), 0);
    let fwd: Vec<usize> = d.order.iter().flat_map(|&v| graph.members[v].iter().copied()).collect();
    let mut inv = vec![0; fwd.len()];
    for (k, &j) in fwd.iter().enumerate() {
        inv[j] = k;
    }
    (fwd, inv)
}

/// Floating-point operations of the numeric factorization a symbolic Cholesky describes:
/// `Σ c²` over the columns of L, `c` a column's stored entries (diagonal included; for a
/// supernodal factor, the dense supernode blocks with their explicit zeros, which is the work
/// the kernels do).
pub fn factor_flops(symbolic: &SymbolicCholesky<usize>) -> f64 {
    match symbolic.raw() {
        SymbolicCholeskyRaw::Supernodal(s) => {
            let mut flops = 0.0;
            for k in 0..s.n_supernodes() {
                let width = s.supernode_end()[k] - s.supernode_begin()[k];
                let below = s.col_ptr_for_row_idx()[k + 1] - s.col_ptr_for_row_idx()[k];
                flops += (0..width).map(|c| ((width - c + below) as f64).powi(2)).sum::<f64>();
            }
            flops
        }
        SymbolicCholeskyRaw::Simplicial(s) => s.col_ptr().windows(2).map(|w| ((w[1] - w[0]) as f64).powi(2)).sum(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A `g × g` grid of nodes with `b` unknowns each, every node coupled to its 8 neighbours.
    fn grid(g: usize, b: usize) -> (Vec<usize>, Vec<usize>) {
        let (mut cp, mut ri) = (vec![0], vec![]);
        for j in 0..g * g * b {
            let (x, y) = (((j / b) % g) as i64, ((j / b) / g) as i64);
            let mut rows = vec![];
            for dy in -1..=1 {
                for dx in -1..=1 {
                    let (u, w) = (x + dx, y + dy);
                    if (0..g as i64).contains(&u) && (0..g as i64).contains(&w) {
                        let m = w as usize * g + u as usize;
                        rows.extend((0..b).map(|c| m * b + c));
                    }
                }
            }
            rows.sort_unstable();
            ri.extend(rows);
            cp.push(ri.len());
        }
        (cp, ri)
    }

    #[test]
    fn is_a_permutation_that_keeps_node_unknowns_together() {
        let (cp, ri) = grid(13, 3);
        let (fwd, inv) = nested_dissection(Pattern { col_ptr: &cp, row_idx: &ri });
        let mut sorted = fwd.clone();
        sorted.sort_unstable();
        assert_eq!(sorted, (0..13 * 13 * 3).collect::<Vec<_>>());
        for (k, &j) in fwd.iter().enumerate() {
            assert_eq!(inv[j], k);
        }
        for chunk in fwd.chunks(3) {
            assert_eq!((chunk[0] / 3, chunk[1] / 3, chunk[2] / 3), (chunk[0] / 3, chunk[0] / 3, chunk[0] / 3));
        }
    }

    #[test]
    fn orders_many_components() {
        // A diagonal matrix: 20,000 components of one vertex each, no deep recursion.
        let n = 20_000;
        let (cp, ri): (Vec<usize>, Vec<usize>) = ((0..=n).collect(), (0..n).collect());
        let (fwd, _) = nested_dissection(Pattern { col_ptr: &cp, row_idx: &ri });
        let mut sorted = fwd.clone();
        sorted.sort_unstable();
        assert_eq!(sorted, (0..n).collect::<Vec<_>>());
    }

    #[test]
    fn flops_of_a_dense_factor() {
        // Dense 5 × 5: column j of L holds 5 − j entries whatever the ordering and supernodes,
        // Σ c² = 25 + 16 + 9 + 4 + 1 = 55.
        let cp: Vec<usize> = (0..=5).map(|j| 5 * j).collect();
        let ri: Vec<usize> = (0..25).map(|k| k % 5).collect();
        let ch = crate::cholesky::SparseCholesky::new(5, Pattern { col_ptr: &cp, row_idx: &ri }).unwrap();
        assert_eq!(ch.factor_flops(), 55.0);
        assert_eq!(ch.factor_nnz(), 25); // the supernode block is stored dense
    }

    #[test]
    fn separates_a_grid_last() {
        // The last vertices numbered form the top separator: removing them disconnects the grid
        // into two parts of comparable size, and a straight or bent cut of a 31 × 31 grid has at
        // most ~2·31 nodes (a balanced level of the 8-neighbour grid).
        let g = 31;
        let (cp, ri) = grid(g, 1);
        let (fwd, _) = nested_dissection(Pattern { col_ptr: &cp, row_idx: &ri });
        let n = g * g;
        for sep in 1..=2 * g {
            let removed: std::collections::HashSet<usize> = fwd[n - sep..].iter().copied().collect();
            let start = fwd[0];
            let mut seen = vec![false; n];
            let mut stack = vec![start];
            seen[start] = true;
            while let Some(v) = stack.pop() {
                for &w in &ri[cp[v]..cp[v + 1]] {
                    if !seen[w] && !removed.contains(&w) {
                        seen[w] = true;
                        stack.push(w);
                    }
                }
            }
            let reached = seen.iter().filter(|&&s| s).count();
            if reached < n - sep {
                assert!(5 * reached >= n - sep, "unbalanced: {reached} of {}", n - sep);
                return;
            }
        }
        panic!("no separator among the last {} vertices", 2 * g);
    }
}
