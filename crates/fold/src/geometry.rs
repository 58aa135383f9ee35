//! Planes through vertex sets, for the scene's `flat` and `folded` references: the best-fit plane
//! of the sheet (is the pattern flat? in which plane — Origami Simulator exports lie in x–z) or of
//! one face (is it planar?), the distance of the farthest vertex, and the sheet's bounding-box
//! diagonal to compare it with. Inputs are scaled before any product, so huge finite coordinates
//! give finite answers or `None`, never a panic or a hang.

use crate::Frame;
use nalgebra::{Matrix3, Vector3};

/// A plane fitted through points.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane {
    /// A point on the plane (the points' centroid).
    pub point: [f64; 3],
    /// Unit normal. Exactly a coordinate axis when that coordinate is the same for every point.
    pub normal: [f64; 3],
    /// Largest distance of a point from the plane.
    pub max_distance: f64,
}

impl Plane {
    /// Signed distance of `p` from the plane (positive on the normal's side).
    pub fn distance(&self, p: [f64; 3]) -> f64 {
        dot(sub(p, self.point), self.normal)
    }

    /// The point of the plane closest to `p`.
    pub fn project(&self, p: [f64; 3]) -> [f64; 3] {
        let d = self.distance(p);
        [p[0] - d * self.normal[0], p[1] - d * self.normal[1], p[2] - d * self.normal[2]]
    }

    /// Unit in-plane axes `(u, v)` with `u × v = normal`: `u` is the coordinate axis most
    /// perpendicular to the normal, made perpendicular. For normal +z they are x and y.
    pub fn axes(&self) -> ([f64; 3], [f64; 3]) {
        let n = self.normal;
        let k = (0..3).min_by(|&a, &b| n[a].abs().total_cmp(&n[b].abs())).unwrap_or(0);
        let mut u = [0.0; 3];
        u[k] = 1.0;
        let along = n[k];
        let u = [u[0] - along * n[0], u[1] - along * n[1], u[2] - along * n[2]];
        let len = dot(u, u).sqrt();
        let u = [u[0] / len, u[1] / len, u[2] / len];
        (u, cross(n, u))
    }

    /// Coordinates of `p` along [`Plane::axes`], measured from the origin: for the plane z = c
    /// with normal +z they are exactly `(x, y)`.
    pub fn in_plane(&self, p: [f64; 3]) -> [f64; 2] {
        let (u, v) = self.axes();
        [dot(p, u), dot(p, v)]
    }
}

/// Bounding-box diagonal of `points` (0 for none).
pub fn diagonal(points: &[[f64; 3]]) -> f64 {
    let s = scale(points);
    if s == 0.0 {
        return 0.0;
    }
    let mut sum = 0.0;
    for k in 0..3 {
        let (lo, hi) =
            points.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| (lo.min(p[k] / s), hi.max(p[k] / s)));
        sum += (hi - lo).powi(2);
    }
    s * sum.sqrt()
}

/// The least-squares plane through `points`; `None` with fewer than 3 points or when they do not
/// span a plane (all on one line or one point). The normal's sign: its largest component positive.
pub fn best_fit_plane(points: &[[f64; 3]]) -> Option<Plane> {
    let s = scale(points);
    if points.len() < 3 || s == 0.0 || !s.is_finite() {
        return None;
    }
    let n = points.len() as f64;
    let q: Vec<[f64; 3]> = points.iter().map(|p| [p[0] / s, p[1] / s, p[2] / s]).collect();
    let mut mean = [0.0; 3];
    for p in &q {
        for k in 0..3 {
            mean[k] += p[k] / n;
        }
    }
    let mut cov = Matrix3::zeros();
    for p in &q {
        let d = Vector3::new(p[0] - mean[0], p[1] - mean[1], p[2] - mean[2]);
        cov += d * d.transpose();
    }
    let largest = cov.diagonal().max();
    let constant_axis = (0..3).find(|&k| q.iter().all(|p| p[k] == q[0][k]));
    let normal = match constant_axis {
        Some(k) => {
            let mut e = [0.0; 3];
            e[k] = 1.0;
            mean[k] = q[0][k];
            e
        }
        None => {
            let eigen = cov.try_symmetric_eigen(f64::EPSILON, 1000)?;
            let mut order = [0, 1, 2];
            order.sort_by(|&a, &b| eigen.eigenvalues[a].total_cmp(&eigen.eigenvalues[b]));
            let max = eigen.eigenvalues[order[2]];
            if max.is_nan() || max <= 0.0 || eigen.eigenvalues[order[1]] <= 1e-14 * max {
                return None;
            }
            let c = eigen.eigenvectors.column(order[0]);
            let len = c.norm();
            let v = [c[0] / len, c[1] / len, c[2] / len];
            let k = (0..3).max_by(|&a, &b| v[a].abs().total_cmp(&v[b].abs())).unwrap_or(2);
            if v[k] < 0.0 {
                [-v[0], -v[1], -v[2]]
            } else {
                v
            }
        }
    };
    if constant_axis.is_some() && (largest.is_nan() || largest <= 0.0 || spans_a_line(&q, mean, normal)) {
        return None;
    }
    let max_distance = q.iter().map(|p| dot(sub(*p, mean), normal).abs()).fold(0.0, f64::max) * s;
    Some(Plane { point: [mean[0] * s, mean[1] * s, mean[2] * s], normal, max_distance })
}

/// Whether points on the plane through `mean` with `normal` all lie on one line.
fn spans_a_line(q: &[[f64; 3]], mean: [f64; 3], normal: [f64; 3]) -> bool {
    let far = q.iter().copied().max_by(|a, b| norm2(sub(*a, mean)).total_cmp(&norm2(sub(*b, mean))));
    let Some(far) = far else { return true };
    let dir = sub(far, mean);
    let len2 = norm2(dir);
    if len2 == 0.0 {
        return true;
    }
    let side = cross(normal, dir);
    let widest = q.iter().map(|p| dot(sub(*p, mean), side).abs()).fold(0.0, f64::max);
    widest <= 1e-7 * len2
}

impl Frame {
    /// Bounding-box diagonal of the sheet, in file units.
    pub fn diagonal(&self) -> f64 {
        diagonal(self.vertices())
    }

    /// Best-fit plane of all vertices, its normal turned to the side the faces' counter-clockwise
    /// order points to (when the faces' summed area vector is not perpendicular to it).
    pub fn sheet_plane(&self) -> Option<Plane> {
        let plane = best_fit_plane(self.vertices())?;
        let area = (0..self.faces().len()).fold([0.0; 3], |acc, f| add(acc, newell(&self.face_points(f))));
        Some(oriented(plane, area))
    }

    /// Best-fit plane of face `f`'s vertices, its normal along the face's counter-clockwise order.
    pub fn face_plane(&self, f: usize) -> Option<Plane> {
        let points = self.face_points(f);
        Some(oriented(best_fit_plane(&points)?, newell(&points)))
    }
}

fn oriented(mut plane: Plane, area: [f64; 3]) -> Plane {
    if dot(plane.normal, area) < 0.0 {
        // No negative zeros: a flipped axis normal stays exactly an axis.
        plane.normal = plane.normal.map(|x| if x == 0.0 { 0.0 } else { -x });
    }
    plane
}

/// Newell's area vector of a polygon (scaled so no product overflows; only its direction is used).
fn newell(points: &[[f64; 3]]) -> [f64; 3] {
    let s = scale(points);
    if s == 0.0 || !s.is_finite() {
        return [0.0; 3];
    }
    let mut n = [0.0; 3];
    for i in 0..points.len() {
        let (p, q) = (points[i], points[(i + 1) % points.len()]);
        let (p, q) = ([p[0] / s, p[1] / s, p[2] / s], [q[0] / s, q[1] / s, q[2] / s]);
        n = add(n, cross(p, q));
    }
    n
}

fn scale(points: &[[f64; 3]]) -> f64 {
    points.iter().flat_map(|p| p.iter()).fold(0.0, |m: f64, x| m.max(x.abs()))
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

fn norm2(a: [f64; 3]) -> f64 {
    dot(a, a)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn axis_plane_is_exact() {
        let pts = [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [2.0, 1.0, 0.0], [0.0, 1.0, 0.0]];
        let p = best_fit_plane(&pts).unwrap();
        assert_eq!(p.normal, [0.0, 0.0, 1.0]);
        assert_eq!(p.max_distance, 0.0);
        assert_eq!(p.point, [1.0, 0.5, 0.0]);
        assert_eq!(p.in_plane([0.3, 0.7, 0.0]), [0.3, 0.7]);
        let xz = [[0.0, 5.0, 0.0], [1.0, 5.0, 0.0], [0.0, 5.0, 1.0]];
        let p = best_fit_plane(&xz).unwrap();
        assert_eq!(p.normal, [0.0, 1.0, 0.0]);
        assert_eq!(p.point[1], 5.0);
    }

    #[test]
    fn tilted_noisy_plane() {
        // z = 0.5 x + 0.25 y with ±1e-6 noise.
        let pts: Vec<[f64; 3]> = (0..25)
            .map(|i| {
                let (x, y) = ((i % 5) as f64, (i / 5) as f64);
                let noise = if i % 2 == 0 { 1e-6 } else { -1e-6 };
                [x, y, 0.5 * x + 0.25 * y + noise]
            })
            .collect();
        let p = best_fit_plane(&pts).unwrap();
        let len = (1.0f64 + 0.25 + 0.0625).sqrt();
        assert_relative_eq!(p.normal[2], 1.0 / len, epsilon = 1e-6);
        assert_relative_eq!(p.normal[0], -0.5 / len, epsilon = 1e-6);
        assert!(p.max_distance < 2e-6 && p.max_distance > 1e-7, "{}", p.max_distance);
        let q = p.project([1.0, 1.0, 5.0]);
        assert_relative_eq!(p.distance(q), 0.0, epsilon = 1e-12);
        let (u, v) = p.axes();
        assert_relative_eq!(dot(u, v), 0.0, epsilon = 1e-15);
        let c = cross(u, v);
        for k in 0..3 {
            assert_relative_eq!(c[k], p.normal[k], epsilon = 1e-15);
        }
    }

    #[test]
    fn degenerate_and_huge_inputs() {
        assert!(best_fit_plane(&[[0.0; 3], [1.0, 0.0, 0.0]]).is_none());
        assert!(best_fit_plane(&[[0.0; 3]; 4]).is_none());
        assert!(best_fit_plane(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]]).is_none(), "collinear, axis");
        assert!(best_fit_plane(&[[0.0, 0.0, 0.0], [1.0, 1.0, 1.0], [2.0, 2.0, 2.0]]).is_none(), "collinear");
        let huge = [[-1e308, -1e308, 3.0], [1e308, -1e308, -3.0], [1e308, 1e308, 1.0], [-1e308, 1e308, 0.0]];
        let p = best_fit_plane(&huge).unwrap();
        assert!(p.normal.iter().all(|x| x.is_finite()) && p.max_distance.is_finite());
        assert!(diagonal(&huge).is_infinite() || diagonal(&huge) > 1e308);
        assert_eq!(diagonal(&[]), 0.0);
        assert_relative_eq!(diagonal(&[[0.0; 3], [3.0, 4.0, 12.0]]), 13.0);
    }
}
