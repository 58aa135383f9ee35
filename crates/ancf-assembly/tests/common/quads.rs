//! Distorted quad meshes for the general-facet tests: trapezoids, kites, split triangles and a
//! degree-6 vertex, built with [`ancf_assembly::QuadSheet`].
#![allow(dead_code)]
use ancf_assembly::{QuadSheet, SharingOptions, SheetMesh};
use ancf_element::Vec3;
use nalgebra::Matrix3;
use std::collections::HashMap;

/// Nodes merged by flat position; every facet placed by one rigid map `x = R [p, 0] + c`.
pub struct Quads {
    pub sheet: QuadSheet,
    index: HashMap<(i64, i64), usize>,
    pub rotation: Matrix3<f64>,
    pub translation: Vec3,
}

impl Quads {
    pub fn new(rotation: Matrix3<f64>, translation: Vec3) -> Self {
        Quads { sheet: QuadSheet::new(), index: HashMap::new(), rotation, translation }
    }
    pub fn flat() -> Self {
        Self::new(Matrix3::identity(), Vec3::zeros())
    }
    pub fn node(&mut self, p: [f64; 2]) -> usize {
        let key = ((p[0] * 1e8).round() as i64, (p[1] * 1e8).round() as i64);
        if let Some(&n) = self.index.get(&key) {
            return n;
        }
        let x = self.rotation * Vec3::new(p[0], p[1], 0.0) + self.translation;
        let n = self.sheet.add_node(p, x);
        self.index.insert(key, n);
        n
    }
    /// The quad `c` (counter-clockwise) split `n × m` by its bilinear map, in `facet`.
    pub fn quad(&mut self, c: [[f64; 2]; 4], facet: usize, n: usize, m: usize) {
        let at = |u: f64, v: f64| {
            let w = [(1.0 - u) * (1.0 - v), u * (1.0 - v), u * v, (1.0 - u) * v];
            [0, 1].map(|k| w[0] * c[0][k] + w[1] * c[1][k] + w[2] * c[2][k] + w[3] * c[3][k])
        };
        for j in 0..m {
            for i in 0..n {
                let (u0, u1, v0, v1) =
                    (i as f64 / n as f64, (i + 1) as f64 / n as f64, j as f64 / m as f64, (j + 1) as f64 / m as f64);
                let corners = [at(u0, v0), at(u1, v0), at(u1, v1), at(u0, v1)].map(|p| self.node(p));
                self.sheet.add_element(corners, facet);
            }
        }
    }
    /// Triangle `t` (counter-clockwise) split into 3 quads at its centroid and edge midpoints,
    /// each split `n × n`.
    pub fn triangle(&mut self, t: [[f64; 2]; 3], facet: usize, n: usize) {
        let mid = |a: [f64; 2], b: [f64; 2]| [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])];
        let g = [(t[0][0] + t[1][0] + t[2][0]) / 3.0, (t[0][1] + t[1][1] + t[2][1]) / 3.0];
        for k in 0..3 {
            let (a, b, prev) = (t[k], t[(k + 1) % 3], t[(k + 2) % 3]);
            self.quad([a, mid(a, b), g, mid(prev, a)], facet, n, n);
        }
    }
    pub fn build(&self) -> SheetMesh {
        self.sheet.build(&SharingOptions::default()).unwrap()
    }
}

/// One trapezoidal facet split 3 × 2 (every element a different trapezoid).
pub fn trapezoids(q: &mut Quads) {
    q.quad([[0.0, 0.0], [30.0, 0.0], [22.0, 14.0], [6.0, 14.0]], 0, 3, 2);
}

/// Four kites around a centre node, one facet.
pub fn kites(q: &mut Quads) {
    let (r, d) = (8.0, 10.0);
    let axis = [[r, 0.0], [0.0, r], [-r, 0.0], [0.0, -r]];
    let diag = [[d, d * 0.9], [-d * 1.1, d], [-d, -d], [d * 0.8, -d]];
    for k in 0..4 {
        q.quad([[0.0, 0.0], axis[k], diag[k], axis[(k + 1) % 4]], 0, 1, 1);
    }
}

/// A square split along its diagonal into two triangular facets (a crease), each triangle split
/// into 3 quads `n × n`.
pub fn creased_triangles(q: &mut Quads, n: usize) {
    let (a, b, c, d) = ([0.0, 0.0], [20.0, 0.0], [20.0, 20.0], [0.0, 20.0]);
    q.triangle([a, b, c], 0, n);
    q.triangle([a, c, d], 1, n);
}

/// Ray angles of the degree-6 vertex (unequal sectors 50°, 60°, 60°, 60°, 70°, 60°).
pub const RAYS_DEG: [f64; 6] = [0.0, 50.0, 110.0, 170.0, 230.0, 300.0];

/// Six facets around a vertex at the origin, one per sector, each a convex quad split `n × n`.
pub fn degree_six(q: &mut Quads, n: usize) {
    let r = 12.0;
    let ray = |k: usize| {
        let a = RAYS_DEG[k % 6].to_radians();
        [r * a.cos(), r * a.sin()]
    };
    for k in 0..6 {
        let (p, s) = (ray(k), ray(k + 1));
        let o = [0.8 * (p[0] + s[0]), 0.8 * (p[1] + s[1])];
        q.quad([[0.0, 0.0], p, o, s], k, n, n);
    }
}

/// A T-junction: a crease along y = 0 between the lower facet and two upper facets, which meet at
/// a crease x = 10 ending on it — the lower facet's sector at (10, 0) is straight (180°), so the
/// two collinear rays share one tangent. Skewed, each facet split `n × n`.
pub fn t_junction(q: &mut Quads, n: usize) {
    q.quad([[0.0, -8.0], [20.0, -9.0], [20.0, 0.0], [0.0, 0.0]], 0, 2 * n, n);
    q.quad([[0.0, 0.0], [10.0, 0.0], [12.0, 9.0], [-1.0, 8.0]], 1, n, n);
    q.quad([[10.0, 0.0], [20.0, 0.0], [21.0, 10.0], [12.0, 9.0]], 2, n, n);
}

/// An L-shaped facet (three quads): its inner boundary corner is a 270° sector.
pub fn l_shape(q: &mut Quads, n: usize) {
    q.quad([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]], 0, n, n);
    q.quad([[10.0, 0.0], [22.0, 0.0], [20.0, 10.0], [10.0, 10.0]], 0, n, n);
    q.quad([[0.0, 10.0], [10.0, 10.0], [10.0, 20.0], [1.0, 21.0]], 0, n, n);
}
