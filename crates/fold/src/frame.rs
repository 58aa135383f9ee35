//! The validated frame: vertices (always 3D, 2D input at z = 0), unique edges with assignments and
//! fold angles, faces, derived topology and the warnings validation produced.

use crate::summary::Summary;
use crate::{Assignment, FoldWarning, FrameUnit, Topology};

/// Frame metadata (`frame_title`, `frame_author`, `frame_description`, `frame_classes`,
/// `frame_attributes`), inherited like any other key.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FrameMeta {
    /// `frame_title`.
    pub title: Option<String>,
    /// `frame_author`.
    pub author: Option<String>,
    /// `frame_description`.
    pub description: Option<String>,
    /// `frame_classes`, e.g. `creasePattern`, `foldedForm`.
    pub classes: Vec<String>,
    /// `frame_attributes`, e.g. `2D`, `3D`.
    pub attributes: Vec<String>,
}

/// How many coordinates the file gave per vertex.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InputDimension {
    /// Every vertex was `[x, y]` (z = 0 here).
    Two,
    /// Every vertex was `[x, y, z]`.
    Three,
    /// Some of each (the 2D ones get z = 0).
    Mixed,
}

/// One edge: its two vertices (as in `edges_vertices`), assignment and fold angle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Edge {
    /// The end vertices, in the file's orientation.
    pub vertices: [usize; 2],
    /// `edges_assignment` (U when the key is absent).
    pub assignment: Assignment,
    /// `edges_foldAngle` in degrees, valley positive; `None` when absent or null.
    pub fold_angle: Option<f64>,
}

/// A validated frame of a FOLD file (see [`crate::Fold::frame`]).
///
/// Invariants: at least 3 vertices, all coordinates finite; at least one face, each with at least
/// 3 distinct in-range vertices; edges unique (as unordered pairs), with distinct in-range ends;
/// every side of every face is an edge.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    pub(crate) index: usize,
    pub(crate) meta: FrameMeta,
    pub(crate) unit: FrameUnit,
    pub(crate) vertices: Vec<[f64; 3]>,
    pub(crate) dimension: InputDimension,
    pub(crate) edges: Vec<Edge>,
    pub(crate) file_edges: Vec<usize>,
    pub(crate) edges_derived: bool,
    pub(crate) faces: Vec<Vec<usize>>,
    pub(crate) topology: Topology,
    pub(crate) warnings: Vec<FoldWarning>,
}

impl Frame {
    /// The frame's number: 0 = the top level, `i` = `file_frames[i - 1]`.
    pub fn index(&self) -> usize {
        self.index
    }

    /// Title, author, description, classes and attributes.
    pub fn meta(&self) -> &FrameMeta {
        &self.meta
    }

    /// Whether `frame_classes` contains `class` (e.g. `"foldedForm"`).
    pub fn has_class(&self, class: &str) -> bool {
        self.meta.classes.iter().any(|c| c == class)
    }

    /// `frame_unit` (absent = [`FrameUnit::Unit`]).
    pub fn unit(&self) -> &FrameUnit {
        &self.unit
    }

    /// Length of one file unit in metres, when `frame_unit` is a physical unit.
    pub fn metres_per_unit(&self) -> Option<f64> {
        self.unit.metres()
    }

    /// Vertex positions, `[x, y, z]` (z = 0 for 2D input).
    pub fn vertices(&self) -> &[[f64; 3]] {
        &self.vertices
    }

    /// Whether the file gave 2 or 3 coordinates per vertex.
    pub fn input_dimension(&self) -> InputDimension {
        self.dimension
    }

    /// The edges, unique; in file order, with later duplicates merged into the first.
    pub fn edges(&self) -> &[Edge] {
        &self.edges
    }

    /// The edge (index into [`Frame::edges`]) that `edges_vertices[i]` of the file became; differs
    /// from `i` only after a merged duplicate. `None` past the file's edge count.
    pub fn edge_of_file_index(&self, i: usize) -> Option<usize> {
        self.file_edges.get(i).copied()
    }

    /// Number of entries in the file's `edges_vertices` (the derived edge count without it).
    pub fn file_edge_count(&self) -> usize {
        self.file_edges.len()
    }

    /// True when the file had no `edges_vertices` and the edges were derived from the faces
    /// (sides of one face → B, of two or more → U; in order of first appearance).
    pub fn edges_derived(&self) -> bool {
        self.edges_derived
    }

    /// The edges (indices into [`Frame::edges`]) whose assignment satisfies `pick`: e.g. the
    /// scene's `boundary` set is `edges_where(Assignment::is_free_edge)`, `creases` is
    /// `edges_where(Assignment::is_crease)`.
    pub fn edges_where(&self, pick: impl Fn(Assignment) -> bool) -> Vec<usize> {
        (0..self.edges.len()).filter(|&e| pick(self.edges[e].assignment)).collect()
    }

    /// The faces (`faces_vertices`), counter-clockwise by the spec.
    pub fn faces(&self) -> &[Vec<usize>] {
        &self.faces
    }

    /// Edge–face, face–edge and vertex adjacency.
    pub fn topology(&self) -> &Topology {
        &self.topology
    }

    /// What validation accepted but noticed (merged duplicates, sign mismatches, loose edges, ...).
    pub fn warnings(&self) -> &[FoldWarning] {
        &self.warnings
    }

    /// Counts for `origami check`.
    pub fn summary(&self) -> Summary {
        Summary::of(self)
    }

    /// The positions of face `f`'s vertices, in order.
    pub fn face_points(&self, f: usize) -> Vec<[f64; 3]> {
        self.faces[f].iter().map(|&v| self.vertices[v]).collect()
    }

    /// Length of edge `e` in file units.
    pub fn edge_length(&self, e: usize) -> f64 {
        let [a, b] = self.edges[e].vertices;
        let (p, q) = (self.vertices[a], self.vertices[b]);
        ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()
    }
}
