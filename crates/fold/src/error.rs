//! What can go wrong reading a FOLD file ([`FoldError`]) and what is accepted but worth saying
//! ([`FoldWarning`]). Every validation error names the FOLD key, the index in it and the problem,
//! e.g. `frame 1, edges_vertices[12]: vertex 90 is out of range (81 vertices)`.

use crate::Assignment;
use std::fmt;

/// Result of this crate's fallible functions.
pub type Result<T, E = FoldError> = std::result::Result<T, E>;

/// A FOLD file that cannot be read, or a frame that is not a valid pattern.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum FoldError {
    /// The file could not be read from disk.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The path as given.
        path: String,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// Not JSON, or a known key has the wrong JSON type (serde's message, with line and column).
    #[error("{}{message} (line {line}, column {column})", path_prefix(path))]
    Json {
        /// Where in the document, e.g. `file_frames[0].vertices_coords[3][1]` (empty at the root).
        path: String,
        /// serde_json's description of the problem.
        message: String,
        /// 1-based line of the problem (0 when unknown).
        line: usize,
        /// 1-based column of the problem (0 when unknown).
        column: usize,
    },
    /// `Fold::frame(i)` with `i` past the last frame.
    #[error("frame {frame} does not exist: the file has {count} frame(s), 0 (the top level) to {}", count - 1)]
    NoSuchFrame {
        /// The frame asked for.
        frame: usize,
        /// How many frames the file has (1 + `file_frames.len()`).
        count: usize,
    },
    /// `frame_parent` names a frame that does not exist, or the frame itself.
    #[error("file_frames[{}].frame_parent = {parent}: {}", frame - 1, parent_problem(*frame, *parent, *count))]
    ParentOutOfRange {
        /// The frame (1-based: `file_frames[frame - 1]`).
        frame: usize,
        /// The parent it names.
        parent: usize,
        /// How many frames the file has.
        count: usize,
    },
    /// Following `frame_parent` from a frame comes back to a frame already visited.
    #[error("file_frames[{}].frame_parent: the parents form a cycle ({})", frame - 1, chain_text(chain))]
    ParentCycle {
        /// The frame where the walk started.
        frame: usize,
        /// The frames visited, ending with the repeated one.
        chain: Vec<usize>,
    },
    /// `frame_inherit` is true but there is no `frame_parent` to inherit from.
    #[error("file_frames[{}].frame_inherit is true but the frame has no frame_parent", frame - 1)]
    InheritWithoutParent {
        /// The frame (1-based).
        frame: usize,
    },
    /// A frame's data is not a valid pattern: the key, the index in it and the problem.
    #[error("{}{key}{}: {problem}", frame_prefix(*frame), index_suffix(*index))]
    Invalid {
        /// The frame (0 = the top level).
        frame: usize,
        /// The FOLD key, e.g. `edges_vertices`.
        key: &'static str,
        /// The entry of that key, where the problem is in one entry.
        index: Option<usize>,
        /// What is wrong.
        problem: Problem,
    },
}

impl FoldError {
    /// The FOLD key with its index, e.g. `edges_vertices[12]`, for validation errors; the JSON
    /// path for type errors; `None` otherwise.
    pub fn key(&self) -> Option<String> {
        match self {
            FoldError::Invalid { key, index, .. } => Some(format!("{key}{}", index_suffix(*index))),
            FoldError::Json { path, .. } if !path.is_empty() => Some(path.clone()),
            _ => None,
        }
    }

    pub(crate) fn invalid(frame: usize, key: &'static str, index: Option<usize>, problem: Problem) -> Self {
        FoldError::Invalid { frame, key, index, problem }
    }
}

/// What is wrong with one entry of a frame (see [`FoldError::Invalid`]).
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum Problem {
    /// The key is absent (or null) but required.
    Missing,
    /// The key is an empty array but at least one entry is required.
    Empty,
    /// The frame has fewer than three vertices.
    TooFewVertices {
        /// How many it has.
        count: usize,
    },
    /// A vertex does not have 2 or 3 coordinates.
    CoordinateCount {
        /// How many it has.
        count: usize,
    },
    /// A coordinate or angle is NaN or infinite.
    NonFinite,
    /// An index into another array is out of range.
    IndexOutOfRange {
        /// The index found.
        value: usize,
        /// The length of the array it indexes.
        count: usize,
        /// What it indexes ("vertices").
        of: &'static str,
    },
    /// An edge does not have exactly two vertices.
    EdgeVertexCount {
        /// How many it has.
        count: usize,
    },
    /// An edge joins a vertex to itself.
    EqualEnds {
        /// The vertex.
        vertex: usize,
    },
    /// The same pair of vertices is an earlier edge with a different assignment or fold angle.
    ConflictingDuplicate {
        /// The earlier edge's index.
        first: usize,
        /// The earlier edge's assignment.
        first_assignment: Assignment,
        /// This edge's assignment.
        assignment: Assignment,
        /// The earlier edge's fold angle.
        first_angle: Option<f64>,
        /// This edge's fold angle.
        angle: Option<f64>,
    },
    /// A face has fewer than three vertices.
    FaceTooSmall {
        /// How many it has.
        count: usize,
    },
    /// A face lists a vertex twice (FOLD allows this for slits; a plate mesh cannot use it).
    RepeatedVertex {
        /// The vertex.
        vertex: usize,
    },
    /// Two consecutive vertices of a face are not an edge in `edges_vertices`.
    FaceEdgeMissing {
        /// First vertex of the side.
        from: usize,
        /// Second vertex of the side.
        to: usize,
    },
    /// Two parallel arrays have different lengths.
    LengthMismatch {
        /// This key's length.
        len: usize,
        /// The key it must match.
        other: &'static str,
        /// That key's length.
        other_len: usize,
    },
    /// An `edges_assignment` entry is not one of B M V F U C J.
    UnknownAssignment {
        /// The text found.
        value: String,
    },
    /// A fold angle outside [-180°, 180°].
    FoldAngleRange {
        /// The angle found, in degrees.
        value: f64,
    },
    /// A per-edge key is given but `edges_vertices` is not.
    WithoutEdges,
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Problem::Missing => write!(f, "missing (required)"),
            Problem::Empty => write!(f, "empty (at least one entry is required)"),
            Problem::TooFewVertices { count } => write!(f, "{count} vertices; a pattern needs at least 3"),
            Problem::CoordinateCount { count } => {
                write!(f, "{count} coordinates; expected 2 ([x, y]) or 3 ([x, y, z])")
            }
            Problem::NonFinite => write!(f, "not a finite number"),
            Problem::IndexOutOfRange { value, count, of } => {
                write!(f, "index {value} is out of range ({count} {of})")
            }
            Problem::EdgeVertexCount { count } => write!(f, "{count} vertices; an edge has exactly 2"),
            Problem::EqualEnds { vertex } => write!(f, "both ends are vertex {vertex}"),
            Problem::ConflictingDuplicate { first, first_assignment, assignment, first_angle, angle } => write!(
                f,
                "same vertices as edges_vertices[{first}] but {} there and {} here",
                edge_text(*first_assignment, *first_angle),
                edge_text(*assignment, *angle)
            ),
            Problem::FaceTooSmall { count } => write!(f, "{count} vertices; a face needs at least 3"),
            Problem::RepeatedVertex { vertex } => {
                write!(f, "vertex {vertex} appears twice (slit faces are not supported)")
            }
            Problem::FaceEdgeMissing { from, to } => {
                write!(f, "side {from}-{to} is not an edge in edges_vertices")
            }
            Problem::LengthMismatch { len, other, other_len } => {
                write!(f, "{len} entries but {other} has {other_len}")
            }
            Problem::UnknownAssignment { value } => {
                write!(f, "{value:?} is not an assignment (B, M, V, F, U, C or J)")
            }
            Problem::FoldAngleRange { value } => write!(f, "{value}° is outside [-180°, 180°]"),
            Problem::WithoutEdges => write!(f, "given without edges_vertices"),
        }
    }
}

/// Something accepted in a frame but worth reporting (e.g. by `origami check`).
#[derive(Clone, Debug, PartialEq)]
pub struct FoldWarning {
    /// The FOLD key, e.g. `edges_vertices`.
    pub key: &'static str,
    /// The entry of that key.
    pub index: Option<usize>,
    /// What was noticed.
    pub kind: WarningKind,
}

/// The kinds of [`FoldWarning`].
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum WarningKind {
    /// An edge repeats an earlier edge with the same assignment; the two were merged.
    DuplicateMerged {
        /// The earlier edge (file index).
        first: usize,
    },
    /// The fold angle's sign disagrees with the assignment (M wants ≤ 0, V ≥ 0, F 0).
    AngleSign {
        /// The assignment.
        assignment: Assignment,
        /// The fold angle in degrees.
        angle: f64,
    },
    /// A B edge has two faces.
    BoundaryBetweenFaces,
    /// A crease or join edge (M, V, F, U, J) has only one face.
    CreaseOnBoundary {
        /// The assignment.
        assignment: Assignment,
    },
    /// An edge belongs to no face.
    LooseEdge,
    /// An edge belongs to more than two faces.
    NonManifoldEdge {
        /// How many faces.
        faces: usize,
    },
    /// Two faces run along their common edge in the same direction (inconsistent orientation).
    InconsistentOrientation {
        /// The two faces.
        faces: [usize; 2],
    },
    /// A vertex belongs to no face.
    IsolatedVertex,
    /// Some vertices have 2 coordinates and some 3.
    MixedDimensions,
    /// `frame_unit` is not one of the FOLD spec's units; lengths have no physical meaning.
    UnknownUnit {
        /// The text found.
        unit: String,
    },
    /// There is no `edges_vertices`: edges were derived from the faces (one face → B, more → U).
    EdgesDerived,
}

impl fmt::Display for FoldWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}{}: ", self.key, index_suffix(self.index))?;
        match &self.kind {
            WarningKind::DuplicateMerged { first } => {
                write!(f, "repeats edges_vertices[{first}] with the same assignment; merged into it")
            }
            WarningKind::AngleSign { assignment, angle } => {
                write!(f, "fold angle {angle}° has the wrong sign for assignment {}", assignment.letter())
            }
            WarningKind::BoundaryBetweenFaces => write!(f, "assigned B but shared by two faces"),
            WarningKind::CreaseOnBoundary { assignment } => {
                write!(f, "assigned {} but belongs to only one face", assignment.letter())
            }
            WarningKind::LooseEdge => write!(f, "belongs to no face"),
            WarningKind::NonManifoldEdge { faces } => write!(f, "shared by {faces} faces (non-manifold)"),
            WarningKind::InconsistentOrientation { faces } => write!(
                f,
                "faces {} and {} run along it in the same direction (inconsistent orientation)",
                faces[0], faces[1]
            ),
            WarningKind::IsolatedVertex => write!(f, "belongs to no face"),
            WarningKind::MixedDimensions => write!(f, "some vertices have 2 coordinates and some 3"),
            WarningKind::UnknownUnit { unit } => {
                write!(f, "{unit:?} is not a FOLD unit; lengths have no physical unit")
            }
            WarningKind::EdgesDerived => {
                write!(f, "absent: edges derived from faces_vertices (one face: B, two or more: U)")
            }
        }
    }
}

fn edge_text(assignment: Assignment, angle: Option<f64>) -> String {
    match angle {
        Some(a) => format!("{} at {a}°", assignment.letter()),
        None => assignment.letter().to_string(),
    }
}

fn path_prefix(path: &str) -> String {
    if path.is_empty() {
        String::new()
    } else {
        format!("{path}: ")
    }
}

fn frame_prefix(frame: usize) -> String {
    if frame == 0 {
        String::new()
    } else {
        format!("frame {frame}, ")
    }
}

pub(crate) fn index_suffix(index: Option<usize>) -> String {
    index.map(|i| format!("[{i}]")).unwrap_or_default()
}

fn parent_problem(frame: usize, parent: usize, count: usize) -> String {
    if parent == frame {
        "a frame cannot be its own parent".to_string()
    } else {
        format!("no such frame (the file has frames 0 to {})", count - 1)
    }
}

fn chain_text(chain: &[usize]) -> String {
    chain.iter().map(|f| f.to_string()).collect::<Vec<_>>().join(" → ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn invalid_names_frame_key_and_index() {
        let e = FoldError::invalid(
            1,
            "edges_vertices",
            Some(12),
            Problem::IndexOutOfRange { value: 90, count: 81, of: "vertices" },
        );
        assert_eq!(e.to_string(), "frame 1, edges_vertices[12]: index 90 is out of range (81 vertices)");
        assert_eq!(e.key().as_deref(), Some("edges_vertices[12]"));
        let top = FoldError::invalid(0, "vertices_coords", None, Problem::Missing);
        assert_eq!(top.to_string(), "vertices_coords: missing (required)");
    }

    #[test]
    fn frame_errors_read_well() {
        let e = FoldError::ParentCycle { frame: 1, chain: vec![1, 2, 1] };
        assert_eq!(e.to_string(), "file_frames[0].frame_parent: the parents form a cycle (1 → 2 → 1)");
        let e = FoldError::ParentOutOfRange { frame: 2, parent: 2, count: 3 };
        assert!(e.to_string().contains("own parent"), "{e}");
        let e = FoldError::NoSuchFrame { frame: 5, count: 2 };
        assert!(e.to_string().contains("0 (the top level) to 1"), "{e}");
    }

    #[test]
    fn warning_display() {
        let w = FoldWarning { key: "edges_vertices", index: Some(3), kind: WarningKind::LooseEdge };
        assert_eq!(w.to_string(), "edges_vertices[3]: belongs to no face");
    }
}
