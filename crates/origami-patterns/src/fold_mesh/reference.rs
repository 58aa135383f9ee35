//! Reference positions for [`super::mesh_frame`]: the scene's `reference = "flat"` (the sheet
//! projected onto its best-fit plane) and `"folded"` (each face projected onto its own plane).

use super::error::{FaceProblem, FoldMeshError};
use super::PLANARITY_TOLERANCE;
use fold_format::{diagonal, Frame};

/// `reference = "flat"`: every vertex projected onto [`Frame::sheet_plane`], after checking that
/// none is farther than 1e-4 × the sheet diagonal from it. 2D files (z = 0) come back unchanged.
pub fn flat_reference(frame: &Frame, file: &str) -> Result<Vec<[f64; 3]>, FoldMeshError> {
    let plane = frame.sheet_plane().ok_or_else(|| FoldMeshError::NoPlane { file: file.into() })?;
    let limit = PLANARITY_TOLERANCE * frame.diagonal();
    if plane.max_distance > limit {
        let far = (0..frame.vertices().len())
            .max_by(|&a, &b| {
                plane.distance(frame.vertices()[a]).abs().total_cmp(&plane.distance(frame.vertices()[b]).abs())
            })
            .unwrap_or(0);
        let distance = plane.distance(frame.vertices()[far]).abs();
        return Err(FoldMeshError::NotFlat { file: file.into(), vertex: far, distance, limit });
    }
    Ok(frame.vertices().iter().map(|&p| plane.project(p)).collect())
}

/// `reference = "folded"`: each face projected onto [`Frame::face_plane`] (each within 1e-4 × its
/// diagonal of it); a vertex shared by several faces gets the mean of its projections (they differ
/// by at most the faces' non-planarity), a vertex of no face keeps its coordinates.
pub fn folded_reference(frame: &Frame, file: &str) -> Result<Vec<[f64; 3]>, FoldMeshError> {
    let mut sum = vec![[0.0; 3]; frame.vertices().len()];
    let mut count = vec![0usize; frame.vertices().len()];
    for (f, face) in frame.faces().iter().enumerate() {
        let points = frame.face_points(f);
        let error = |problem| FoldMeshError::Face { file: file.into(), face: f, vertices: face.clone(), problem };
        let plane = frame.face_plane(f).ok_or_else(|| error(FaceProblem::Collinear))?;
        let limit = PLANARITY_TOLERANCE * diagonal(&points);
        if plane.max_distance > limit {
            let k = (0..points.len())
                .max_by(|&a, &b| plane.distance(points[a]).abs().total_cmp(&plane.distance(points[b]).abs()))
                .unwrap_or(0);
            let distance = plane.distance(points[k]).abs();
            return Err(error(FaceProblem::NonPlanar { vertex: face[k], distance, limit }));
        }
        for (&v, &p) in face.iter().zip(&points) {
            let q = plane.project(p);
            (0..3).for_each(|k| sum[v][k] += q[k]);
            count[v] += 1;
        }
    }
    Ok((0..sum.len())
        .map(|v| if count[v] == 0 { frame.vertices()[v] } else { sum[v].map(|x| x / count[v] as f64) })
        .collect())
}
