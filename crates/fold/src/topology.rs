//! Adjacency derived from `faces_vertices` and `edges_vertices`: for each edge its faces (FOLD's
//! `edges_faces`, computed: the faces with the edge's two vertices consecutive), for each face its
//! edges side by side (FOLD's `faces_edges`), for each vertex its edges (degree) and faces.
//! Files' own copies of these keys are not read; they are recomputed here.

use std::collections::HashMap;

/// One face along one edge.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct EdgeFace {
    /// The face.
    pub face: usize,
    /// The side of the face: the edge joins `faces_vertices[face][side]` and the next vertex.
    pub side: usize,
    /// Whether the face runs along the edge from `edges_vertices[e][0]` to `[1]`. For a
    /// counter-clockwise face that is the face on the edge's left (FOLD's first `edges_faces`).
    pub forward: bool,
}

/// Derived adjacency of a validated frame (see [`crate::Frame::topology`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Topology {
    edge_faces: Vec<Vec<EdgeFace>>,
    face_edges: Vec<Vec<usize>>,
    vertex_edges: Vec<Vec<usize>>,
    vertex_faces: Vec<Vec<usize>>,
}

/// A side of a face that is not among the edges (face, side, its two vertices).
pub(crate) struct MissingSide {
    pub face: usize,
    pub from: usize,
    pub to: usize,
}

/// Unordered vertex pair as a map key.
pub(crate) fn pair_key(a: usize, b: usize) -> (usize, usize) {
    (a.min(b), a.max(b))
}

impl Topology {
    /// Adjacency for `edges` and `faces` over `vertex_count` vertices. Indices must be in range and
    /// edges unique (the validator sees to both); a face side that is no edge is an error.
    pub(crate) fn build(
        vertex_count: usize,
        edges: &[[usize; 2]],
        faces: &[Vec<usize>],
    ) -> Result<Topology, MissingSide> {
        let lookup: HashMap<(usize, usize), usize> =
            edges.iter().enumerate().map(|(i, e)| (pair_key(e[0], e[1]), i)).collect();
        let mut edge_faces = vec![Vec::new(); edges.len()];
        let mut vertex_edges = vec![Vec::new(); vertex_count];
        let mut vertex_faces = vec![Vec::new(); vertex_count];
        for (i, e) in edges.iter().enumerate() {
            vertex_edges[e[0]].push(i);
            vertex_edges[e[1]].push(i);
        }
        let mut face_edges = Vec::with_capacity(faces.len());
        for (f, face) in faces.iter().enumerate() {
            let mut sides = Vec::with_capacity(face.len());
            for (side, (from, to)) in sides_of(face).enumerate() {
                vertex_faces[from].push(f);
                let Some(&e) = lookup.get(&pair_key(from, to)) else {
                    return Err(MissingSide { face: f, from, to });
                };
                edge_faces[e].push(EdgeFace { face: f, side, forward: edges[e][0] == from });
                sides.push(e);
            }
            face_edges.push(sides);
        }
        Ok(Topology { edge_faces, face_edges, vertex_edges, vertex_faces })
    }

    /// The faces along edge `e`, in face order.
    pub fn edge_faces(&self, e: usize) -> &[EdgeFace] {
        &self.edge_faces[e]
    }

    /// FOLD-style `edges_faces` for edge `e`: the face ids, forward (left) ones first.
    pub fn edge_face_ids(&self, e: usize) -> Vec<usize> {
        let faces = &self.edge_faces[e];
        faces.iter().filter(|f| f.forward).chain(faces.iter().filter(|f| !f.forward)).map(|f| f.face).collect()
    }

    /// The edges of face `f`, side by side: entry `i` joins vertices `i` and `i + 1` of the face.
    pub fn face_edges(&self, f: usize) -> &[usize] {
        &self.face_edges[f]
    }

    /// The edges at vertex `v` (in edge order).
    pub fn vertex_edges(&self, v: usize) -> &[usize] {
        &self.vertex_edges[v]
    }

    /// The faces at vertex `v` (in face order).
    pub fn vertex_faces(&self, v: usize) -> &[usize] {
        &self.vertex_faces[v]
    }

    /// Number of edges at vertex `v`.
    pub fn degree(&self, v: usize) -> usize {
        self.vertex_edges[v].len()
    }

    /// The largest vertex degree (0 without vertices).
    pub fn max_degree(&self) -> usize {
        self.vertex_edges.iter().map(Vec::len).max().unwrap_or(0)
    }

    /// The largest degree of a vertex not on the boundary (0 if there is none).
    pub fn max_interior_degree(&self) -> usize {
        let boundary = self.boundary_vertices();
        (0..self.vertex_edges.len()).filter(|&v| !boundary[v]).map(|v| self.degree(v)).max().unwrap_or(0)
    }

    /// Whether edge `e` is on the boundary of the material: exactly one face runs along it
    /// (topological; the assignment is not consulted).
    pub fn is_boundary_edge(&self, e: usize) -> bool {
        self.edge_faces[e].len() == 1
    }

    /// The boundary edges (see [`Topology::is_boundary_edge`]).
    pub fn boundary_edges(&self) -> Vec<usize> {
        (0..self.edge_faces.len()).filter(|&e| self.is_boundary_edge(e)).collect()
    }

    /// For each vertex, whether it is an end of a boundary edge.
    pub fn boundary_vertices(&self) -> Vec<bool> {
        let mut on = vec![false; self.vertex_edges.len()];
        for (v, edges) in self.vertex_edges.iter().enumerate() {
            on[v] = edges.iter().any(|&e| self.is_boundary_edge(e));
        }
        on
    }

    /// Edge count.
    pub fn edge_count(&self) -> usize {
        self.edge_faces.len()
    }

    /// Vertex count.
    pub fn vertex_count(&self) -> usize {
        self.vertex_edges.len()
    }
}

/// The consecutive vertex pairs of a face, the last one closing it.
pub(crate) fn sides_of(face: &[usize]) -> impl Iterator<Item = (usize, usize)> + '_ {
    (0..face.len()).map(move |i| (face[i], face[(i + 1) % face.len()]))
}

/// Edges from faces alone (no `edges_vertices`): every face side once, in order of first
/// appearance, oriented as first met, with the number of faces along it.
pub(crate) fn edges_from_faces(faces: &[Vec<usize>]) -> Vec<([usize; 2], usize)> {
    let mut index: HashMap<(usize, usize), usize> = HashMap::new();
    let mut edges: Vec<([usize; 2], usize)> = Vec::new();
    for face in faces {
        for (from, to) in sides_of(face) {
            let i = *index.entry(pair_key(from, to)).or_insert_with(|| {
                edges.push(([from, to], 0));
                edges.len() - 1
            });
            edges[i].1 += 1;
        }
    }
    edges
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two triangles sharing the diagonal 0-2 of the unit square, both counter-clockwise.
    fn square() -> (Vec<[usize; 2]>, Vec<Vec<usize>>) {
        (vec![[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]], vec![vec![0, 1, 2], vec![0, 2, 3]])
    }

    #[test]
    fn edge_faces_degree_boundary() {
        let (edges, faces) = square();
        let t = Topology::build(4, &edges, &faces).ok().unwrap();
        assert_eq!(t.edge_face_ids(4), vec![1, 0], "0→2 has face 1 on its left");
        assert_eq!(t.edge_faces(4)[0], EdgeFace { face: 0, side: 2, forward: false });
        assert_eq!(t.face_edges(1), &[4, 2, 3]);
        assert_eq!((t.degree(0), t.degree(1), t.degree(2)), (3, 2, 3));
        assert_eq!(t.max_degree(), 3);
        assert_eq!(t.boundary_edges(), vec![0, 1, 2, 3]);
        assert_eq!(t.boundary_vertices(), vec![true; 4]);
        assert_eq!(t.max_interior_degree(), 0);
        assert_eq!(t.vertex_faces(0), &[0, 1]);
        assert_eq!(t.edge_count(), 5);
    }

    #[test]
    fn missing_side_is_reported() {
        let (mut edges, faces) = square();
        edges.remove(4);
        let Err(m) = Topology::build(4, &edges, &faces) else { panic!("built without the diagonal") };
        assert_eq!((m.face, m.from, m.to), (0, 2, 0));
    }

    #[test]
    fn edges_from_faces_count_faces() {
        let (_, faces) = square();
        let derived = edges_from_faces(&faces);
        assert_eq!(derived.len(), 5);
        assert_eq!(derived[2], ([2, 0], 2));
        assert_eq!(derived.iter().filter(|(_, n)| *n == 1).count(), 4);
    }

    #[test]
    fn interior_vertex_degree() {
        // A fan of four triangles around vertex 4.
        let edges = vec![[0, 1], [1, 2], [2, 3], [3, 0], [0, 4], [1, 4], [2, 4], [3, 4]];
        let faces = vec![vec![0, 1, 4], vec![1, 2, 4], vec![2, 3, 4], vec![3, 0, 4]];
        let t = Topology::build(5, &edges, &faces).ok().unwrap();
        assert_eq!(t.max_interior_degree(), 4);
        assert_eq!(t.boundary_vertices(), vec![true, true, true, true, false]);
    }
}
