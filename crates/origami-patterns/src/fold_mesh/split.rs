//! Face splitting: each FOLD face becomes one or more *polygons* to grid — the face itself when it
//! is a convex quad (one quad), or polygons split at their centroid into one quad per corner (the
//! face itself when it is a triangle or a convex n-gon, else the triangles of its ear clipping).
//! Every quad of the split is checked against the corner-angle limit here.

use super::ear_clip::ear_clip;
use super::error::FaceProblem;
use super::geometry::{distance, face_frame, interior_angles, lerp, lerp2, orient, FaceFrame, P2, P3};
use super::{FaceSplit, DEGENERATE_TOLERANCE, MIN_CORNER_ANGLE_DEG};
use fold_format::Edge;

/// A line of the mesh that carries a division count: a FOLD edge, or a diagonal the ear clipping
/// of a face added (index into that face's [`FacePlan::diagonals`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum LineRef {
    Edge(usize),
    Diagonal(usize),
}

/// One side of a polygon: its line, and whether the line runs from this corner to the next.
#[derive(Clone, Copy, Debug)]
pub(super) struct Side {
    pub line: LineRef,
    pub forward: bool,
}

/// A counter-clockwise polygon to grid, by its sides. `centroid: None` — a convex quad gridded as one n×m patch;
/// `Some(c)` — split at `c` into one quad per corner `k` (corner, midpoint of side `k`, centroid,
/// midpoint of side `k − 1`), with `spoke_lengths[k]` from the centroid to the midpoint of side `k`.
#[derive(Clone, Debug)]
pub(super) struct Polygon {
    pub sides: Vec<Side>,
    pub centroid: Option<P3>,
    pub spoke_lengths: Vec<f64>,
}

/// How one face is split: its polygons, the diagonals its ear clipping added (FOLD vertex pairs),
/// its unit normal.
#[derive(Clone, Debug)]
pub(super) struct FacePlan {
    pub split: FaceSplit,
    pub normal: P3,
    pub polygons: Vec<Polygon>,
    pub diagonals: Vec<[usize; 2]>,
}

/// Split face `vertices` (FOLD vertex ids; `sides[k]` the FOLD edge from corner `k` to `k + 1`).
pub(super) fn plan_face(
    vertices: &[usize],
    sides: &[usize],
    edges: &[Edge],
    positions: &[P3],
) -> Result<FacePlan, FaceProblem> {
    let points: Vec<P3> = vertices.iter().map(|&v| positions[v]).collect();
    let frame = face_frame(vertices, &points)?;
    let angles = interior_angles(&frame.points);
    let convex = angles.iter().all(|&a| a <= 180.0 - MIN_CORNER_ANGLE_DEG);
    let n = vertices.len();
    let face_sides: Vec<Side> = (0..n)
        .map(|k| Side { line: LineRef::Edge(sides[k]), forward: edges[sides[k]].vertices[0] == vertices[k] })
        .collect();
    let local: Vec<usize> = (0..n).collect();
    let whole = Piece { frame: &frame, points: &points };
    let (split, polygons, diagonals) = if n == 4 && convex {
        check_angles(0, &angles)?;
        let quad = Polygon { sides: face_sides, centroid: None, spoke_lengths: vec![] };
        (FaceSplit::Quad, vec![quad], vec![])
    } else if n == 3 || convex {
        (FaceSplit::Centroid { sides: n }, vec![whole.centroid_polygon(&local, face_sides, 0)?], vec![])
    } else {
        let scale = frame.area.sqrt();
        let t = ear_clip(&frame.points, DEGENERATE_TOLERANCE * scale)?;
        let diagonals: Vec<[usize; 2]> = t.diagonals.iter().map(|&[a, b]| [vertices[a], vertices[b]]).collect();
        let mut polygons = Vec::with_capacity(t.triangles.len());
        for (i, tri) in t.triangles.iter().enumerate() {
            let tri_sides = tri.iter().enumerate().map(|(s, &a)| {
                let b = tri[(s + 1) % 3];
                if b == (a + 1) % n {
                    face_sides[a]
                } else {
                    let d = t.diagonals.iter().position(|&[p, q]| (p, q) == (a, b) || (p, q) == (b, a));
                    let d = d.unwrap_or(0);
                    Side { line: LineRef::Diagonal(d), forward: t.diagonals.get(d).is_some_and(|x| x[0] == a) }
                }
            });
            polygons.push(whole.centroid_polygon(tri, tri_sides.collect(), 3 * i)?);
        }
        (FaceSplit::EarClipped { triangles: t.triangles.len() }, polygons, diagonals)
    };
    Ok(FacePlan { split, normal: frame.normal, polygons, diagonals })
}

/// The corner angles of quad `quad` of a face's split must lie in [5°, 175°].
fn check_angles(quad: usize, angles: &[f64]) -> Result<(), FaceProblem> {
    match angles.iter().find(|&&a| !(MIN_CORNER_ANGLE_DEG..=180.0 - MIN_CORNER_ANGLE_DEG).contains(&a)) {
        Some(&angle) => Err(FaceProblem::CornerAngle { quad, angle }),
        None => Ok(()),
    }
}

/// A face being split: its frame and 3D corners.
struct Piece<'a> {
    frame: &'a FaceFrame,
    points: &'a [P3],
}

impl Piece<'_> {
    /// The polygon on face corners `local` (counter-clockwise) split at its area centroid; its
    /// quads are numbered from `first_quad` in error messages.
    fn centroid_polygon(&self, local: &[usize], sides: Vec<Side>, first_quad: usize) -> Result<Polygon, FaceProblem> {
        let flat: Vec<P2> = local.iter().map(|&i| self.frame.points[i]).collect();
        let pts: Vec<P3> = local.iter().map(|&i| self.points[i]).collect();
        let (c2, c3) = area_centroid(&flat, &pts);
        let n = local.len();
        let mid2 = |k: usize| lerp2(flat[k], flat[(k + 1) % n], 0.5);
        for k in 0..n {
            let quad = [flat[k], mid2(k), c2, mid2((k + n - 1) % n)];
            check_angles(first_quad + k, &interior_angles(&quad))?;
            if orient(quad[0], quad[1], quad[2]) <= 0.0 || orient(quad[2], quad[3], quad[0]) <= 0.0 {
                return Err(FaceProblem::CornerAngle { quad: first_quad + k, angle: 180.0 });
            }
        }
        let spoke_lengths = (0..n).map(|k| distance(c3, lerp(pts[k], pts[(k + 1) % n], 0.5))).collect();
        Ok(Polygon { sides, centroid: Some(c3), spoke_lengths })
    }
}

/// Area centroid of a polygon, in the plane and in 3D (fan weights from the plane).
fn area_centroid(flat: &[P2], pts: &[P3]) -> (P2, P3) {
    let (mut w, mut c2, mut c3) = (0.0, [0.0; 2], [0.0; 3]);
    for i in 1..flat.len() - 1 {
        let a = orient(flat[0], flat[i], flat[i + 1]);
        w += a;
        for k in 0..2 {
            c2[k] += a * (flat[0][k] + flat[i][k] + flat[i + 1][k]) / 3.0;
        }
        for k in 0..3 {
            c3[k] += a * (pts[0][k] + pts[i][k] + pts[i + 1][k]) / 3.0;
        }
    }
    (c2.map(|x| x / w), c3.map(|x| x / w))
}
