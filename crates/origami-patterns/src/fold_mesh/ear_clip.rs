//! Ear clipping of a simple counter-clockwise polygon into triangles: of the ears available at each
//! step the one whose smallest angle is largest is cut off, so that the triangles (and the quads
//! they split into) stay as far from slivers as the outline allows.

use super::error::FaceProblem;
use super::geometry::{in_triangle, orient, P2};

/// Triangles (corner indices, counter-clockwise) and the diagonals they add (corner index pairs).
pub(super) struct Triangulation {
    pub triangles: Vec<[usize; 3]>,
    pub diagonals: Vec<[usize; 2]>,
}

/// Triangulate the simple counter-clockwise polygon `points`; `eps` is the length below which a
/// point counts as on a side (the polygon's degeneracy tolerance).
pub(super) fn ear_clip(points: &[P2], eps: f64) -> Result<Triangulation, FaceProblem> {
    let mut left: Vec<usize> = (0..points.len()).collect();
    let mut out = Triangulation { triangles: Vec::new(), diagonals: Vec::new() };
    while left.len() > 3 {
        let best = (0..left.len())
            .filter_map(|i| ear_quality(points, &left, i, eps).map(|q| (i, q)))
            .max_by(|a, b| a.1.total_cmp(&b.1));
        let Some((i, _)) = best else {
            return Err(FaceProblem::NoEar { remaining: left.len() });
        };
        let n = left.len();
        let (prev, tip, next) = (left[(i + n - 1) % n], left[i], left[(i + 1) % n]);
        out.triangles.push([prev, tip, next]);
        out.diagonals.push([prev, next]);
        left.remove(i);
    }
    if let [a, b, c] = left[..] {
        out.triangles.push([a, b, c]);
    }
    Ok(out)
}

/// The smallest angle (radians) of the triangle cut off at `left[i]`, or `None` when it is not an
/// ear (not convex there, or another corner lies in or on the triangle).
fn ear_quality(points: &[P2], left: &[usize], i: usize, eps: f64) -> Option<f64> {
    let n = left.len();
    let (a, b, c) = (points[left[(i + n - 1) % n]], points[left[i]], points[left[(i + 1) % n]]);
    let twice_area = orient(a, b, c);
    let longest = [(a, b), (b, c), (c, a)].iter().map(|(p, q)| (q[0] - p[0]).hypot(q[1] - p[1])).fold(0.0, f64::max);
    if twice_area <= eps * longest {
        return None;
    }
    let corners = [(i + n - 1) % n, i, (i + 1) % n];
    for j in (0..n).filter(|j| !corners.contains(j)) {
        let p = points[left[j]];
        if p != a && p != b && p != c && in_triangle(p, a, b, c, eps) {
            return None;
        }
    }
    Some(min_angle(a, b, c))
}

fn min_angle(a: P2, b: P2, c: P2) -> f64 {
    let angle = |p: P2, q: P2, r: P2| {
        let (u, v) = ([q[0] - p[0], q[1] - p[1]], [r[0] - p[0], r[1] - p[1]]);
        (u[0] * v[1] - u[1] * v[0]).abs().atan2(u[0] * v[0] + u[1] * v[1])
    };
    angle(a, b, c).min(angle(b, c, a)).min(angle(c, a, b))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn l_shape_gives_four_triangles_and_three_diagonals() {
        let l = [[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [1.0, 1.0], [1.0, 2.0], [0.0, 2.0]];
        let t = ear_clip(&l, 1e-12).unwrap();
        assert_eq!(t.triangles.len(), 4);
        assert_eq!(t.diagonals.len(), 3);
        let area: f64 = t.triangles.iter().map(|&[a, b, c]| 0.5 * orient(l[a], l[b], l[c])).sum();
        assert!((area - 3.0).abs() < 1e-12);
        assert!(t.triangles.iter().all(|&[a, b, c]| orient(l[a], l[b], l[c]) > 0.0));
    }
}
