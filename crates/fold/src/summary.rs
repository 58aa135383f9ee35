//! Counts of a validated frame, for `origami check`: vertices, faces by polygon size, edges by
//! assignment, vertex degrees, boundary and warnings.

use crate::{Assignment, Frame, FrameUnit, InputDimension};
use std::collections::BTreeMap;
use std::fmt;

/// What `origami check` reports about a frame (see [`Frame::summary`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Summary {
    /// The frame's number.
    pub frame: usize,
    /// Vertex count.
    pub vertices: usize,
    /// Edge count (after merging duplicates).
    pub edges: usize,
    /// Face count.
    pub faces: usize,
    /// Faces by number of vertices (3 = triangles, 4 = quads, ...).
    pub faces_by_size: BTreeMap<usize, usize>,
    /// Edges by assignment (only assignments that occur).
    pub edges_by_assignment: BTreeMap<Assignment, usize>,
    /// Edges with a fold angle.
    pub edges_with_fold_angle: usize,
    /// Edges along exactly one face.
    pub boundary_edges: usize,
    /// Largest number of edges at a vertex.
    pub max_vertex_degree: usize,
    /// Largest number of edges at a vertex not on the boundary (0 if there is none).
    pub max_interior_degree: usize,
    /// Coordinates per vertex in the file.
    pub input_dimension: InputDimension,
    /// `frame_unit`.
    pub unit: FrameUnit,
    /// Number of warnings.
    pub warnings: usize,
}

impl Summary {
    /// The summary of `frame`.
    pub fn of(frame: &Frame) -> Summary {
        let mut faces_by_size = BTreeMap::new();
        for face in frame.faces() {
            *faces_by_size.entry(face.len()).or_insert(0) += 1;
        }
        let mut edges_by_assignment = BTreeMap::new();
        for edge in frame.edges() {
            *edges_by_assignment.entry(edge.assignment).or_insert(0) += 1;
        }
        let t = frame.topology();
        Summary {
            frame: frame.index(),
            vertices: frame.vertices().len(),
            edges: frame.edges().len(),
            faces: frame.faces().len(),
            faces_by_size,
            edges_by_assignment,
            edges_with_fold_angle: frame.edges().iter().filter(|e| e.fold_angle.is_some()).count(),
            boundary_edges: t.boundary_edges().len(),
            max_vertex_degree: t.max_degree(),
            max_interior_degree: t.max_interior_degree(),
            input_dimension: frame.input_dimension(),
            unit: frame.unit().clone(),
            warnings: frame.warnings().len(),
        }
    }

    /// Edges with assignment `a`.
    pub fn edges_assigned(&self, a: Assignment) -> usize {
        self.edges_by_assignment.get(&a).copied().unwrap_or(0)
    }

    /// The assignment letters present, in B M V F U C J order (e.g. `"BMV"`).
    pub fn assignment_letters(&self) -> String {
        self.edges_by_assignment.keys().map(|a| a.letter()).collect()
    }
}

fn polygon(n: usize) -> String {
    match n {
        3 => "triangles".into(),
        4 => "quads".into(),
        5 => "pentagons".into(),
        6 => "hexagons".into(),
        n => format!("{n}-gons"),
    }
}

impl fmt::Display for Summary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let dim = match self.input_dimension {
            InputDimension::Two => "2D",
            InputDimension::Three => "3D",
            InputDimension::Mixed => "mixed 2D/3D",
        };
        writeln!(
            f,
            "frame {}: {} vertices ({dim}, unit {}), {} edges, {} faces",
            self.frame, self.vertices, self.unit, self.edges, self.faces
        )?;
        let sizes: Vec<String> = self.faces_by_size.iter().map(|(n, c)| format!("{c} {}", polygon(*n))).collect();
        writeln!(f, "  faces: {}", sizes.join(", "))?;
        let kinds: Vec<String> = self.edges_by_assignment.iter().map(|(a, c)| format!("{c} {a}")).collect();
        writeln!(
            f,
            "  edges: {}; {} with a fold angle; {} on the boundary",
            kinds.join(", "),
            self.edges_with_fold_angle,
            self.boundary_edges
        )?;
        write!(
            f,
            "  vertex degree: max {} (interior max {}); {} warning(s)",
            self.max_vertex_degree, self.max_interior_degree, self.warnings
        )
    }
}

#[cfg(test)]
mod tests {
    use crate::{Assignment, Fold};

    #[test]
    fn counts_and_text() {
        let fold = Fold::parse(
            r#"{"vertices_coords": [[0,0],[2,0],[2,1],[0,1],[1,0],[1,1]],
                "edges_vertices": [[0,4],[4,1],[1,2],[2,5],[5,3],[3,0],[4,5],[4,2]],
                "edges_assignment": ["B","B","B","B","B","B","M","J"],
                "edges_foldAngle": [null,null,null,null,null,null,-90,0],
                "faces_vertices": [[0,4,5,3],[4,1,2],[4,2,5]], "frame_unit": "mm"}"#,
        )
        .unwrap();
        let s = fold.frame(0).unwrap().summary();
        assert_eq!((s.vertices, s.edges, s.faces), (6, 8, 3));
        assert_eq!(s.faces_by_size.get(&3), Some(&2));
        assert_eq!(s.faces_by_size.get(&4), Some(&1));
        assert_eq!(s.edges_assigned(Assignment::Boundary), 6);
        assert_eq!(s.edges_assigned(Assignment::Valley), 0);
        assert_eq!(s.assignment_letters(), "BMJ");
        assert_eq!((s.boundary_edges, s.max_vertex_degree, s.max_interior_degree), (6, 4, 0));
        assert_eq!(s.edges_with_fold_angle, 2);
        let text = s.to_string();
        assert!(text.contains("6 vertices (2D, unit mm), 8 edges, 3 faces"), "{text}");
        assert!(text.contains("2 triangles, 1 quads"), "{text}");
        assert!(text.contains("6 B, 1 M, 1 J"), "{text}");
    }
}
