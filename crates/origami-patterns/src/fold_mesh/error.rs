//! What can stop a FOLD frame from being meshed: a whole-frame problem ([`FoldMeshError`], naming
//! `pattern.file`) or one face's ([`FaceProblem`], inside [`FoldMeshError::Face`] with the face index).

use super::{MAX_ELEMENT_ASPECT, MIN_CORNER_ANGLE_DEG};

/// Why a frame could not be meshed. Every message starts with `pattern.file = "…"` and names the
/// face, edge or vertex concerned.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum FoldMeshError {
    /// `element_size` is zero, negative or not finite.
    #[error("pattern.file = {file:?}: element_size = {value}: must be finite and positive")]
    ElementSize {
        /// The file as named in the scene.
        file: String,
        /// The value given.
        value: f64,
    },
    /// The reference positions do not match the frame's vertices.
    #[error("pattern.file = {file:?}: {given} reference positions for {vertices} vertices")]
    PositionCount {
        /// The file as named in the scene.
        file: String,
        /// Positions passed.
        given: usize,
        /// Vertices of the frame.
        vertices: usize,
    },
    /// A reference position is NaN or infinite.
    #[error("pattern.file = {file:?}: vertex {vertex}: reference position {position:?} is not finite")]
    NonFinite {
        /// The file as named in the scene.
        file: String,
        /// The vertex.
        vertex: usize,
        /// Its position.
        position: [f64; 3],
    },
    /// One face cannot be meshed.
    #[error("pattern.file = {file:?}: face {face} (vertices {vertices:?}): {problem}")]
    Face {
        /// The file as named in the scene.
        file: String,
        /// The face (index into `faces_vertices`).
        face: usize,
        /// Its vertices.
        vertices: Vec<usize>,
        /// What is wrong with it.
        problem: FaceProblem,
    },
    /// More than two faces run along one edge: not a sheet.
    #[error("pattern.file = {file:?}: edge {edge}: {faces} faces meet along it; a sheet's edge has one or two")]
    NonManifoldEdge {
        /// The file as named in the scene.
        file: String,
        /// The edge (index into the frame's edges).
        edge: usize,
        /// How many faces run along it.
        faces: usize,
    },
    /// The element size asks for more nodes than this mesher builds.
    #[error(
        "pattern.file = {file:?}: element_size = {element_size} needs about {nodes:.3e} nodes (limit {limit}); \
         use a larger element_size"
    )]
    TooManyNodes {
        /// The file as named in the scene.
        file: String,
        /// The element size given.
        element_size: f64,
        /// Estimated node count.
        nodes: f64,
        /// [`super::MAX_NODES`].
        limit: usize,
    },
    /// `reference = "flat"`: a vertex is too far from the sheet's best-fit plane.
    #[error(
        "pattern.file = {file:?}: not flat: vertex {vertex} is {distance:.3e} from the sheet's best-fit plane, \
         above 1e-4 × the sheet diagonal = {limit:.3e}"
    )]
    NotFlat {
        /// The file as named in the scene.
        file: String,
        /// The farthest vertex.
        vertex: usize,
        /// Its distance.
        distance: f64,
        /// The tolerance.
        limit: f64,
    },
    /// `reference = "fold-angles"`: the faces folded by `edges_foldAngle` do not close up — two
    /// faces place a vertex apart, or an edge the spanning tree did not cross joins its faces at
    /// another angle than its own.
    #[error("pattern.file = {file:?}: {}", open_text(*vertex, *faces, *edge, *gap, *limit))]
    FoldAnglesOpen {
        /// The file as named in the scene.
        file: String,
        /// The vertex placed apart.
        vertex: usize,
        /// The two faces that place it (with `edge`: the face the spanning tree placed, and the
        /// face across `edge` that holds the vertex).
        faces: [usize; 2],
        /// The edge (not crossed by the spanning tree) joining them, if the gap is across one.
        edge: Option<usize>,
        /// Distance between the two placements (file units).
        gap: f64,
        /// The tolerance (file units).
        limit: f64,
    },
    /// `rigid_fold`: the driving crease or its angle cannot drive a rigid folding.
    #[error("pattern.file = {file:?}: rigid_fold: edge {edge} {reason}")]
    RigidFoldDriver {
        /// The file as named in the scene.
        file: String,
        /// The driver edge (frame index).
        edge: usize,
        /// What is wrong.
        reason: String,
    },
    /// `rigid_fold`: more unknown fold angles than the dense kinematics solve takes.
    #[error(
        "pattern.file = {file:?}: rigid_fold: {creases} M/V creases in vertex loops, more than the {limit} the \
         dense kinematics solve takes"
    )]
    RigidFoldTooLarge {
        /// The file as named in the scene.
        file: String,
        /// Unknown fold angles.
        creases: usize,
        /// [`super::MAX_RIGID_FOLD_CREASES`].
        limit: usize,
    },
    /// `rigid_fold`: no rigid folding reaches the driver's angle: a vertex loop stays open.
    #[error(
        "pattern.file = {file:?}: rigid_fold: not rigidly foldable: the faces around vertex {vertex} do not close \
         (residual {residual:.3e} rad) with the driver at {tried:.4}° (closed up to {reached:.4}°); a rigid folding \
         keeps every face plane, so this pattern must bend its faces to fold (or its assignments admit no folding)"
    )]
    NotRigidlyFoldable {
        /// The file as named in the scene.
        file: String,
        /// The vertex whose loop is furthest from closing.
        vertex: usize,
        /// Its closure residual |r_v| (radians).
        residual: f64,
        /// The last driver angle that closed (degrees).
        reached: f64,
        /// The driver angle that did not (degrees).
        tried: f64,
    },
    /// `rigid_fold`: the rigid folding the driver reaches folds a crease against its assignment.
    #[error(
        "pattern.file = {file:?}: rigid_fold: not rigidly foldable with these assignments: edge {edge} (vertices \
         {}–{}) folds {angle:.4}° against its assignment with the driver at {at:.4}° (valley +, mountain −)",
        vertices[0],
        vertices[1]
    )]
    RigidFoldSign {
        /// The file as named in the scene.
        file: String,
        /// The crease (frame index).
        edge: usize,
        /// Its two vertices.
        vertices: [usize; 2],
        /// Its fold angle (degrees).
        angle: f64,
        /// The driver angle (degrees).
        at: f64,
    },
    /// `reference = "flat"`: the vertices do not span a plane (all on a line).
    #[error("pattern.file = {file:?}: the vertices do not span a plane")]
    NoPlane {
        /// The file as named in the scene.
        file: String,
    },
}

fn open_text(vertex: usize, faces: [usize; 2], edge: Option<usize>, gap: f64, limit: f64) -> String {
    let how = match edge {
        None => format!("faces {} and {} place it {gap:.3e} apart", faces[0], faces[1]),
        Some(e) => format!(
            "face {} turned from face {} about edge {e} by its fold angle puts it {gap:.3e} from where the \
             faces around the loop do",
            faces[1], faces[0]
        ),
    };
    format!(
        "the fold angles do not close at vertex {vertex}: {how}, above 1e-6 × the sheet diagonal = {limit:.3e} \
         (edges_foldAngle must describe one rigid folded state)"
    )
}

/// What is wrong with one face (see [`FoldMeshError::Face`]).
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum FaceProblem {
    /// More corners than [`super::MAX_FACE_CORNERS`] (ear clipping is cubic in them).
    #[error("{corners} corners, more than the {limit} this mesher splits")]
    TooManyCorners {
        /// Corners of the face.
        corners: usize,
        /// The limit.
        limit: usize,
    },
    /// Coordinates so large that the face's size overflows.
    #[error("coordinates too large: the face's diagonal overflows")]
    Overflow,
    /// Two consecutive vertices coincide (a repeated vertex or a zero-length edge).
    #[error(
        "degenerate: side {side} (vertex {from} → {to}) has length {length:.3e}, \
         at most 1e-9 × the face diagonal = {limit:.3e}"
    )]
    ZeroLengthSide {
        /// The side (joins corners `side` and `side + 1`).
        side: usize,
        /// Its first vertex.
        from: usize,
        /// Its second vertex.
        to: usize,
        /// Its length.
        length: f64,
        /// The tolerance.
        limit: f64,
    },
    /// All vertices on one line.
    #[error("degenerate: its vertices are collinear (zero area)")]
    Collinear,
    /// Area (next to) zero.
    #[error("degenerate: area {area:.3e}, at most 1e-9 × the face diagonal² = {limit:.3e}")]
    ZeroArea {
        /// Area.
        area: f64,
        /// The tolerance.
        limit: f64,
    },
    /// The face is not flat.
    #[error(
        "non-planar: vertex {vertex} is {distance:.3e} from the face's best-fit plane, \
         above 1e-4 × the face diagonal = {limit:.3e}"
    )]
    NonPlanar {
        /// The farthest vertex.
        vertex: usize,
        /// Its distance.
        distance: f64,
        /// The tolerance.
        limit: f64,
    },
    /// Two sides of the boundary cross, touch or overlap.
    #[error(
        "self-intersecting boundary (a face with a hole, a pinch or a twisted outline): \
         side {side_a} and side {side_b} meet"
    )]
    SelfIntersecting {
        /// One side (joins corners `side_a` and `side_a + 1`).
        side_a: usize,
        /// The other.
        side_b: usize,
    },
    /// The ear clipper found no ear (only for boundaries too noisy to be simple within tolerance).
    #[error("cannot be triangulated: no ear left with {remaining} corners")]
    NoEar {
        /// Corners left.
        remaining: usize,
    },
    /// A quad of the face's split has a corner angle outside the allowed range.
    #[error(
        "sliver: quad {quad} of its split has a {angle:.2}° corner (allowed {MIN_CORNER_ANGLE_DEG}° to {}°: \
         the element's Jacobian and the crease coefficients scale with sin of the corner angle)",
        180.0 - MIN_CORNER_ANGLE_DEG
    )]
    CornerAngle {
        /// The quad within the face's split (0-based, in split order).
        quad: usize,
        /// The corner angle in degrees.
        angle: f64,
    },
    /// Tied division counts give elements too long for their width.
    #[error(
        "sliver: quad {quad} of its split gives elements of aspect {aspect:.1} (longest/shortest element side; \
         limit {MAX_ELEMENT_ASPECT}): its short sides carry the division count of the longest side tied to them"
    )]
    Aspect {
        /// The quad within the face's split.
        quad: usize,
        /// Longest over shortest element side in it.
        aspect: f64,
    },
}
