//! Node and quad generation once every line's division count is known: vertex nodes (one per
//! cluster of faces around the vertex, see the module docs on cuts), line nodes created once per
//! line (once per side for a C edge), spokes, and each four-sided patch gridded n × m by its
//! bilinear map.

use super::geometry::{lerp, P3};
use super::split::{FacePlan, Polygon, Side};
use super::{divisions::line_index, MeshNode, MeshQuad, NodeOrigin};
use fold_format::{Assignment, Frame};
use std::collections::HashMap;

/// Owner key of a line shared by all its faces (every line but a C edge's).
const SHARED: usize = usize::MAX;

pub(super) struct Builder<'a> {
    pub frame: &'a Frame,
    pub positions: &'a [P3],
    /// Division count per line (FOLD edges, then diagonals).
    pub counts: &'a [usize],
    /// End vertices per line.
    pub ends: &'a [[usize; 2]],
    pub nodes: Vec<MeshNode>,
    pub quads: Vec<MeshQuad>,
    /// Per vertex: (face, node) for every face at it.
    vertex_nodes: Vec<Vec<(usize, usize)>>,
    /// (line, owner face or SHARED) → nodes from the line's first end to its second.
    pub line_nodes: HashMap<(usize, usize), Vec<usize>>,
}

impl<'a> Builder<'a> {
    pub fn new(frame: &'a Frame, positions: &'a [P3], counts: &'a [usize], ends: &'a [[usize; 2]]) -> Self {
        let mut b = Builder {
            frame,
            positions,
            counts,
            ends,
            nodes: Vec::new(),
            quads: Vec::new(),
            vertex_nodes: Vec::new(),
            line_nodes: HashMap::new(),
        };
        b.vertex_nodes = (0..frame.vertices().len()).map(|v| b.vertex_clusters(v)).collect();
        b
    }

    fn add_node(&mut self, position: P3, origin: NodeOrigin) -> usize {
        self.nodes.push(MeshNode { position, origin });
        self.nodes.len() - 1
    }

    /// The faces at vertex `v`, each with its node: one node unless a C edge leaves `v`, then one per
    /// group of faces joined around `v` by edges other than C.
    fn vertex_clusters(&mut self, v: usize) -> Vec<(usize, usize)> {
        let topology = self.frame.topology();
        let faces = topology.vertex_faces(v).to_vec();
        let mut label: Vec<usize> = (0..faces.len()).collect();
        let cut_here = topology.vertex_edges(v).iter().any(|&e| self.frame.edges()[e].assignment == Assignment::Cut);
        if !cut_here {
            label.fill(0);
        }
        let mut changed = cut_here;
        while changed {
            changed = false;
            for &e in topology.vertex_edges(v) {
                let along = topology.edge_faces(e);
                if self.frame.edges()[e].assignment == Assignment::Cut || along.len() != 2 {
                    continue;
                }
                let (Some(a), Some(b)) =
                    (faces.iter().position(|&f| f == along[0].face), faces.iter().position(|&f| f == along[1].face))
                else {
                    continue;
                };
                let low = label[a].min(label[b]);
                if label[a] != label[b] {
                    let high = label[a].max(label[b]);
                    label.iter_mut().filter(|l| **l == high).for_each(|l| *l = low);
                    changed = true;
                }
            }
        }
        let mut node_of_label: HashMap<usize, usize> = HashMap::new();
        let mut out = Vec::with_capacity(faces.len());
        for (i, &f) in faces.iter().enumerate() {
            let node = *node_of_label
                .entry(label[i])
                .or_insert_with(|| self.add_node(self.positions[v], NodeOrigin::Vertex(v)));
            out.push((f, node));
        }
        out
    }

    fn vertex_node(&self, v: usize, face: usize) -> usize {
        self.vertex_nodes[v].iter().find(|(f, _)| *f == face).map_or(0, |&(_, n)| n)
    }

    /// Nodes along `line` as face `face` sees it, from the line's first end to its second.
    pub fn line(&mut self, line: usize, face: usize) -> Vec<usize> {
        let edge_count = self.frame.edges().len();
        let cut = line < edge_count && self.frame.edges()[line].assignment == Assignment::Cut;
        let key = (line, if cut { face } else { SHARED });
        if let Some(nodes) = self.line_nodes.get(&key) {
            return nodes.clone();
        }
        let [a, b] = self.ends[line];
        let (start, end) = (self.vertex_node(a, face), self.vertex_node(b, face));
        let (pa, pb) = (self.positions[a], self.positions[b]);
        let count = self.counts[line];
        let mut nodes = vec![start];
        for i in 1..count {
            let origin = if line < edge_count {
                NodeOrigin::Edge { edge: line, assignment: self.frame.edges()[line].assignment, index: i }
            } else {
                NodeOrigin::Face(face)
            };
            nodes.push(self.add_node(lerp(pa, pb, i as f64 / count as f64), origin));
        }
        nodes.push(end);
        self.line_nodes.insert(key, nodes.clone());
        nodes
    }

    /// Nodes along polygon side `side` from its corner to the next.
    fn side(&mut self, side: Side, face: usize, base: usize) -> Vec<usize> {
        let mut nodes = self.line(line_index(side.line, base), face);
        if !side.forward {
            nodes.reverse();
        }
        nodes
    }

    /// Grid every polygon of face `face` (its diagonals from global line `base`).
    pub fn face(&mut self, face: usize, plan: &FacePlan, base: usize) {
        for poly in &plan.polygons {
            match poly.centroid {
                None => {
                    let sides: Vec<Vec<usize>> = poly.sides.iter().map(|&s| self.side(s, face, base)).collect();
                    self.patch(face, [&sides[0], &sides[1], &sides[2], &sides[3]]);
                }
                Some(centroid) => self.centroid_split(face, poly, centroid, base),
            }
        }
    }

    /// Quads k = (corner k, midpoint k, centroid, midpoint k − 1), spokes from the midpoints.
    fn centroid_split(&mut self, face: usize, poly: &Polygon, centroid: P3, base: usize) {
        let n = poly.sides.len();
        let full: Vec<Vec<usize>> = poly.sides.iter().map(|&s| self.side(s, face, base)).collect();
        let centre = self.add_node(centroid, NodeOrigin::Face(face));
        let spokes: Vec<Vec<usize>> = (0..n)
            .map(|k| {
                let mid = full[k][full[k].len() / 2];
                let count = self.counts[line_index(poly.sides[(k + 1) % n].line, base)] / 2;
                let (pm, pc) = (self.nodes[mid].position, centroid);
                let mut nodes = vec![mid];
                for i in 1..count {
                    nodes.push(self.add_node(lerp(pm, pc, i as f64 / count as f64), NodeOrigin::Face(face)));
                }
                nodes.push(centre);
                nodes
            })
            .collect();
        for k in 0..n {
            let prev = (k + n - 1) % n;
            let first_half = full[k][..=full[k].len() / 2].to_vec();
            let second_half = full[prev][full[prev].len() / 2..].to_vec();
            let back: Vec<usize> = spokes[prev].iter().rev().copied().collect();
            self.patch(face, [&first_half, &spokes[k], &back, &second_half]);
        }
    }

    /// Grid the patch bounded by `sides` (P0→P1, P1→P2, P2→P3, P3→P0; opposite sides of equal
    /// length by the tying rule) with the bilinear map of its corners.
    fn patch(&mut self, face: usize, sides: [&[usize]; 4]) {
        let n = sides[0].len().min(sides[2].len()) - 1;
        let m = sides[1].len().min(sides[3].len()) - 1;
        let corner = |s: &[usize], at: usize| s[at.min(s.len() - 1)];
        let p = [corner(sides[0], 0), corner(sides[0], n), corner(sides[1], m), corner(sides[2], n)]
            .map(|c| self.nodes[c].position);
        let mut grid = vec![vec![0usize; m + 1]; n + 1];
        for i in 0..=n {
            for j in 0..=m {
                grid[i][j] = match (i, j) {
                    (_, 0) => sides[0][i],
                    (i, j) if i == n => sides[1][j],
                    (i, j) if j == m => sides[2][n - i],
                    (0, j) => sides[3][m - j],
                    _ => {
                        let (s, t) = (i as f64 / n as f64, j as f64 / m as f64);
                        let x = lerp(lerp(p[0], p[1], s), lerp(p[3], p[2], s), t);
                        self.add_node(x, NodeOrigin::Face(face))
                    }
                };
            }
        }
        for i in 0..n {
            for j in 0..m {
                let nodes = [grid[i][j], grid[i + 1][j], grid[i + 1][j + 1], grid[i][j + 1]];
                self.quads.push(MeshQuad { nodes, face });
            }
        }
    }
}
