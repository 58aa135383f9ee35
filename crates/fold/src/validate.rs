//! A resolved frame's keys → a [`Frame`], or the first problem found, naming the key and index.
//!
//! Rules, where the spec leaves a choice (also in the crate docs):
//! * `vertices_coords` and `faces_vertices` are required (no faces are computed from a planar edge
//!   graph); at least 3 vertices and 1 face; each vertex has 2 or 3 finite coordinates.
//! * Faces have at least 3 vertices, none repeated (the spec allows repeats for slits; a plate mesh
//!   cannot use them).
//! * With `edges_vertices`, every face side must be one of its edges. Without it, edges are derived
//!   from the faces (one face → B, two or more → U) and `edges_assignment` / `edges_foldAngle`
//!   are errors (they would index nothing).
//! * `edges_assignment` and `edges_foldAngle` must have one entry per edge; a missing
//!   `edges_assignment` means U for every edge; a missing or null fold angle is `None`; fold
//!   angles must lie in [-180°, 180°] (1e-9° of slack for rounding).
//! * An edge repeating an earlier one (either orientation) with the same assignment and a
//!   compatible fold angle (equal, or one of them null) is merged into it with a warning; with a
//!   different assignment or angle it is an error.

use crate::error::{FoldError, FoldWarning, Problem, Result, WarningKind};
use crate::frame::{Edge, Frame, FrameMeta, InputDimension};
use crate::raw::{Index, RawFrame};
use crate::topology::{edges_from_faces, pair_key, Topology};
use crate::{Assignment, FrameUnit};
use std::collections::HashMap;

/// Slack on the ±180° fold-angle range, for files written through float arithmetic.
const ANGLE_SLACK_DEG: f64 = 1e-9;

/// Validate the resolved keys of frame `frame`.
pub(crate) fn validate(raw: &RawFrame, frame: usize) -> Result<Frame> {
    let err =
        |key: &'static str, index: Option<usize>, problem: Problem| FoldError::invalid(frame, key, index, problem);
    let mut warnings = Vec::new();

    let (vertices, dimension) = vertices(raw, &err)?;
    if dimension == InputDimension::Mixed {
        warnings.push(FoldWarning { key: "vertices_coords", index: None, kind: WarningKind::MixedDimensions });
    }
    let faces = faces(raw, vertices.len(), &err)?;

    let (edges, file_edges, edges_derived) = match &raw.edges_vertices {
        Some(list) => {
            let (edges, map) = file_edges(raw, list, vertices.len(), &err, &mut warnings)?;
            (edges, map, false)
        }
        None => {
            for (key, given) in [
                ("edges_assignment", raw.edges_assignment.is_some()),
                ("edges_foldAngle", raw.edges_fold_angle.is_some()),
            ] {
                if given {
                    return Err(err(key, None, Problem::WithoutEdges));
                }
            }
            warnings.push(FoldWarning { key: "edges_vertices", index: None, kind: WarningKind::EdgesDerived });
            let edges: Vec<Edge> = edges_from_faces(&faces)
                .into_iter()
                .map(|(vertices, n)| Edge {
                    vertices,
                    assignment: if n == 1 { Assignment::Boundary } else { Assignment::Unassigned },
                    fold_angle: None,
                })
                .collect();
            let map = (0..edges.len()).collect();
            (edges, map, true)
        }
    };

    let pairs: Vec<[usize; 2]> = edges.iter().map(|e| e.vertices).collect();
    let topology = Topology::build(vertices.len(), &pairs, &faces)
        .map_err(|m| err("faces_vertices", Some(m.face), Problem::FaceEdgeMissing { from: m.from, to: m.to }))?;
    topology_warnings(&edges, &file_edges, &topology, &mut warnings);

    let unit = FrameUnit::from_fold(raw.frame_unit.as_deref());
    if let FrameUnit::Custom(text) = &unit {
        warnings.push(FoldWarning {
            key: "frame_unit",
            index: None,
            kind: WarningKind::UnknownUnit { unit: text.clone() },
        });
    }
    let meta = FrameMeta {
        title: raw.frame_title.clone(),
        author: raw.frame_author.clone(),
        description: raw.frame_description.clone(),
        classes: raw.frame_classes.clone().unwrap_or_default(),
        attributes: raw.frame_attributes.clone().unwrap_or_default(),
    };
    Ok(Frame {
        index: frame,
        meta,
        unit,
        vertices,
        dimension,
        edges,
        file_edges,
        edges_derived,
        faces,
        topology,
        warnings,
    })
}

type ErrFn<'a> = dyn Fn(&'static str, Option<usize>, Problem) -> FoldError + 'a;

fn vertices(raw: &RawFrame, err: &ErrFn) -> Result<(Vec<[f64; 3]>, InputDimension)> {
    const KEY: &str = "vertices_coords";
    let coords = raw.vertices_coords.as_ref().ok_or_else(|| err(KEY, None, Problem::Missing))?;
    if coords.len() < 3 {
        return Err(err(KEY, None, Problem::TooFewVertices { count: coords.len() }));
    }
    let (mut two, mut three) = (false, false);
    let mut out = Vec::with_capacity(coords.len());
    for (i, c) in coords.iter().enumerate() {
        match c.len() {
            2 => two = true,
            3 => three = true,
            n => return Err(err(KEY, Some(i), Problem::CoordinateCount { count: n })),
        }
        if c.iter().any(|x| !x.is_finite()) {
            return Err(err(KEY, Some(i), Problem::NonFinite));
        }
        out.push([c[0], c[1], c.get(2).copied().unwrap_or(0.0)]);
    }
    let dimension = match (two, three) {
        (true, false) => InputDimension::Two,
        (false, true) => InputDimension::Three,
        _ => InputDimension::Mixed,
    };
    Ok((out, dimension))
}

fn check_index(key: &'static str, at: usize, value: Index, count: usize, err: &ErrFn) -> Result<usize> {
    if value.0 < count {
        Ok(value.0)
    } else {
        Err(err(key, Some(at), Problem::IndexOutOfRange { value: value.0, count, of: "vertices" }))
    }
}

fn faces(raw: &RawFrame, vertex_count: usize, err: &ErrFn) -> Result<Vec<Vec<usize>>> {
    const KEY: &str = "faces_vertices";
    let list = raw.faces_vertices.as_ref().ok_or_else(|| err(KEY, None, Problem::Missing))?;
    if list.is_empty() {
        return Err(err(KEY, None, Problem::Empty));
    }
    let mut faces = Vec::with_capacity(list.len());
    for (f, face) in list.iter().enumerate() {
        if face.len() < 3 {
            return Err(err(KEY, Some(f), Problem::FaceTooSmall { count: face.len() }));
        }
        let mut out: Vec<usize> = Vec::with_capacity(face.len());
        for &v in face {
            let v = check_index(KEY, f, v, vertex_count, err)?;
            if out.contains(&v) {
                return Err(err(KEY, Some(f), Problem::RepeatedVertex { vertex: v }));
            }
            out.push(v);
        }
        faces.push(out);
    }
    Ok(faces)
}

/// Edges from `edges_vertices` (+ assignment, fold angle), duplicates merged; with the map from
/// file index to merged index.
fn file_edges(
    raw: &RawFrame,
    list: &[Vec<Index>],
    vertex_count: usize,
    err: &ErrFn,
    warnings: &mut Vec<FoldWarning>,
) -> Result<(Vec<Edge>, Vec<usize>)> {
    const KEY: &str = "edges_vertices";
    let parallel_len = |key: &'static str, len: Option<usize>| match len {
        Some(len) if len != list.len() => {
            Err(err(key, None, Problem::LengthMismatch { len, other: KEY, other_len: list.len() }))
        }
        _ => Ok(()),
    };
    parallel_len("edges_assignment", raw.edges_assignment.as_ref().map(Vec::len))?;
    parallel_len("edges_foldAngle", raw.edges_fold_angle.as_ref().map(Vec::len))?;

    let mut edges: Vec<Edge> = Vec::with_capacity(list.len());
    let mut file_index_of: Vec<usize> = Vec::with_capacity(list.len()); // merged edge → first file index
    let mut map = Vec::with_capacity(list.len());
    let mut seen: HashMap<(usize, usize), usize> = HashMap::with_capacity(list.len());
    for (i, ends) in list.iter().enumerate() {
        if ends.len() != 2 {
            return Err(err(KEY, Some(i), Problem::EdgeVertexCount { count: ends.len() }));
        }
        let a = check_index(KEY, i, ends[0], vertex_count, err)?;
        let b = check_index(KEY, i, ends[1], vertex_count, err)?;
        if a == b {
            return Err(err(KEY, Some(i), Problem::EqualEnds { vertex: a }));
        }
        let assignment = match &raw.edges_assignment {
            Some(list) => Assignment::from_fold(&list[i]).ok_or_else(|| {
                err("edges_assignment", Some(i), Problem::UnknownAssignment { value: list[i].clone() })
            })?,
            None => Assignment::Unassigned,
        };
        let fold_angle = raw.edges_fold_angle.as_ref().and_then(|list| list[i]);
        if let Some(value) = fold_angle {
            if !value.is_finite() {
                return Err(err("edges_foldAngle", Some(i), Problem::NonFinite));
            }
            if value.abs() > 180.0 + ANGLE_SLACK_DEG {
                return Err(err("edges_foldAngle", Some(i), Problem::FoldAngleRange { value }));
            }
            if !assignment.angle_sign_ok(value) {
                warnings.push(FoldWarning {
                    key: "edges_foldAngle",
                    index: Some(i),
                    kind: WarningKind::AngleSign { assignment, angle: value },
                });
            }
        }
        if let Some(&merged) = seen.get(&pair_key(a, b)) {
            let first = &mut edges[merged];
            let first_index = file_index_of[merged];
            let angles_agree = match (first.fold_angle, fold_angle) {
                (Some(x), Some(y)) => x == y,
                _ => true,
            };
            if first.assignment != assignment || !angles_agree {
                return Err(err(
                    KEY,
                    Some(i),
                    Problem::ConflictingDuplicate {
                        first: first_index,
                        first_assignment: first.assignment,
                        assignment,
                        first_angle: first.fold_angle,
                        angle: fold_angle,
                    },
                ));
            }
            first.fold_angle = first.fold_angle.or(fold_angle);
            warnings.push(FoldWarning {
                key: KEY,
                index: Some(i),
                kind: WarningKind::DuplicateMerged { first: first_index },
            });
            map.push(merged);
            continue;
        }
        seen.insert(pair_key(a, b), edges.len());
        map.push(edges.len());
        file_index_of.push(i);
        edges.push(Edge { vertices: [a, b], assignment, fold_angle });
    }
    Ok((edges, map))
}

/// Warnings from how faces meet the edges: B between two faces, a crease on the boundary, loose and
/// non-manifold edges, inconsistent orientation, isolated vertices. Edge warnings name the file
/// index of the edge.
fn topology_warnings(edges: &[Edge], file_edges: &[usize], topology: &Topology, warnings: &mut Vec<FoldWarning>) {
    let mut file_index = vec![0; edges.len()];
    for (i, &e) in file_edges.iter().enumerate().rev() {
        file_index[e] = i;
    }
    for (e, edge) in edges.iter().enumerate() {
        let faces = topology.edge_faces(e);
        let kind = match (faces.len(), edge.assignment) {
            (0, _) => Some(WarningKind::LooseEdge),
            (1, a) if a.is_crease() || a == Assignment::Join => Some(WarningKind::CreaseOnBoundary { assignment: a }),
            (2, Assignment::Boundary) => Some(WarningKind::BoundaryBetweenFaces),
            (2, _) if faces[0].forward == faces[1].forward => {
                Some(WarningKind::InconsistentOrientation { faces: [faces[0].face, faces[1].face] })
            }
            (n, _) if n > 2 => Some(WarningKind::NonManifoldEdge { faces: n }),
            _ => None,
        };
        if let Some(kind) = kind {
            warnings.push(FoldWarning { key: "edges_vertices", index: Some(file_index[e]), kind });
        }
    }
    for v in 0..topology.vertex_count() {
        if topology.vertex_faces(v).is_empty() {
            warnings.push(FoldWarning { key: "vertices_coords", index: Some(v), kind: WarningKind::IsolatedVertex });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::raw::parse;

    const SQUARE: &str = r#"{"vertices_coords": [[0,0],[1,0],[1,1],[0,1]],
        "edges_vertices": [[0,1],[1,2],[2,3],[3,0],[0,2]],
        "edges_assignment": ["B","B","B","B","V"], "edges_foldAngle": [null, null, null, null, 90],
        "faces_vertices": [[0,1,2],[0,2,3]]}"#;

    fn with(key: &str, value: &str) -> String {
        let mut v: serde_json::Value = serde_json::from_str(SQUARE).unwrap();
        v[key] = serde_json::from_str(value).unwrap();
        v.to_string()
    }

    fn check(text: &str) -> Result<Frame> {
        validate(&parse(text.as_bytes())?, 0)
    }

    fn problem(text: &str) -> (String, Problem) {
        match check(text) {
            Err(e @ FoldError::Invalid { .. }) => {
                let key = e.key().unwrap();
                let FoldError::Invalid { problem, .. } = e else { unreachable!() };
                (key, problem)
            }
            other => panic!("expected a validation error, got {other:?}"),
        }
    }

    #[test]
    fn valid_square() {
        let f = check(SQUARE).unwrap();
        assert_eq!(f.vertices()[2], [1.0, 1.0, 0.0]);
        assert_eq!(f.input_dimension(), InputDimension::Two);
        assert_eq!(f.edges()[4], Edge { vertices: [0, 2], assignment: Assignment::Valley, fold_angle: Some(90.0) });
        assert_eq!(f.edges()[0].fold_angle, None);
        assert!(f.warnings().is_empty(), "{:?}", f.warnings());
    }

    #[test]
    fn missing_assignment_is_unassigned_and_missing_angles_none() {
        let mut v: serde_json::Value = serde_json::from_str(SQUARE).unwrap();
        v.as_object_mut().unwrap().remove("edges_assignment");
        v.as_object_mut().unwrap().remove("edges_foldAngle");
        let f = check(&v.to_string()).unwrap();
        assert!(f.edges().iter().all(|e| e.assignment == Assignment::Unassigned && e.fold_angle.is_none()));
        // U on the four outer edges, which have one face each.
        assert_eq!(f.warnings().len(), 4);
    }

    #[test]
    fn errors_name_key_index_and_problem() {
        let cases: Vec<(String, &str, Problem)> = vec![
            (
                with("edges_vertices", "[[0,1],[1,2],[2,3],[3,0],[0,9]]"),
                "edges_vertices[4]",
                Problem::IndexOutOfRange { value: 9, count: 4, of: "vertices" },
            ),
            (
                with("edges_vertices", "[[0,1],[1,2],[2,3],[3,3],[0,2]]"),
                "edges_vertices[3]",
                Problem::EqualEnds { vertex: 3 },
            ),
            (
                with("edges_vertices", "[[0,1],[1,2],[2,3],[3,0],[0,2,1]]"),
                "edges_vertices[4]",
                Problem::EdgeVertexCount { count: 3 },
            ),
            (
                with("edges_assignment", r#"["B","B","B","B","Q"]"#),
                "edges_assignment[4]",
                Problem::UnknownAssignment { value: "Q".into() },
            ),
            (
                with("edges_assignment", r#"["B","B","B","B"]"#),
                "edges_assignment",
                Problem::LengthMismatch { len: 4, other: "edges_vertices", other_len: 5 },
            ),
            (with("edges_foldAngle", "[0,0,0,0,181]"), "edges_foldAngle[4]", Problem::FoldAngleRange { value: 181.0 }),
            (
                with("faces_vertices", "[[0,1,2],[0,2,3,1]]"),
                "faces_vertices[1]",
                Problem::FaceEdgeMissing { from: 3, to: 1 },
            ),
            (with("faces_vertices", "[[0,1,2],[0,2]]"), "faces_vertices[1]", Problem::FaceTooSmall { count: 2 }),
            (with("faces_vertices", "[[0,1,2],[0,2,0]]"), "faces_vertices[1]", Problem::RepeatedVertex { vertex: 0 }),
            (
                with("faces_vertices", "[[0,1,7]]"),
                "faces_vertices[0]",
                Problem::IndexOutOfRange { value: 7, count: 4, of: "vertices" },
            ),
            (with("faces_vertices", "[]"), "faces_vertices", Problem::Empty),
            (with("faces_vertices", "null"), "faces_vertices", Problem::Missing),
            (with("vertices_coords", "[[0,0],[1,0]]"), "vertices_coords", Problem::TooFewVertices { count: 2 }),
            (
                with("vertices_coords", "[[0,0],[1,0],[1,1,1,1],[0,1]]"),
                "vertices_coords[2]",
                Problem::CoordinateCount { count: 4 },
            ),
        ];
        for (text, key, expected) in cases {
            let (k, p) = problem(&text);
            assert_eq!((k.as_str(), &p), (key, &expected), "{text}");
        }
    }

    #[test]
    fn duplicate_edges_merge_or_conflict() {
        let text = with("edges_vertices", "[[0,1],[1,2],[2,3],[3,0],[0,2],[2,0]]");
        let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
        v["edges_assignment"] = serde_json::json!(["B", "B", "B", "B", "V", "v"]);
        v["edges_foldAngle"] = serde_json::json!([null, null, null, null, null, 90]);
        let f = check(&v.to_string()).unwrap();
        assert_eq!(f.edges().len(), 5);
        assert_eq!(f.file_edge_count(), 6);
        assert_eq!(f.edge_of_file_index(5), Some(4));
        assert_eq!(f.edges()[4].fold_angle, Some(90.0), "the angle of the duplicate fills the null");
        assert_eq!(f.warnings()[0].kind, WarningKind::DuplicateMerged { first: 4 });
        v["edges_assignment"] = serde_json::json!(["B", "B", "B", "B", "V", "M"]);
        v["edges_foldAngle"] = serde_json::json!([null, null, null, null, 90, -90]);
        let (key, p) = problem(&v.to_string());
        assert_eq!(key, "edges_vertices[5]");
        assert!(matches!(p, Problem::ConflictingDuplicate { first: 4, .. }));
        assert!(p.to_string().contains("V at 90° there and M at -90° here"), "{p}");
        v["edges_assignment"] = serde_json::json!(["B", "B", "B", "B", "V", "V"]);
        v["edges_foldAngle"] = serde_json::json!([null, null, null, null, 90, 45]);
        assert!(matches!(problem(&v.to_string()).1, Problem::ConflictingDuplicate { .. }));
    }

    #[test]
    fn edges_derived_from_faces() {
        let text = r#"{"vertices_coords": [[0,0],[1,0],[1,1],[0,1]], "faces_vertices": [[0,1,2],[0,2,3]]}"#;
        let f = check(text).unwrap();
        assert!(f.edges_derived());
        assert_eq!(f.edges().len(), 5);
        let letters: String = f.edges().iter().map(|e| e.assignment.letter()).collect();
        assert_eq!(letters, "BBUBB");
        assert_eq!(f.warnings()[0].kind, WarningKind::EdgesDerived);
        let with_assignment = r#"{"vertices_coords": [[0,0],[1,0],[1,1]], "faces_vertices": [[0,1,2]],
            "edges_assignment": ["B"]}"#;
        assert_eq!(problem(with_assignment), ("edges_assignment".to_string(), Problem::WithoutEdges));
    }

    #[test]
    fn warnings_for_odd_topology() {
        let mut v: serde_json::Value = serde_json::from_str(SQUARE).unwrap();
        v["vertices_coords"] = serde_json::json!([[0, 0], [1, 0], [1, 1], [0, 1, 0], [5, 5]]);
        v["edges_vertices"] = serde_json::json!([[0, 1], [1, 2], [2, 3], [3, 0], [0, 2], [1, 3]]);
        v["edges_assignment"] = serde_json::json!(["M", "B", "B", "B", "B", "F"]);
        v["edges_foldAngle"] = serde_json::json!([null, null, null, null, null, 10]);
        v["faces_vertices"] = serde_json::json!([[0, 1, 2], [0, 3, 2]]);
        let f = check(&v.to_string()).unwrap();
        let kinds: Vec<_> = f.warnings().iter().map(|w| (w.key, w.index, w.kind.clone())).collect();
        use WarningKind::*;
        assert!(kinds.contains(&("vertices_coords", None, MixedDimensions)), "{kinds:?}");
        assert!(kinds.contains(&("edges_foldAngle", Some(5), AngleSign { assignment: Assignment::Flat, angle: 10.0 })));
        assert!(kinds.contains(&("edges_vertices", Some(0), CreaseOnBoundary { assignment: Assignment::Mountain })));
        assert!(kinds.contains(&("edges_vertices", Some(4), BoundaryBetweenFaces)));
        assert!(kinds.contains(&("edges_vertices", Some(5), LooseEdge)));
        assert!(kinds.contains(&("vertices_coords", Some(4), IsolatedVertex)));
        v["edges_assignment"] = serde_json::json!(["B", "B", "B", "B", "V", "F"]);
        let f = check(&v.to_string()).unwrap();
        assert!(f.warnings().iter().any(|w| w.kind == InconsistentOrientation { faces: [0, 1] }));
    }

    #[test]
    fn custom_unit_is_kept_with_a_warning() {
        let f = check(&with("frame_unit", "\"furlong\"")).unwrap();
        assert_eq!(f.unit().as_str(), "furlong");
        assert_eq!(f.metres_per_unit(), None);
        assert!(f.warnings().iter().any(|w| w.key == "frame_unit"));
        let f = check(&with("frame_unit", "\"cm\"")).unwrap();
        assert_eq!(f.metres_per_unit(), Some(0.01));
    }
}
