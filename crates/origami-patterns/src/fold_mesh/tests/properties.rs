//! Random convex polygons, cut by a chord into two faces, at random element sizes: the mesh
//! conserves area and conforms along the shared edge, or the face is refused as a sliver.

use super::check;
use crate::fold_mesh::{mesh_frame, FaceProblem, FoldMeshError};
use proptest::prelude::*;

/// `n` corners on an ellipse (convex position), at sorted angles at least 15° apart.
fn polygon() -> impl Strategy<Value = Vec<[f64; 2]>> {
    (3usize..9, 0.2f64..1.0, 0.0f64..std::f64::consts::PI).prop_flat_map(|(n, ratio, tilt)| {
        prop::collection::vec(0.0f64..1.0, n).prop_map(move |gaps| {
            let total: f64 = gaps.iter().map(|g| g + 0.5).sum();
            let mut angle = 0.0f64;
            gaps.iter()
                .map(|g| {
                    let (c, s) = (angle.cos(), ratio * angle.sin());
                    angle += std::f64::consts::TAU * (g + 0.5) / total;
                    [c * tilt.cos() - s * tilt.sin(), c * tilt.sin() + s * tilt.cos()]
                })
                .collect()
        })
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn convex_polygons_conserve_area_and_conform(points in polygon(), chord in 0usize..9, h in 0.05f64..0.8) {
        let n = points.len();
        let faces = match chord % n {
            k if k >= 2 && k + 1 < n => vec![(0..=k).collect::<Vec<_>>(), (k..n).chain([0]).collect()],
            _ => vec![(0..n).collect()],
        };
        let frame = super::frame(&super::faces_json(&points, &faces));
        match mesh_frame(&frame, frame.vertices(), h, "random.fold") {
            Ok(mesh) => {
                let r = check(&frame, frame.vertices(), &mesh, h);
                prop_assert!(r.quads >= faces.len());
            }
            Err(FoldMeshError::Face { problem: FaceProblem::CornerAngle { .. } | FaceProblem::Aspect { .. }, .. }) => {}
            Err(e) => prop_assert!(false, "{e}"),
        }
    }
}

/// A FOLD document with `n` vertices at `coords` and one face through them in the order `order`.
fn one_face(coords: &[[f64; 3]], order: &[usize]) -> String {
    format!(r#"{{"vertices_coords": {coords:?}, "faces_vertices": [{order:?}]}}"#)
}

fn coordinate() -> impl Strategy<Value = f64> {
    prop_oneof![-2.0f64..2.0, Just(0.0), Just(1.0), Just(1e-12), -1e300f64..1e300, Just(f64::MAX)]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Any valid frame, however degenerate or huge, meshes or returns an error: never a panic.
    #[test]
    fn any_face_meshes_or_errs(
        coords in prop::collection::vec(prop::array::uniform3(coordinate()), 3..8),
        shuffle in prop::collection::vec(0usize..100, 8),
        h in prop_oneof![0.01f64..1.0, Just(1e-9), Just(1e300)],
    ) {
        let mut order: Vec<usize> = (0..coords.len()).collect();
        for (i, s) in shuffle.iter().enumerate().take(order.len()) {
            let j = s % order.len();
            order.swap(i, j);
        }
        let Ok(fold) = fold_format::Fold::parse(&one_face(&coords, &order)) else { return Ok(()) };
        let Ok(frame) = fold.frame(0) else { return Ok(()) };
        let _ = mesh_frame(&frame, frame.vertices(), h, "fuzz.fold");
        if let Ok(x) = crate::fold_mesh::flat_reference(&frame, "fuzz.fold") {
            let _ = mesh_frame(&frame, &x, h, "fuzz.fold");
        }
    }
}
