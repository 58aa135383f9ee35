//! # ancf-assembly — the model: many elements, creases, supports, masses and connectors
//!
//! This crate owns the global description of an origami sheet and its assembly into one system
//! that a solver can step:
//!
//! * [`sheet`]: meshing a flat crease pattern (parallelogram facets with rigid stress-free
//!   placements, crease segments) into plates whose crease nodes **share** position and
//!   along-crease gradient — the revolute joint of seed Eq. 14 eliminated exactly in the DOF map;
//! * [`general`]: a sheet of **general quad elements** ([`QuadSheet`]: trapezoids, kites,
//!   triangles split into quads, vertices of any degree) whose nodes are shared by the sector rules
//!   of `docs/general-facets.md`, into the same [`SheetMesh`] the parallelogram mesher produces;
//! * [`Model`]: unknowns, nodes, elements of *any* [`ancf_element::Element`] type, connectors
//!   ([`Connector`]: crease TSDAs, applied moments, a user's own), supports, point masses, gravity,
//!   point forces;
//! * [`System`]: free-DOF numbering, the CSC pattern and scatter maps computed **once**, the constant
//!   mass matrix, and the parallel (rayon) evaluation of the generalized force `Q(q, q̇, t)` and the
//!   tangents `K = −∂Q/∂q`, `C = −∂Q/∂q̇`; energy split, material-point positions, fold angles;
//!   and the elements as the groups by which modified Newton corotates its held factorization
//!   ([`System::corotation`], `solver::corotation`).
//!
//! ## The DOF scheme (design note §6)
//!
//! Every global unknown is a 3-vector ("gvec"); an element slot `k` is a short fixed-size linear
//! combination of them, `E_k = Σ_j c_j · q[g_j]` ([`SlotRef`], at most [`MAX_SLOT_TERMS`] terms).
//! On parallelogram sheets every slot has one term with coefficient ±1, `E_k = ±q[gvec]`, and the
//! assembly does exactly what it did before combinations existed (bit-identical results); on
//! general facets a gradient slot combines the two unknowns of its sector, e.g.
//! `r_ξ = (∂X/∂ξ) r_X + (∂Y/∂ξ) r_Y` inside a facet. Three kinds of gvec:
//!
//! | gvec | meaning | shared by |
//! |---|---|---|
//! | position `r(P)` | position of pattern point P | every element at P |
//! | facet gradient `r_d(f, P)` | derivative along flat direction d in facet f | elements of facet f at P |
//! | crease tangent `t(c, P)` | derivative along crease *segment* c (ray), oriented start → end | the two facets adjacent to c |
//!
//! ```text
//!        facet II (left of t̂)                  A crease node carries r, t, y_a, y_b: 12 DOF.
//!   ┌───────────┬───────────┐                  The edge curve of an element depends only on r
//!   │     y_b ↑ │           │                  and the along-edge gradient of its two edge
//!   │  ───t̂───▶●───────────● crease segment c  nodes, so sharing (r, t) makes the two facets
//!   │     y_a ↑ │           │                  coincide along the whole crease (a hinge line);
//!   └───────────┴───────────┘                  y_a, y_b stay independent: the fold is free.
//!        facet I (right of t̂)
//!
//!   degree-4 Miura vertex V:           t₂                   r + one tangent per crease ray:
//!                              F₂      ↑      F₁            3 + 4·3 = 15 DOF.  Facet F_k's
//!                          t₃ ◀────────V────────▶ t₁        corner uses ±t_k and ±t_{k+1};
//!                              F₃      ↓      F₄            t₁ and t₃ are NOT shared although
//!                                      t₄                   collinear when flat (the line becomes
//!                                                            a zigzag once folded).
//! ```
//!
//! Slot classification (design note §6.2): a gradient slot whose element edge runs *along* crease
//! segment c becomes the crease tangent of (c, P) with coefficient `sign(d·t̂_c)` — so facets whose
//! local axes run against the crease are handled with −1; every other gradient slot is the facet's
//! own gradient along a canonical flat direction (angle in [0°, 180°)), again with ±1. When two
//! elements use the same gvec, their reference values must agree (to 1e-9 of the sheet size for
//! positions, 1e-9 for unit gradients) or the mesh is rejected with
//! [`AssemblyError::InconsistentReference`].
//!
//! The crease TSDA of crease node (c, P) uses the crease tangent as axis and the two facets'
//! transverse gradients, each signed so that `t̂ × y` is the flat sheet normal; facet b is the one
//! left of t̂. The fold angle is then 0 when flat, valley positive and mountain negative (FOLD's
//! `edges_foldAngle`), and its rest value is always computed from the stress-free reference.
//!
//! ## Adding a crease or connector type
//! Implement [`Connector`]: name the gvecs it touches ([`SlotRef`]s, e.g. taken from
//! [`sheet::CreaseNode`]), return `Q` and optionally `K`, `C` on them, and add it with
//! [`Model::add_connector`]. Assembly scatters it into the fixed pattern like an element.
#![warn(missing_docs)]

pub mod connector;
pub mod dof;
pub mod dynamics;
pub mod general;
mod local_map;
pub mod model;
pub mod sheet;
pub mod system;

pub use connector::{
    Connector, ConnectorEnergy, ConnectorError, ConnectorOutput, ConnectorResult, CreaseConnector, RevoluteConnector,
};
pub use dof::{Gvec, GvecKind, SlotRef, MAX_SLOT_TERMS};
pub use dynamics::Assembled;
pub use general::{GeneralMeshError, QuadElement, QuadNode, QuadSheet, SharingOptions};
pub use model::{
    CreaseCoefficient, CreaseSpec, Distribution, FixedValue, Model, ModelElement, Node, PrescribedMotion,
    ScalarHistory, SupportKind, VectorHistory,
};
pub use sheet::{mesh_sheet, CreaseNode, CreaseSegment, FlatFacet, RigidPlacement, SheetMesh};
pub use system::{EnergyReport, Output, System, Workspace};

/// Errors raised while building or evaluating a model.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum AssemblyError {
    /// The mesh or model description is invalid.
    #[error("invalid mesh: {0}")]
    InvalidMesh(String),
    /// A general quad sheet is degenerate or cannot be shared ([`general::QuadSheet::build`]).
    #[error("general sheet: {0}")]
    GeneralMesh(#[from] general::GeneralMeshError),
    /// Two elements give one shared unknown different reference values.
    #[error("inconsistent reference for the {what}: {existing:?} vs {new:?}")]
    InconsistentReference {
        /// Which unknown.
        what: String,
        /// Value already stored.
        existing: [f64; 3],
        /// Value the other element implies.
        new: [f64; 3],
    },
    /// A scalar parameter is out of range.
    #[error("invalid {name} = {value}: {reason}")]
    InvalidParameter {
        /// Name.
        name: &'static str,
        /// Value.
        value: f64,
        /// Requirement.
        reason: &'static str,
    },
    /// An element could not be built.
    #[error("element {element}: {source}")]
    Element {
        /// Element index.
        element: usize,
        /// Cause.
        source: ancf_element::ElementError,
    },
    /// The model has no time-independent potential energy (needed by energy-conserving
    /// integration).
    #[error("no potential energy for energy-conserving integration: {0}")]
    NoPotential(String),
    /// A connector's potential could not be evaluated (e.g. a degenerate crease).
    #[error("connector {connector} (potential): {message}")]
    ConnectorPotential {
        /// Connector index.
        connector: usize,
        /// Cause.
        message: String,
    },
    /// A connector could not be evaluated (e.g. a degenerate crease).
    #[error("connector {connector} at t = {time}: {message}")]
    Connector {
        /// Connector index.
        connector: usize,
        /// Time.
        time: f64,
        /// Cause.
        message: String,
    },
}
