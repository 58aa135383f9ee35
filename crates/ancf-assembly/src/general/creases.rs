//! Crease segments of a general quad sheet (maximal straight chains of crease edges between one
//! pair of facets) and their crease nodes, where the TSDAs act.

use super::geometry::{cross2, edge_key, EdgeKind, Geometry};
use super::sectors::RayRecord;
use super::{GeneralMeshError, QuadSheet};
use crate::sheet::{CreaseNode, CreaseSegment};
use ancf_element::Vec3;
use std::collections::HashMap;

/// The crease segments: ordered nodes, direction, and the segment of every crease edge.
pub(super) struct Segments {
    pub nodes: Vec<Vec<usize>>,
    /// Unit 3D direction from the first node to the last.
    pub direction: Vec<Vec3>,
    pub of_edge: HashMap<(usize, usize), usize>,
}

fn facet_pair(geo: &Geometry<'_>, p: usize, q: usize) -> (usize, usize) {
    let list = &geo.edges[&edge_key(p, q)];
    let (f, g) = (geo.sheet.elements[list[0]].facet, geo.sheet.elements[list[1]].facet);
    (f.min(g), f.max(g))
}

impl Segments {
    pub fn new(geo: &Geometry<'_>) -> Result<Self, GeneralMeshError> {
        let n = geo.sheet.nodes.len();
        let mut rays = vec![0usize; n];
        let mut crease: Vec<Vec<usize>> = vec![Vec::new(); n];
        let mut keys: Vec<(usize, usize)> = geo.edges.keys().copied().collect();
        keys.sort_unstable(); // deterministic segment numbering
        for &(p, q) in &keys {
            match geo.edge_kind(p, q) {
                EdgeKind::Interior => {}
                EdgeKind::Boundary => {
                    rays[p] += 1;
                    rays[q] += 1;
                }
                EdgeKind::Crease => {
                    rays[p] += 1;
                    rays[q] += 1;
                    crease[p].push(q);
                    crease[q].push(p);
                }
            }
        }
        let tol = geo.options.tolerance;
        // A crease runs straight through p: exactly two rays, both crease edges of one facet pair,
        // collinear.
        let through = |p: usize| {
            rays[p] == 2
                && crease[p].len() == 2
                && facet_pair(geo, p, crease[p][0]) == facet_pair(geo, p, crease[p][1])
                && geo.direction(p, crease[p][0]).cross(&geo.direction(p, crease[p][1])).norm() <= tol
        };
        let mut seg = Segments { nodes: Vec::new(), direction: Vec::new(), of_edge: HashMap::new() };
        for &(p, q) in &keys {
            if geo.edge_kind(p, q) != EdgeKind::Crease || seg.of_edge.contains_key(&(p, q)) {
                continue;
            }
            // Walk back from p to the chain's start, then forward to its end.
            let (mut a, mut b) = (q, p);
            while through(b) {
                let next = if crease[b][0] == a { crease[b][1] } else { crease[b][0] };
                (a, b) = (b, next);
            }
            let mut chain = vec![b, a];
            while through(*chain.last().expect("two nodes")) {
                let (prev, last) = (chain[chain.len() - 2], chain[chain.len() - 1]);
                let next = if crease[last][0] == prev { crease[last][1] } else { crease[last][0] };
                chain.push(next);
            }
            let id = seg.nodes.len();
            for w in chain.windows(2) {
                seg.of_edge.insert(edge_key(w[0], w[1]), id);
            }
            seg.direction.push(geo.direction(chain[0], *chain.last().expect("two nodes")));
            seg.nodes.push(chain);
        }
        Ok(seg)
    }

    /// Flat-pattern ends of every segment.
    pub fn flat_segments(&self, sheet: &QuadSheet) -> Vec<CreaseSegment> {
        self.nodes
            .iter()
            .map(|c| CreaseSegment { start: sheet.nodes[c[0]].flat, end: sheet.nodes[c[c.len() - 1]].flat })
            .collect()
    }

    /// One crease node per segment and node on it: axis = the ray tangent along the segment,
    /// transverse vectors signed so that `t̂ × y` is each facet's normal, facet b on the left of
    /// t̂ (as [`crate::mesh_sheet`] does).
    pub fn crease_nodes(&self, geo: &Geometry<'_>, rays: &[RayRecord]) -> Result<Vec<CreaseNode>, GeneralMeshError> {
        let by_ends: HashMap<(usize, usize), &RayRecord> = rays.iter().map(|r| ((r.node, r.other), r)).collect();
        let mut out = Vec::new();
        for (c, chain) in self.nodes.iter().enumerate() {
            let x = |i: usize| geo.sheet.nodes[chain[i]].reference;
            let arc: Vec<f64> = (0..chain.len()).map(|i| (x(i) - x(0)).dot(&self.direction[c])).collect();
            let length = arc[arc.len() - 1];
            for (i, &p) in chain.iter().enumerate() {
                let (other, sign) = if i + 1 < chain.len() { (chain[i + 1], 1.0) } else { (chain[i - 1], -1.0) };
                let ray = by_ends[&(p, other)];
                let err = |reason: String| GeneralMeshError::Crease { segment: c, node: p, reason };
                if ray.sides.len() != 2 {
                    return Err(err(format!("{} sectors beside the crease, expected 2", ray.sides.len())));
                }
                let oriented = ray.sides.iter().map(|s| {
                    let axis = [sign * s.axis[0], sign * s.axis[1]];
                    let y = s.transverse.times(cross2(axis, s.transverse_dir).signum());
                    (s.facet, y, cross2(axis, s.interior) > 0.0)
                });
                let [first, second]: [_; 2] = oriented.collect::<Vec<_>>().try_into().expect("two sides");
                if first.2 == second.2 {
                    return Err(err("both facets lie on the same side of the crease".into()));
                }
                let (side_a, side_b) = if first.2 { (second, first) } else { (first, second) };
                let prev = if i == 0 { arc[0] } else { arc[i - 1] };
                let next = if i + 1 == chain.len() { arc[i] } else { arc[i + 1] };
                out.push(CreaseNode {
                    segment: c,
                    node: p,
                    tangent: ray.tangent.times(sign),
                    transverse_a: side_a.1,
                    transverse_b: side_b.1,
                    facet_a: side_a.0,
                    facet_b: side_b.0,
                    segment_length: length,
                    nodes_on_segment: chain.len(),
                    tributary_length: 0.5 * (next - prev),
                });
            }
        }
        Ok(out)
    }
}
