//! # Meshing any face: a validated FOLD frame → a structured quad mesh (issue 12, item 2)
//!
//! [`mesh_frame`] takes a [`Frame`] and one 3D reference position per FOLD vertex (already in its
//! stress-free planar reference: [`flat_reference`] projects the sheet onto its best-fit plane,
//! [`folded_reference`] each face onto its own plane, [`fold_angle_reference`] folds the flat sheet
//! rigidly by `edges_foldAngle`, [`rigid_fold_reference`] by the fold angles of a rigid-folding
//! kinematics solve driven by one crease) and returns a [`FoldMesh`]: nodes with their
//! provenance, quads with their face, the nodes along every FOLD edge side by side, and the scene's
//! node sets. It is pure geometry: no DOF, element or crease connector is built here.
//!
//! ## Face splitting
//! * A **convex quad** (every corner ≤ 175°) stays one quad, gridded n × m.
//! * A **triangle** → 3 quads and a **convex n-gon** (n ≥ 5) → n quads: quad k joins corner k, the
//!   midpoint of side k, the face's area centroid and the midpoint of side k − 1.
//! * Any other face (a reflex corner, or a corner within 5° of straight, where a split quad would
//!   have a near-180° corner) is **ear-clipped** first, the ear with the largest smallest angle cut
//!   each time; the new diagonals belong to the face (no crease, like J edges: their nodes are
//!   face nodes) and each triangle → 3 quads.
//!
//! Rejected, with [`FoldMeshError::Face`] naming `pattern.file`, the face and why ([`FaceProblem`]):
//! degenerate faces (a side ≤ 1e-9 × the face diagonal, collinear vertices, area ≤ 1e-9 × diagonal²);
//! non-planar faces (a vertex farther than 1e-4 × the face diagonal from the best-fit plane);
//! self-intersecting boundaries (two sides crossing, touching or folding back: FOLD has no holes,
//! so a "hole" can only be drawn as a pinched or crossing outline); slivers — a quad of the split
//! with a corner below [`MIN_CORNER_ANGLE_DEG`] = 5° or above 175° (the element's corner Jacobian
//! and the general-facet sector coefficients `[ŝ_k ŝ_k+1]⁻¹` scale with sin of it: 5° is a factor
//! 11.5, the design note's "treat within ~10° as collinear" starts there), or whose elements after
//! tying would be longer than [`MAX_ELEMENT_ASPECT`] = 20 times their width (longest over shortest
//! element side along the quad's sides: a thin plate element that stretched is badly conditioned
//! in bending). The ten reference files stay inside both limits at element size diagonal / 20: their
//! smallest corner is 11.25° (the cranes), their largest element aspect 14.2. Edges with more than two faces are rejected ([`FoldMeshError::NonManifoldEdge`]).
//!
//! ## Division counts: the tying rule
//! Every *line* — a FOLD edge, or a diagonal of an ear clipping — gets one division count N, and its
//! nodes are created once, evenly spaced, and shared by every face along it (so both sides of an edge
//! agree by construction). Each line asks for `ceil(length / element_size)` (at least 1). A split ties
//! lines so that every quad of it is an n × m grid whose opposite sides have equal counts:
//! * **quad face**: sides 0 ~ 2 and 1 ~ 3.
//! * **centroid split** of a polygon with sides L₀ … L_{n−1} (indices mod n): every side is halved at its midpoint,
//!   so N(L_k) is even and each half has N/2. Spoke S_k (centroid → midpoint of L_k) is a side of
//!   quads k and k + 1; in quad k it is opposite the half of L_k₋₁, in quad k + 1 opposite the half
//!   of L_k₊₁. So N(S_k) = N(L_k₋₁)/2 = N(L_k₊₁)/2: **L_k₋₁ ~ L_k₊₁**, and the spoke's own request
//!   `ceil(|S_k| / element_size)` asks 2× that of the group. For odd n (triangles, pentagons) the
//!   steps of 2 reach every side — all sides of the face share one even count; for even n (hexagons,
//!   …) the even-numbered and the odd-numbered sides form two groups.
//!
//! A union–find over lines merges the ties of all faces (transitively across the sheet); each group
//! takes the largest request of its members, rounded up to even if any member is halved by a centroid
//! split. Quad k of a split is then (N(L_k)/2) × (N(L_k₊₁)/2), conforming with its neighbours along
//! halves and spokes, and every face conforms with its neighbours along the shared lines. Each patch
//! is the bilinear image of a uniform grid, so the elements tile the faces exactly.
//!
//! ## Nodes, cuts and sets
//! A node's [`NodeOrigin`] is the FOLD vertex it sits on, the FOLD edge (with its assignment and
//! position along the edge) or the face whose interior (diagonals and spokes included) holds it.
//! **C edges** (cuts) are free edges on both sides: each face along a C edge gets its own copy of the
//! edge's inner nodes. At a vertex with a C edge the faces around it are grouped by the edges other
//! than C that join them there; each group gets its own copy of the vertex node. So a slit's tip
//! inside the sheet (faces still joined around it) keeps one node, while a slit's end on the border,
//! or a vertex where a cut separates the sheet, gets one node per side. Vertices without a C edge
//! always keep a single node.
//!
//! Sets (sorted node indices; present for every index, empty when nothing is meshed there):
//! `vertex-<i>` (all copies), `edge-<i>` (every node on FOLD edge i on every side, end vertices
//! included), `face-<i>` (every node of face i's quads), `boundary` (B and C edges), `creases`
//! (M, V, F, U), `mountains`, `valleys`. J edges are shared like creases but are in no crease set.

mod build;
mod divisions;
mod ear_clip;
mod error;
mod geometry;
mod kinematics;
mod reference;
mod rigid_fold;
mod split;
#[cfg(test)]
mod tests;

pub use error::{FaceProblem, FoldMeshError};
pub use kinematics::{
    rigid_fold_angles, rigid_fold_reference, RigidFoldDriver, CLOSURE_RESIDUAL, MAX_RIGID_FOLD_CREASES, MAX_STEP_DEG,
    MIN_STEP_DEG, SIGN_TOLERANCE,
};
pub use reference::{flat_reference, folded_reference};
pub use rigid_fold::{
    edge_fold_angle, fold_angle_reference, fold_by_angles, Placement, RigidFolding, CLOSURE_TOLERANCE,
};

use build::Builder;
use fold_format::{Assignment, Frame};
use split::{plan_face, FacePlan};
use std::collections::BTreeMap;
use std::ops::Range;

/// Smallest corner angle (degrees) of a quad of a face's split; the largest is 180° minus it.
pub const MIN_CORNER_ANGLE_DEG: f64 = 5.0;
/// Largest ratio of the longest to the shortest element side along a split quad's sides.
pub const MAX_ELEMENT_ASPECT: f64 = 20.0;
/// Non-planarity allowed, relative to the face's bounding-box diagonal.
pub const PLANARITY_TOLERANCE: f64 = 1e-4;
/// Lengths and areas below this times the face diagonal (squared) are zero.
pub const DEGENERATE_TOLERANCE: f64 = 1e-9;
/// Most nodes a mesh may have.
pub const MAX_NODES: usize = 5_000_000;
/// Most corners a face may have.
pub const MAX_FACE_CORNERS: usize = 1000;

/// Where a node sits in the FOLD pattern.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NodeOrigin {
    /// On FOLD vertex `i`.
    Vertex(usize),
    /// Inside FOLD edge `edge`, `index` divisions from its first vertex.
    Edge {
        /// The edge.
        edge: usize,
        /// Its assignment.
        assignment: Assignment,
        /// Divisions from `edges_vertices[edge][0]` (1 … N − 1).
        index: usize,
    },
    /// Inside face `f` (also on its ear-clipping diagonals and centroid spokes).
    Face(usize),
}

/// A mesh node: reference position and provenance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeshNode {
    /// Reference position (3D).
    pub position: [f64; 3],
    /// Where it sits in the pattern.
    pub origin: NodeOrigin,
}

/// A quad element: four nodes counter-clockwise about its face's normal, and the face.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MeshQuad {
    /// Corner nodes, counter-clockwise in the face's orientation.
    pub nodes: [usize; 4],
    /// The FOLD face it belongs to.
    pub face: usize,
}

/// One FOLD edge as meshed.
#[derive(Clone, Debug, PartialEq)]
pub struct EdgeMesh {
    /// Its assignment.
    pub assignment: Assignment,
    /// Division count N.
    pub divisions: usize,
    /// One entry per face along it (FOLD topology order): that face and the N + 1 nodes it has on
    /// the edge, from `edges_vertices[e][0]` to `[1]`. Equal lists unless the edge is C (a cut).
    pub sides: Vec<EdgeSide>,
}

/// The nodes one face has along an edge.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct EdgeSide {
    /// The face.
    pub face: usize,
    /// Nodes in the edge's direction.
    pub nodes: Vec<usize>,
}

impl EdgeSide {
    /// The mesh edges (node pairs) along the FOLD edge, in order.
    pub fn mesh_edges(&self) -> Vec<[usize; 2]> {
        self.nodes.windows(2).map(|w| [w[0], w[1]]).collect()
    }
}

/// How a face was split.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FaceSplit {
    /// A convex quad, one n × m grid.
    Quad,
    /// A triangle or convex polygon with `sides` sides, split at its centroid into that many quads.
    Centroid {
        /// Sides of the face.
        sides: usize,
    },
    /// Ear-clipped into `triangles` triangles, each split into 3 quads.
    EarClipped {
        /// Triangles.
        triangles: usize,
    },
}

/// One face as meshed.
#[derive(Clone, Debug, PartialEq)]
pub struct FaceMesh {
    /// How it was split.
    pub split: FaceSplit,
    /// Unit normal along its counter-clockwise order.
    pub normal: [f64; 3],
    /// Its quads (a range of [`FoldMesh::quads`]).
    pub quads: Range<usize>,
}

/// A meshed FOLD frame.
#[derive(Clone, Debug, PartialEq)]
pub struct FoldMesh {
    /// Nodes.
    pub nodes: Vec<MeshNode>,
    /// Quads.
    pub quads: Vec<MeshQuad>,
    /// Per FOLD edge.
    pub edges: Vec<EdgeMesh>,
    /// Per FOLD face.
    pub faces: Vec<FaceMesh>,
    /// Named node sets (see the module docs).
    pub sets: BTreeMap<String, Vec<usize>>,
}

impl FoldMesh {
    /// Nodes of a named set.
    pub fn set(&self, name: &str) -> Option<&[usize]> {
        self.sets.get(name).map(Vec::as_slice)
    }
}

/// Mesh `frame` with reference positions `positions` (one per FOLD vertex) so that every FOLD edge
/// has at least `ceil(length / element_size)` divisions. `file` is the scene's `pattern.file`, for
/// messages.
pub fn mesh_frame(
    frame: &Frame,
    positions: &[[f64; 3]],
    element_size: f64,
    file: &str,
) -> Result<FoldMesh, FoldMeshError> {
    check_inputs(frame, positions, element_size, file)?;
    let topology = frame.topology();
    let mut plans = Vec::with_capacity(frame.faces().len());
    for (f, face) in frame.faces().iter().enumerate() {
        if face.len() > MAX_FACE_CORNERS {
            let problem = FaceProblem::TooManyCorners { corners: face.len(), limit: MAX_FACE_CORNERS };
            return Err(face_error(frame, file, f, problem));
        }
        let plan = plan_face(face, topology.face_edges(f), frame.edges(), positions);
        plans.push(plan.map_err(|problem| face_error(frame, file, f, problem))?);
    }
    let mut ends: Vec<[usize; 2]> = frame.edges().iter().map(|e| e.vertices).collect();
    let mut bases = Vec::with_capacity(plans.len());
    for plan in &plans {
        bases.push(ends.len());
        ends.extend_from_slice(&plan.diagonals);
    }
    let lengths: Vec<f64> = ends.iter().map(|&[a, b]| geometry::distance(positions[a], positions[b])).collect();
    let too_many =
        |nodes: f64| FoldMeshError::TooManyNodes { file: file.into(), element_size, nodes, limit: MAX_NODES };
    let counts =
        divisions::division_counts(&lengths, &plans, &bases, element_size).ok_or_else(|| too_many(f64::INFINITY))?;
    let estimate = node_estimate(&plans, &bases, &counts);
    if estimate > MAX_NODES as f64 {
        return Err(too_many(estimate));
    }
    check_aspects(frame, file, &plans, &bases, &counts, &lengths)?;
    let mut builder = Builder::new(frame, positions, &counts, &ends);
    let mut faces = Vec::with_capacity(plans.len());
    for (f, plan) in plans.iter().enumerate() {
        let first = builder.quads.len();
        builder.face(f, plan, bases[f]);
        faces.push(FaceMesh { split: plan.split, normal: plan.normal, quads: first..builder.quads.len() });
    }
    let edges = edge_meshes(frame, &counts, &mut builder);
    let sets = node_sets(frame, &builder, &edges, &faces);
    Ok(FoldMesh { nodes: builder.nodes, quads: builder.quads, edges, faces, sets })
}

fn face_error(frame: &Frame, file: &str, face: usize, problem: FaceProblem) -> FoldMeshError {
    FoldMeshError::Face { file: file.into(), face, vertices: frame.faces()[face].clone(), problem }
}

fn check_inputs(frame: &Frame, positions: &[[f64; 3]], element_size: f64, file: &str) -> Result<(), FoldMeshError> {
    if !(element_size.is_finite() && element_size > 0.0) {
        return Err(FoldMeshError::ElementSize { file: file.into(), value: element_size });
    }
    if positions.len() != frame.vertices().len() {
        let (given, vertices) = (positions.len(), frame.vertices().len());
        return Err(FoldMeshError::PositionCount { file: file.into(), given, vertices });
    }
    if let Some(vertex) = positions.iter().position(|p| !p.iter().all(|x| x.is_finite())) {
        return Err(FoldMeshError::NonFinite { file: file.into(), vertex, position: positions[vertex] });
    }
    for e in 0..frame.edges().len() {
        let faces = frame.topology().edge_faces(e).len();
        if faces > 2 {
            return Err(FoldMeshError::NonManifoldEdge { file: file.into(), edge: e, faces });
        }
    }
    Ok(())
}

/// The (n, m) division counts and the four side lengths of every quad of a polygon's split.
fn patch_shapes(poly: &split::Polygon, base: usize, counts: &[usize], lengths: &[f64]) -> Vec<([f64; 4], [usize; 2])> {
    let n = poly.sides.len();
    let line = |k: usize| divisions::line_index(poly.sides[k % n].line, base);
    if poly.centroid.is_none() {
        let len = [0, 1, 2, 3].map(|k| lengths[line(k)]);
        return vec![(len, [counts[line(0)], counts[line(1)]])];
    }
    (0..n)
        .map(|k| {
            let prev = (k + n - 1) % n;
            let len =
                [0.5 * lengths[line(k)], poly.spoke_lengths[k], poly.spoke_lengths[prev], 0.5 * lengths[line(prev)]];
            (len, [counts[line(k)] / 2, counts[line(k + 1)] / 2])
        })
        .collect()
}

fn node_estimate(plans: &[FacePlan], bases: &[usize], counts: &[usize]) -> f64 {
    let lengths = vec![0.0; counts.len()];
    let mut total = 0.0;
    for (plan, &base) in plans.iter().zip(bases) {
        for poly in &plan.polygons {
            for (_, [n, m]) in patch_shapes(poly, base, counts, &lengths) {
                total += (n as f64 + 1.0) * (m as f64 + 1.0);
            }
        }
    }
    total
}

fn check_aspects(
    frame: &Frame,
    file: &str,
    plans: &[FacePlan],
    bases: &[usize],
    counts: &[usize],
    lengths: &[f64],
) -> Result<(), FoldMeshError> {
    for (f, (plan, &base)) in plans.iter().zip(bases).enumerate() {
        let shapes = plan.polygons.iter().flat_map(|p| patch_shapes(p, base, counts, lengths));
        for (quad, (len, [n, m])) in shapes.enumerate() {
            let sizes = [len[0] / n as f64, len[1] / m as f64, len[2] / n as f64, len[3] / m as f64];
            let aspect =
                sizes.iter().fold(0.0, |a: f64, &b| a.max(b)) / sizes.iter().fold(f64::INFINITY, |a, &b| a.min(b));
            if aspect > MAX_ELEMENT_ASPECT {
                return Err(face_error(frame, file, f, FaceProblem::Aspect { quad, aspect }));
            }
        }
    }
    Ok(())
}

/// The nodes of every FOLD edge on every face along it.
fn edge_meshes(frame: &Frame, counts: &[usize], builder: &mut Builder) -> Vec<EdgeMesh> {
    (0..frame.edges().len())
        .map(|e| {
            let sides = frame
                .topology()
                .edge_faces(e)
                .iter()
                .map(|ef| EdgeSide { face: ef.face, nodes: builder.line(e, ef.face) })
                .collect();
            EdgeMesh { assignment: frame.edges()[e].assignment, divisions: counts[e], sides }
        })
        .collect()
}

fn node_sets(frame: &Frame, builder: &Builder, edges: &[EdgeMesh], faces: &[FaceMesh]) -> BTreeMap<String, Vec<usize>> {
    let mut sets: BTreeMap<String, Vec<usize>> = BTreeMap::new();
    for v in 0..frame.vertices().len() {
        sets.insert(format!("vertex-{v}"), Vec::new());
    }
    for (n, node) in builder.nodes.iter().enumerate() {
        if let NodeOrigin::Vertex(v) = node.origin {
            sets.entry(format!("vertex-{v}")).or_default().push(n);
        }
    }
    for name in ["boundary", "creases", "mountains", "valleys"] {
        sets.insert(name.into(), Vec::new());
    }
    for (e, edge) in edges.iter().enumerate() {
        let nodes: Vec<usize> = edge.sides.iter().flat_map(|s| s.nodes.iter().copied()).collect();
        let a = edge.assignment;
        let named = [
            (a.is_free_edge(), "boundary"),
            (a.is_crease(), "creases"),
            (a == Assignment::Mountain, "mountains"),
            (a == Assignment::Valley, "valleys"),
        ];
        for (_, name) in named.iter().filter(|(on, _)| *on) {
            sets.entry((*name).into()).or_default().extend_from_slice(&nodes);
        }
        sets.insert(format!("edge-{e}"), nodes);
    }
    for (f, face) in faces.iter().enumerate() {
        let nodes = builder.quads[face.quads.clone()].iter().flat_map(|q| q.nodes).collect();
        sets.insert(format!("face-{f}"), nodes);
    }
    for nodes in sets.values_mut() {
        nodes.sort_unstable();
        nodes.dedup();
    }
    sets
}
