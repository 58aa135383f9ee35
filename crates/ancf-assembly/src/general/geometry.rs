//! Geometry of a general quad sheet: facet frames, element checks and straight sizes, the edge
//! map (which elements share an edge) and the elements around each node.

use super::{GeneralMeshError, QuadSheet, SharingOptions};
use ancf_element::Vec3;
use std::collections::HashMap;

/// Neighbour of local corner `n` along the element's ξ edge, and along its η edge.
pub(super) const XI_NEIGHBOUR: [usize; 4] = [1, 0, 3, 2];
/// See [`XI_NEIGHBOUR`].
pub(super) const ETA_NEIGHBOUR: [usize; 4] = [3, 2, 1, 0];
/// +1 where the corner is the low end of its ξ edge (ξ = 0), −1 at ξ = a; likewise for η.
pub(super) const XI_SIGN: [f64; 4] = [1.0, -1.0, -1.0, 1.0];
/// See [`XI_SIGN`].
pub(super) const ETA_SIGN: [f64; 4] = [1.0, 1.0, -1.0, -1.0];

/// Orthonormal in-plane frame of a facet: `X = (a₁·(x − o), a₂·(x − o))`, `a₁ × a₂ = normal`.
#[derive(Clone, Copy, Debug)]
pub(super) struct FacetFrame {
    pub origin: Vec3,
    pub a1: Vec3,
    pub a2: Vec3,
    pub normal: Vec3,
}

impl FacetFrame {
    /// In-plane components of a 3D direction.
    pub fn direction(&self, v: &Vec3) -> [f64; 2] {
        [self.a1.dot(v), self.a2.dot(v)]
    }
    /// Facet coordinates of a point.
    pub fn coords(&self, x: &Vec3) -> [f64; 2] {
        self.direction(&(x - self.origin))
    }
    /// 3D image of an in-plane direction.
    pub fn image(&self, d: [f64; 2]) -> Vec3 {
        d[0] * self.a1 + d[1] * self.a2
    }
}

pub(super) fn cross2(p: [f64; 2], q: [f64; 2]) -> f64 {
    p[0] * q[1] - p[1] * q[0]
}
pub(super) fn dot2(p: [f64; 2], q: [f64; 2]) -> f64 {
    p[0] * q[0] + p[1] * q[1]
}

/// Everything the sharing rules read.
pub(super) struct Geometry<'a> {
    pub sheet: &'a QuadSheet,
    pub options: SharingOptions,
    /// Largest extent of the sheet (length tolerance = `tolerance · scale`).
    pub scale: f64,
    pub frames: Vec<FacetFrame>,
    /// Straight sizes `[a, b]` of every element.
    pub sizes: Vec<[f64; 2]>,
    /// (element, local corner) of every element at a node.
    pub incident: Vec<Vec<(usize, usize)>>,
    /// Elements on each edge (key: sorted node pair).
    pub edges: HashMap<(usize, usize), Vec<usize>>,
}

/// An edge between two elements of one facet, of one element (free boundary), or between two
/// facets (crease).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum EdgeKind {
    Interior,
    Boundary,
    Crease,
}

/// Sorted key of an edge.
pub(super) fn edge_key(p: usize, q: usize) -> (usize, usize) {
    (p.min(q), p.max(q))
}

impl<'a> Geometry<'a> {
    pub fn new(sheet: &'a QuadSheet, options: &SharingOptions) -> Result<Self, GeneralMeshError> {
        if sheet.elements.is_empty() {
            return Err(GeneralMeshError::Empty);
        }
        if !(options.min_sector_angle > 0.0 && options.min_sector_angle < std::f64::consts::FRAC_PI_4) {
            return Err(GeneralMeshError::InvalidOptions("min_sector_angle must lie in (0, π/4)"));
        }
        if !(options.tolerance > 0.0 && options.tolerance < 1e-3) {
            return Err(GeneralMeshError::InvalidOptions("tolerance must lie in (0, 1e-3)"));
        }
        check_indices(sheet)?;
        let first = sheet.nodes[sheet.elements[0].corners[0]].reference;
        let scale = sheet.nodes.iter().map(|n| (n.reference - first).amax()).fold(0.0, f64::max).max(f64::MIN_POSITIVE);
        let frames = facet_frames(sheet, scale * options.tolerance)?;
        let mut geo = Geometry {
            sheet,
            options: *options,
            scale,
            frames,
            sizes: Vec::with_capacity(sheet.elements.len()),
            incident: vec![Vec::new(); sheet.nodes.len()],
            edges: HashMap::new(),
        };
        for (e, el) in sheet.elements.iter().enumerate() {
            geo.sizes.push(geo.check_element(e)?);
            for (n, &p) in el.corners.iter().enumerate() {
                geo.incident[p].push((e, n));
                geo.edges.entry(edge_key(p, el.corners[(n + 1) % 4])).or_default().push(e);
            }
        }
        for list in geo.edges.values_mut() {
            list.sort_unstable();
            list.dedup();
        }
        if let Some((k, list)) = geo.edges.iter().find(|(_, l)| l.len() > 2) {
            return Err(GeneralMeshError::NonManifoldEdge { nodes: [k.0, k.1], count: list.len() });
        }
        geo.check_hanging_nodes()?;
        Ok(geo)
    }

    /// What the edge `(p, q)` is (it must exist).
    pub fn edge_kind(&self, p: usize, q: usize) -> EdgeKind {
        let list = &self.edges[&edge_key(p, q)];
        let facet = |i: usize| self.sheet.elements[list[i]].facet;
        match list.len() {
            1 => EdgeKind::Boundary,
            _ if facet(0) == facet(1) => EdgeKind::Interior,
            _ => EdgeKind::Crease,
        }
    }

    /// Unit 3D direction from node `p` to node `q`.
    pub fn direction(&self, p: usize, q: usize) -> Vec3 {
        (self.sheet.nodes[q].reference - self.sheet.nodes[p].reference).normalize()
    }

    /// Facet coordinates of a node in the frame of `facet`.
    pub fn coords(&self, facet: usize, node: usize) -> [f64; 2] {
        self.frames[facet].coords(&self.sheet.nodes[node].reference)
    }

    /// Convex, counter-clockwise, non-degenerate; returns the straight sizes `[a, b]` (mean
    /// lengths of the ξ and η edges).
    fn check_element(&self, e: usize) -> Result<[f64; 2], GeneralMeshError> {
        let el = &self.sheet.elements[e];
        let x: [[f64; 2]; 4] = el.corners.map(|p| self.coords(el.facet, p));
        let tol = self.options.tolerance * self.scale;
        for n in 0..4 {
            let (prev, next) = (x[(n + 3) % 4], x[(n + 1) % 4]);
            let u = [next[0] - x[n][0], next[1] - x[n][1]];
            let w = [prev[0] - x[n][0], prev[1] - x[n][1]];
            let area = cross2(u, w);
            if area <= tol * (u[0].hypot(u[1]) + w[0].hypot(w[1])) {
                let reason = format!(
                    "corner {n} (node {}) has zero area, is clockwise or makes the quad non-convex \
                     (corner cross product {area:.3e})",
                    el.corners[n]
                );
                return Err(GeneralMeshError::DegenerateElement { element: e, reason });
            }
        }
        let len = |i: usize, j: usize| (x[i][0] - x[j][0]).hypot(x[i][1] - x[j][1]);
        Ok([0.5 * (len(0, 1) + len(3, 2)), 0.5 * (len(0, 3) + len(1, 2))])
    }

    /// A node strictly inside a boundary edge (same facet plane, within tolerance) means the
    /// elements on the two sides do not share their nodes.
    fn check_hanging_nodes(&self) -> Result<(), GeneralMeshError> {
        let tol = self.options.tolerance * self.scale;
        let cell = (self.scale / (self.sheet.nodes.len() as f64).sqrt().max(1.0)).max(tol);
        let key = |x: &Vec3| [(x.x / cell).floor() as i64, (x.y / cell).floor() as i64, (x.z / cell).floor() as i64];
        let mut grid: HashMap<[i64; 3], Vec<usize>> = HashMap::new();
        for (i, n) in self.sheet.nodes.iter().enumerate() {
            grid.entry(key(&n.reference)).or_default().push(i);
        }
        for (&(p, q), list) in &self.edges {
            if list.len() != 1 {
                continue;
            }
            let (xp, xq) = (self.sheet.nodes[p].reference, self.sheet.nodes[q].reference);
            let (lo, hi) = (key(&xp.inf(&xq)), key(&xp.sup(&xq)));
            if (0..3).map(|c| hi[c] - lo[c] + 1).product::<i64>() > 4096 {
                continue; // a very long edge on a fine grid: skip the search (checked elsewhere)
            }
            for i in lo[0]..=hi[0] {
                for j in lo[1]..=hi[1] {
                    for k in lo[2]..=hi[2] {
                        for &r in grid.get(&[i, j, k]).into_iter().flatten() {
                            if r == p || r == q {
                                continue;
                            }
                            let d = xq - xp;
                            let u = (self.sheet.nodes[r].reference - xp).dot(&d) / d.norm_squared();
                            let off = (self.sheet.nodes[r].reference - xp - u * d).norm();
                            if u > 1e-6 && u < 1.0 - 1e-6 && off <= tol {
                                return Err(GeneralMeshError::HangingNode { node: r, edge: [p, q] });
                            }
                        }
                    }
                }
            }
        }
        Ok(())
    }
}

fn check_indices(sheet: &QuadSheet) -> Result<(), GeneralMeshError> {
    if let Some(node) = sheet.nodes.iter().position(|n| !n.reference.iter().all(|v| v.is_finite())) {
        return Err(GeneralMeshError::NonFinite { node });
    }
    for (e, el) in sheet.elements.iter().enumerate() {
        for (c, &p) in el.corners.iter().enumerate() {
            if p >= sheet.nodes.len() || el.corners[..c].contains(&p) {
                return Err(GeneralMeshError::BadCorner { element: e, corner: c, node: p });
            }
        }
    }
    Ok(())
}

/// Frame of every facet: normal from its elements' corner cross products (Newell-like sum),
/// first axis along the first element's ξ edge; every node of the facet must lie in its plane.
fn facet_frames(sheet: &QuadSheet, tol: f64) -> Result<Vec<FacetFrame>, GeneralMeshError> {
    let count = sheet.elements.iter().map(|e| e.facet + 1).max().unwrap_or(0);
    let mut normal = vec![Vec3::zeros(); count];
    let mut first: Vec<Option<usize>> = vec![None; count];
    for (e, el) in sheet.elements.iter().enumerate() {
        let x = el.corners.map(|p| sheet.nodes[p].reference);
        normal[el.facet] += (x[2] - x[0]).cross(&(x[3] - x[1]));
        first[el.facet].get_or_insert(e);
    }
    let mut frames = Vec::with_capacity(count);
    for f in 0..count {
        let Some(e) = first[f] else {
            // An unused facet index: any frame (no element reads it).
            frames.push(FacetFrame { origin: Vec3::zeros(), a1: Vec3::x(), a2: Vec3::y(), normal: Vec3::z() });
            continue;
        };
        let c = sheet.elements[e].corners;
        let n = normal[f].try_normalize(0.0).ok_or_else(|| GeneralMeshError::DegenerateElement {
            element: e,
            reason: format!("facet {f} has zero area"),
        })?;
        let (o, edge) = (sheet.nodes[c[0]].reference, sheet.nodes[c[1]].reference - sheet.nodes[c[0]].reference);
        let a1 = (edge - edge.dot(&n) * n).try_normalize(0.0).ok_or_else(|| GeneralMeshError::DegenerateElement {
            element: e,
            reason: "first edge is normal to its facet".into(),
        })?;
        frames.push(FacetFrame { origin: o, a1, a2: n.cross(&a1), normal: n });
    }
    for el in &sheet.elements {
        let fr = &frames[el.facet];
        for &p in &el.corners {
            let distance = (sheet.nodes[p].reference - fr.origin).dot(&fr.normal).abs();
            if distance > tol {
                return Err(GeneralMeshError::NonPlanarFacet { facet: el.facet, node: p, distance });
            }
        }
    }
    Ok(frames)
}
