//! `reference = "fold-angles"`: the flat pattern folded rigidly by `edges_foldAngle` (degrees,
//! valley positive, mountain negative: seed Eq. 17 and FOLD).
//!
//! Face 0 keeps its flat position (each further piece of a sheet cut apart, its lowest face). The
//! other faces are placed breadth-first over the faces that share an edge (M, V, F, U, J, or a B
//! drawn between two faces; never C): face g, reached from face f across edge e, is f's placement
//! composed with the rotation by e's fold angle about e. Only M and V fold (a missing angle folds
//! 0); F, U, J and B stay at 0. Valley turns the far face towards the sheet's top side — the side
//! the faces' counter-clockwise order points to ([`Frame::sheet_plane`]).
//!
//! A loop of faces that does not close is an error ([`FoldMeshError::FoldAnglesOpen`]): every
//! vertex must be placed within [`CLOSURE_TOLERANCE`] × the sheet diagonal by every face that has
//! it, and every edge the spanning tree did not cross must join its two faces at its own angle.

use super::error::FoldMeshError;
use super::flat_reference;
use fold_format::{Assignment, Frame};
use nalgebra::{Matrix3, Rotation3, Unit, Vector3};
use std::collections::VecDeque;

/// How far (relative to the sheet diagonal) two placements of a vertex may lie apart.
pub const CLOSURE_TOLERANCE: f64 = 1e-6;

/// A face's rigid placement: folded = `rotation · flat + translation`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Placement {
    /// Rotation (orthonormal, det +1).
    pub rotation: Matrix3<f64>,
    /// Translation (file units).
    pub translation: Vector3<f64>,
}

impl Placement {
    /// The flat position itself.
    pub fn identity() -> Self {
        Placement { rotation: Matrix3::identity(), translation: Vector3::zeros() }
    }
    /// Folded image of a flat point.
    pub fn apply(&self, p: [f64; 3]) -> [f64; 3] {
        (self.rotation * Vector3::from(p) + self.translation).into()
    }
    /// Flat point of a folded one (the inverse map).
    pub fn flat_of(&self, x: [f64; 3]) -> [f64; 3] {
        (self.rotation.transpose() * (Vector3::from(x) - self.translation)).into()
    }
    /// `self ∘ other`.
    fn then_local(&self, other: &Placement) -> Placement {
        Placement {
            rotation: self.rotation * other.rotation,
            translation: self.rotation * other.translation + self.translation,
        }
    }
    /// The same map with lengths in units `factor` times smaller (e.g. file units → metres).
    pub fn scaled(&self, factor: f64) -> Placement {
        Placement { rotation: self.rotation, translation: self.translation * factor }
    }
}

/// The rigidly folded frame.
#[derive(Clone, Debug, PartialEq)]
pub struct RigidFolding {
    /// Fold angle of every edge (radians, valley positive) it was folded by.
    pub fold_angles: Vec<f64>,
    /// Folded position of every vertex (the mean of its faces' placements; a vertex of no face
    /// keeps its flat position).
    pub positions: Vec<[f64; 3]>,
    /// Placement of every face.
    pub placements: Vec<Placement>,
    /// Flat position of every vertex (the sheet projected onto its best-fit plane).
    pub flat: Vec<[f64; 3]>,
}

/// Fold `frame` rigidly by its `edges_foldAngle` (see the module docs). `file` names the file in
/// messages.
pub fn fold_angle_reference(frame: &Frame, file: &str) -> Result<RigidFolding, FoldMeshError> {
    let angles: Vec<f64> = (0..frame.edges().len()).map(|e| edge_fold_angle(frame, e)).collect();
    fold_by_angles(frame, file, angles)
}

/// Fold `frame` rigidly by `angles` (one per edge, radians, valley positive; see the module docs
/// for what closes): the common part of [`fold_angle_reference`] and
/// [`super::rigid_fold_reference`].
pub fn fold_by_angles(frame: &Frame, file: &str, angles: Vec<f64>) -> Result<RigidFolding, FoldMeshError> {
    let flat = flat_reference(frame, file)?;
    let top = sheet_top(frame, file)?;
    let (placements, untried) = spanning_tree(frame, &flat, &top, &angles);
    let limit = CLOSURE_TOLERANCE * frame.diagonal();
    let open =
        |vertex, faces, edge, gap| FoldMeshError::FoldAnglesOpen { file: file.into(), vertex, faces, edge, gap, limit };
    let positions = vertex_positions(frame, &flat, &placements, limit).map_err(|(v, f, gap)| open(v, f, None, gap))?;
    for (e, f, g) in untried {
        let across = placements[f].then_local(&hinge(frame, &flat, &top, e, g, angles[e]));
        for &v in &frame.faces()[g] {
            let gap = distance(across.apply(flat[v]), placements[g].apply(flat[v]));
            if gap > limit || gap.is_nan() {
                return Err(open(v, [f, g], Some(e), gap));
            }
        }
    }
    Ok(RigidFolding { fold_angles: angles, positions, placements, flat })
}

/// The flat sheet's top side: the normal of [`Frame::sheet_plane`].
pub(super) fn sheet_top(frame: &Frame, file: &str) -> Result<Vector3<f64>, FoldMeshError> {
    let top = frame.sheet_plane().ok_or_else(|| FoldMeshError::NoPlane { file: file.into() })?;
    Ok(Vector3::from(top.normal))
}

/// Fold angle (radians) an edge turns by: `edges_foldAngle` for M and V (0 when missing), 0 for
/// every other assignment.
pub fn edge_fold_angle(frame: &Frame, e: usize) -> f64 {
    let edge = &frame.edges()[e];
    match edge.assignment {
        Assignment::Mountain | Assignment::Valley => edge.fold_angle.unwrap_or(0.0).to_radians(),
        _ => 0.0,
    }
}

/// Placements breadth-first from the lowest face of every piece, and the edges between two
/// faces the tree did not cross `(edge, placed face, other face)`.
fn spanning_tree(
    frame: &Frame,
    flat: &[[f64; 3]],
    top: &Vector3<f64>,
    angles: &[f64],
) -> (Vec<Placement>, Vec<(usize, usize, usize)>) {
    let n = frame.faces().len();
    let topology = frame.topology();
    let mut placements: Vec<Option<Placement>> = vec![None; n];
    let mut tree_edge = vec![usize::MAX; n];
    let mut untried = Vec::new();
    for root in 0..n {
        if placements[root].is_some() {
            continue;
        }
        placements[root] = Some(Placement::identity());
        let mut queue = VecDeque::from([root]);
        while let Some(f) = queue.pop_front() {
            let here = placements[f].expect("queued faces are placed");
            for &e in topology.face_edges(f) {
                let faces = topology.edge_faces(e);
                if faces.len() != 2 || frame.edges()[e].assignment == Assignment::Cut {
                    continue;
                }
                let g = if faces[0].face == f { faces[1].face } else { faces[0].face };
                if placements[g].is_none() {
                    placements[g] = Some(here.then_local(&hinge(frame, flat, top, e, g, angles[e])));
                    tree_edge[g] = e;
                    queue.push_back(g);
                } else if tree_edge[g] != e && tree_edge[f] != e && f < g {
                    untried.push((e, f, g));
                }
            }
        }
    }
    (placements.into_iter().map(|p| p.expect("every face is placed")).collect(), untried)
}

/// The flat-space rotation about edge `e` by `angle` that turns face `g` (on one side of it) into
/// place relative to the face on the other side.
fn hinge(frame: &Frame, flat: &[[f64; 3]], top: &Vector3<f64>, e: usize, g: usize, angle: f64) -> Placement {
    let (a, axis) = hinge_axis(frame, flat, top, e, g);
    let rotation = Rotation3::from_axis_angle(&axis, angle).into_inner();
    Placement { rotation, translation: a - rotation * a }
}

/// A point of edge `e` (its first vertex along face `g`'s side) and the axis a positive (valley)
/// fold angle turns face `g` about, relative to the face on the other side of `e`.
pub(super) fn hinge_axis(
    frame: &Frame,
    flat: &[[f64; 3]],
    top: &Vector3<f64>,
    e: usize,
    g: usize,
) -> (Vector3<f64>, Unit<Vector3<f64>>) {
    let topology = frame.topology();
    let side = topology.edge_faces(e).iter().find(|s| s.face == g).expect("g is a face of e");
    let face = &frame.faces()[g];
    let (from, to) = (face[side.side], face[(side.side + 1) % face.len()]);
    let a = Vector3::from(flat[from]);
    let along = (Vector3::from(flat[to]) - a).normalize();
    // g lies on the left of its own side (about its own normal): towards g is ±top × along.
    let orientation = newell(face, flat).dot(top).signum();
    let into_g = top.cross(&along) * orientation;
    (a, Unit::new_normalize(into_g.cross(top)))
}

/// Every vertex's position from each face that has it: the mean, or `(vertex, faces, gap)` of the
/// first vertex two faces place farther apart than `limit`.
fn vertex_positions(
    frame: &Frame,
    flat: &[[f64; 3]],
    placements: &[Placement],
    limit: f64,
) -> Result<Vec<[f64; 3]>, (usize, [usize; 2], f64)> {
    let mut first: Vec<Option<(usize, [f64; 3])>> = vec![None; flat.len()];
    let mut sum = vec![[0.0; 3]; flat.len()];
    let mut count = vec![0usize; flat.len()];
    for (f, face) in frame.faces().iter().enumerate() {
        for &v in face {
            let x = placements[f].apply(flat[v]);
            match first[v] {
                None => first[v] = Some((f, x)),
                Some((g, y)) => {
                    let gap = distance(x, y);
                    if gap > limit || gap.is_nan() {
                        return Err((v, [g, f], gap));
                    }
                }
            }
            (0..3).for_each(|k| sum[v][k] += x[k]);
            count[v] += 1;
        }
    }
    Ok((0..flat.len()).map(|v| if count[v] == 0 { flat[v] } else { sum[v].map(|s| s / count[v] as f64) }).collect())
}

fn newell(face: &[usize], x: &[[f64; 3]]) -> Vector3<f64> {
    let mut n = Vector3::zeros();
    for (k, &a) in face.iter().enumerate() {
        let (p, q) = (x[a], x[face[(k + 1) % face.len()]]);
        n += Vector3::new((p[1] - q[1]) * (p[2] + q[2]), (p[2] - q[2]) * (p[0] + q[0]), (p[0] - q[0]) * (p[1] + q[1]));
    }
    n
}

fn distance(p: [f64; 3], q: [f64; 3]) -> f64 {
    (Vector3::from(p) - Vector3::from(q)).norm()
}
