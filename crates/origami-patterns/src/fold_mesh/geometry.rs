//! A face's local flat frame and the checks made in it: zero-length sides, planarity, a simple
//! (non-self-intersecting) boundary, area; plus the small vector helpers of the mesher.

use super::error::FaceProblem;
use super::{DEGENERATE_TOLERANCE, PLANARITY_TOLERANCE};
use fold_format::{best_fit_plane, diagonal, Plane};

/// A 3D point.
pub(super) type P3 = [f64; 3];
/// A point in a face's plane.
pub(super) type P2 = [f64; 2];

pub(super) fn sub(a: P3, b: P3) -> P3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

pub(super) fn dot(a: P3, b: P3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub(super) fn cross(a: P3, b: P3) -> P3 {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

pub(super) fn distance(a: P3, b: P3) -> f64 {
    let d = sub(a, b);
    dot(d, d).sqrt()
}

/// `(1 − t) a + t b`.
pub(super) fn lerp(a: P3, b: P3, t: f64) -> P3 {
    [(1.0 - t) * a[0] + t * b[0], (1.0 - t) * a[1] + t * b[1], (1.0 - t) * a[2] + t * b[2]]
}

/// `(1 − t) a + t b` in the plane.
pub(super) fn lerp2(a: P2, b: P2, t: f64) -> P2 {
    [(1.0 - t) * a[0] + t * b[0], (1.0 - t) * a[1] + t * b[1]]
}

fn sub2(a: P2, b: P2) -> P2 {
    [a[0] - b[0], a[1] - b[1]]
}

fn dot2(a: P2, b: P2) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

pub(super) fn cross2(a: P2, b: P2) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

/// Twice the signed area of triangle `abc` (positive counter-clockwise).
pub(super) fn orient(a: P2, b: P2, c: P2) -> f64 {
    cross2(sub2(b, a), sub2(c, a))
}

/// Newell's area vector of a polygon: twice its area times its unit normal (exact for planar ones,
/// additive over a tiling).
pub(super) fn newell(points: &[P3]) -> P3 {
    let mut n = [0.0; 3];
    for i in 0..points.len() {
        let c = cross(points[i], points[(i + 1) % points.len()]);
        n = [n[0] + c[0], n[1] + c[1], n[2] + c[2]];
    }
    n
}

/// Interior angles (degrees, in (0, 360)) of a counter-clockwise polygon.
pub(super) fn interior_angles(points: &[P2]) -> Vec<f64> {
    let n = points.len();
    (0..n)
        .map(|k| {
            let p = points[k];
            let (prev, next) = (sub2(points[(k + n - 1) % n], p), sub2(points[(k + 1) % n], p));
            let a = cross2(next, prev).atan2(dot2(next, prev)).to_degrees();
            if a < 0.0 {
                a + 360.0
            } else {
                a
            }
        })
        .collect()
}

/// A face in its own plane: unit normal along its counter-clockwise order, corner coordinates in
/// the plane (from the best-fit plane's centroid), bounding-box diagonal and area.
pub(super) struct FaceFrame {
    pub normal: P3,
    pub points: Vec<P2>,
    pub area: f64,
}

/// The frame of the polygon with corners `points` (vertex ids `ids`, for messages), after checking
/// it is not degenerate, planar within 1e-4 × its diagonal and simple.
pub(super) fn face_frame(ids: &[usize], points: &[P3]) -> Result<FaceFrame, FaceProblem> {
    let diag = diagonal(points);
    if !diag.is_finite() {
        return Err(FaceProblem::Overflow);
    }
    let n = points.len();
    for side in 0..n {
        let length = distance(points[side], points[(side + 1) % n]);
        let limit = DEGENERATE_TOLERANCE * diag;
        if length <= limit {
            return Err(FaceProblem::ZeroLengthSide { side, from: ids[side], to: ids[(side + 1) % n], length, limit });
        }
    }
    let plane = best_fit_plane(points).ok_or(FaceProblem::Collinear)?;
    check_planar(ids, points, &plane, diag)?;
    let area_vector = newell(points);
    let normal = if dot(plane.normal, area_vector) < 0.0 { plane.normal.map(|x| -x) } else { plane.normal };
    let (u, v) = Plane { normal, ..plane }.axes();
    let flat: Vec<P2> = points.iter().map(|&p| [dot(sub(p, plane.point), u), dot(sub(p, plane.point), v)]).collect();
    check_simple(&flat, DEGENERATE_TOLERANCE * diag)?;
    let area = 0.5 * (0..n).map(|i| cross2(flat[i], flat[(i + 1) % n])).sum::<f64>();
    let limit = DEGENERATE_TOLERANCE * diag * diag;
    if area <= limit {
        return Err(FaceProblem::ZeroArea { area, limit });
    }
    Ok(FaceFrame { normal, points: flat, area })
}

fn check_planar(ids: &[usize], points: &[P3], plane: &Plane, diag: f64) -> Result<(), FaceProblem> {
    let limit = PLANARITY_TOLERANCE * diag;
    if plane.max_distance <= limit {
        return Ok(());
    }
    let far =
        (0..points.len()).max_by(|&a, &b| plane.distance(points[a]).abs().total_cmp(&plane.distance(points[b]).abs()));
    let k = far.unwrap_or(0);
    Err(FaceProblem::NonPlanar { vertex: ids[k], distance: plane.distance(points[k]).abs(), limit })
}

/// Distance from `p` to segment `ab`.
fn point_segment_distance(p: P2, a: P2, b: P2) -> f64 {
    let d = sub2(b, a);
    let l2 = dot2(d, d);
    let t = if l2 > 0.0 { (dot2(sub2(p, a), d) / l2).clamp(0.0, 1.0) } else { 0.0 };
    let q = lerp2(a, b, t);
    dot2(sub2(p, q), sub2(p, q)).sqrt()
}

/// Whether segments `ab` and `cd` come within `eps` of each other.
fn segments_meet(a: P2, b: P2, c: P2, d: P2, eps: f64) -> bool {
    let (o1, o2, o3, o4) = (orient(a, b, c), orient(a, b, d), orient(c, d, a), orient(c, d, b));
    if o1 * o2 < 0.0 && o3 * o4 < 0.0 {
        return true;
    }
    let near = point_segment_distance(a, c, d)
        .min(point_segment_distance(b, c, d))
        .min(point_segment_distance(c, a, b))
        .min(point_segment_distance(d, a, b));
    near <= eps
}

/// Every pair of sides: non-adjacent ones must stay `eps` apart, adjacent ones must not fold back
/// onto each other (the far end of one on the other).
fn check_simple(p: &[P2], eps: f64) -> Result<(), FaceProblem> {
    let n = p.len();
    let side = |i: usize| (p[i], p[(i + 1) % n]);
    for i in 0..n {
        for j in i + 1..n {
            let ((a, b), (c, d)) = (side(i), side(j));
            let meet = if j == i + 1 {
                point_segment_distance(d, a, b) <= eps || point_segment_distance(a, c, d) <= eps
            } else if i == 0 && j == n - 1 {
                point_segment_distance(b, c, d) <= eps || point_segment_distance(c, a, b) <= eps
            } else {
                segments_meet(a, b, c, d, eps)
            };
            if meet {
                return Err(FaceProblem::SelfIntersecting { side_a: i, side_b: j });
            }
        }
    }
    Ok(())
}

/// Whether `p` lies inside or on triangle `abc` (counter-clockwise), within `eps` of its sides.
pub(super) fn in_triangle(p: P2, a: P2, b: P2, c: P2, eps: f64) -> bool {
    let inside = orient(a, b, p) >= 0.0 && orient(b, c, p) >= 0.0 && orient(c, a, p) >= 0.0;
    inside
        || point_segment_distance(p, a, b) <= eps
        || point_segment_distance(p, b, c) <= eps
        || point_segment_distance(p, c, a) <= eps
}
