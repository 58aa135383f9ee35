//! # fold-format — FOLD 1.2 files → validated frames with the topology meshing needs
//!
//! This crate owns reading [FOLD](https://github.com/edemaine/fold) crease patterns for
//! ancf-origami (issue 12, item 4): the JSON ([`Fold::parse`], [`Fold::from_path`]; unknown keys
//! are ignored), the frames (`0` = the top level, `i` = `file_frames[i - 1]`, with `frame_parent`
//! / `frame_inherit` resolved: [`Fold::frame`]), validation into a [`Frame`] whose errors name the
//! key, the index and the problem ([`FoldError`], e.g. `edges_vertices[12]: index 90 is out of
//! range (81 vertices)`), the derived adjacency ([`Topology`]: faces of each edge, edges of each
//! face side by side, vertex degrees, boundary), the counts for `origami check` ([`Summary`]),
//! `frame_unit` → metres ([`FrameUnit`]), best-fit planes for flat and folded references
//! ([`Plane`]), writing a frame back out ([`Frame::to_fold_string`]) and the fuzz entry
//! ([`fuzz_one`]). It does not mesh, triangulate or fold: that is downstream.
//!
//! ```
//! use fold_format::{Assignment, Fold};
//! let fold = Fold::parse(r#"{
//!     "file_spec": 1.2, "frame_unit": "mm",
//!     "vertices_coords": [[0, 0], [10, 0], [10, 10], [0, 10]],
//!     "edges_vertices": [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]],
//!     "edges_assignment": ["B", "B", "B", "B", "V"],
//!     "edges_foldAngle": [null, null, null, null, 90],
//!     "faces_vertices": [[0, 1, 2], [0, 2, 3]]
//! }"#).unwrap();
//! let frame = fold.frame(0).unwrap();
//! assert_eq!(frame.metres_per_unit(), Some(1e-3));
//! assert_eq!(frame.edges()[4].assignment, Assignment::Valley);
//! assert_eq!(frame.topology().edge_face_ids(4), vec![1, 0]);
//! assert_eq!(frame.summary().max_vertex_degree, 3);
//!
//! let bad = Fold::parse(r#"{"vertices_coords": [[0,0],[1,0],[0,1]], "faces_vertices": [[0,1,3]]}"#).unwrap();
//! assert_eq!(bad.frame(0).unwrap_err().to_string(),
//!            "faces_vertices[0]: index 3 is out of range (3 vertices)");
//! ```
//!
//! ## Rules where the spec leaves a choice
//! * **Required:** `vertices_coords` (≥ 3 vertices, each `[x, y]` or `[x, y, z]`, finite; 2D gets
//!   z = 0 and [`Frame::input_dimension`] records it) and `faces_vertices` (≥ 1 face, each ≥ 3
//!   distinct vertices: FOLD allows a repeated vertex for a slit, a plate mesh cannot use it).
//!   Faces are not computed from a bare edge graph.
//! * **Edges:** with `edges_vertices`, every consecutive vertex pair of every face must be one of
//!   its edges (else an error naming the face and the side). Without it, edges are derived from
//!   the faces, in order of first appearance: a side of one face is `B`, of two or more `U`; then
//!   `edges_assignment` / `edges_foldAngle` are errors. An edge repeating an earlier one (either
//!   orientation) with the same assignment and compatible angle is merged into it (a warning;
//!   [`Frame::edge_of_file_index`] maps file indices), otherwise it is an error.
//! * **Assignments:** `B M V F U C J`; the lowercase letters are accepted too; absent
//!   `edges_assignment` means `U` everywhere. **Fold angles:** degrees, valley positive; absent or
//!   `null` is `None`; outside [-180°, 180°] is an error; a sign that disagrees with M/V/F is a
//!   warning. Parallel arrays must match `edges_vertices` in length.
//! * **Frames:** a child with `frame_inherit: true` takes every key it lacks from its resolved
//!   parent (`file_*` keys are never inherited); a parent out of range, the frame itself, a cycle
//!   or `frame_inherit` without `frame_parent` is an error when the file is read. `null` is the
//!   same as an absent key. Only the frame asked for is validated.
//! * **Accepted with a warning** ([`Frame::warnings`]): B edges between two faces, creases (and J)
//!   along one face, edges of no face, edges of more than two faces, neighbouring faces with
//!   inconsistent orientation, vertices of no face, mixed 2D/3D vertices, an unknown `frame_unit`.
//! * The file's own `edges_faces`, `faces_edges`, `vertices_vertices`, ... are not read: the
//!   adjacency is recomputed ([`Topology`]). JSON errors keep serde's line and column and the key
//!   path (e.g. `file_frames[0].vertices_coords[3][1]`); nesting deeper than 128 levels in a key
//!   this reader uses is an error (unknown keys are skipped at any depth). Numbers are parsed by
//!   serde_json's default parser, within an ulp or so of correctly rounded (its `float_roundtrip`
//!   feature is not switched on, so other crates' JSON is unaffected); writing a frame and reading
//!   it back therefore gives the same coordinates to about 1e-15 relative, not always bit for bit.
#![warn(missing_docs)]

mod assignment;
mod document;
mod error;
mod frame;
pub mod fuzz;
mod geometry;
mod raw;
mod summary;
mod topology;
mod units;
mod validate;
mod write;

pub use assignment::Assignment;
pub use document::{FileMeta, Fold};
pub use error::{FoldError, FoldWarning, Problem, Result, WarningKind};
pub use frame::{Edge, Frame, FrameMeta, InputDimension};
#[doc(hidden)]
pub use fuzz::fuzz_one;
pub use geometry::{best_fit_plane, diagonal, Plane};
pub use summary::Summary;
pub use topology::{EdgeFace, Topology};
pub use units::{metres_per_unit, FrameUnit};
pub use write::CREATOR;
