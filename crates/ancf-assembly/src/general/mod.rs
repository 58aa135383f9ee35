//! A sheet of **general quad elements** with shared nodes: any convex quads (trapezoids, kites,
//! triangles split into three quads, vertices of any degree), each mapped bilinearly onto its four
//! stress-free corners, joined by the sharing rules of `docs/general-facets.md` (design note §6
//! extended).
//!
//! The caller lists nodes (flat-pattern label and 3D stress-free position) and elements (four
//! corner nodes counter-clockwise about their facet's normal, and the facet — a planar region that
//! stays one smooth plate). An edge shared by two elements of different facets is a crease; an
//! edge of one element is a free boundary. [`QuadSheet::build`] returns a [`SheetMesh`] — the same
//! description [`crate::mesh_sheet`] produces for parallelogram patterns — so
//! [`crate::Model::from_sheet`] and the crease TSDAs work unchanged.
//!
//! At a node the unknowns are the position `r` and, per *sector* (the elements of one facet
//! between two consecutive rays, rays being the crease and boundary edges leaving the node):
//!
//! ```text
//!   interior of a facet (no ray)        r, r_X, r_Y (facet frame)        slot = J₁ r_X + J₂ r_Y
//!   sector between rays k, k+1          t_k, t_k+1 (one tangent per ray)  slot = [t_k t_k+1][ŝ_k ŝ_k+1]⁻¹ v
//!   sector of exactly 180° (k, k+1)     t_k+1 = −t_k, own transverse y    slot = (ŝ_k·v) t_k + (n̂·v) y
//! ```
//!
//! with `v = ±(X_Q − X_P)/a` the element's straight-coordinate edge vector at the corner in the
//! facet frame. A crease ray's tangent is shared by the two sectors beside it (the hinge); an
//! element edge that *is* a ray gets that ray's tangent alone (one term).

mod creases;
mod geometry;
mod sectors;

use crate::dof::Gvec;
use crate::sheet::{SheetElement, SheetMesh, SheetNode};
use ancf_element::Vec3;

/// A node of a general quad sheet.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QuadNode {
    /// Flat-pattern coordinates (labels, node sets, output; not used by the sharing rules).
    pub flat: [f64; 2],
    /// Stress-free reference position.
    pub reference: Vec3,
}

/// A quad element: corners `[1, 2, 3, 4]` counter-clockwise about its facet's normal (local node
/// 1 at ξ = η = 0, 2 at ξ = a, 3 at (a, b), 4 at η = b), and its facet.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct QuadElement {
    /// Corner nodes.
    pub corners: [usize; 4],
    /// Facet (planar region; elements of one facet share their gradients smoothly).
    pub facet: usize,
}

/// Tolerances of [`QuadSheet::build`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SharingOptions {
    /// Smallest accepted sector angle, and distance from a straight (180°) sector, in radians:
    /// the ray-tangent rule divides by `sin` of the sector angle (default 2°).
    pub min_sector_angle: f64,
    /// Relative geometric tolerance (planarity, collinearity, reference agreement; default 1e-9).
    pub tolerance: f64,
}

impl Default for SharingOptions {
    fn default() -> Self {
        SharingOptions { min_sector_angle: 2f64.to_radians(), tolerance: 1e-9 }
    }
}

/// A degenerate or unsupported general quad mesh.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum GeneralMeshError {
    /// No elements.
    #[error("the sheet has no elements")]
    Empty,
    /// A tolerance of [`SharingOptions`] out of range.
    #[error("sharing options: {0}")]
    InvalidOptions(&'static str),
    /// An element names a node that does not exist, or a node twice.
    #[error("element {element}: corner {corner} is node {node}, which is out of range or repeated")]
    BadCorner {
        /// Element.
        element: usize,
        /// Local corner 0..4.
        corner: usize,
        /// Node index given.
        node: usize,
    },
    /// A node's reference position is not finite.
    #[error("node {node}: non-finite reference position")]
    NonFinite {
        /// Node.
        node: usize,
    },
    /// Zero-area, clockwise or non-convex element.
    #[error("element {element}: {reason}")]
    DegenerateElement {
        /// Element.
        element: usize,
        /// What is wrong.
        reason: String,
    },
    /// A node lies off its facet's plane.
    #[error("facet {facet}: node {node} is {distance:.3e} off the facet plane")]
    NonPlanarFacet {
        /// Facet.
        facet: usize,
        /// Node.
        node: usize,
        /// Distance.
        distance: f64,
    },
    /// More than two elements share an edge.
    #[error("edge ({}, {}) is shared by {count} elements (at most two)", nodes[0], nodes[1])]
    NonManifoldEdge {
        /// End nodes.
        nodes: [usize; 2],
        /// Elements on it.
        count: usize,
    },
    /// A node lies inside another element's edge without being its corner (unmatched sharing).
    #[error("node {node} lies inside edge ({}, {}) without being shared by it", edge[0], edge[1])]
    HangingNode {
        /// Node.
        node: usize,
        /// End nodes of the edge.
        edge: [usize; 2],
    },
    /// The elements around a node do not close up (gap or overlap) or a sector has not 0 or 2 rays.
    #[error("node {node}, facet {facet}: {reason}")]
    UnmatchedSharing {
        /// Node.
        node: usize,
        /// Facet of the sector.
        facet: usize,
        /// What is wrong.
        reason: String,
    },
    /// A sector too close to 0°, 180° (without being straight) or 360°.
    #[error(
        "node {node}, facet {facet}: sector of {angle_degrees:.4}° is a sliver or nearly straight \
         (snap it straight or refine: the ray-tangent rule divides by its sine)"
    )]
    SliverSector {
        /// Node.
        node: usize,
        /// Facet.
        facet: usize,
        /// Sector angle.
        angle_degrees: f64,
    },
    /// A shared unknown receives different reference values.
    #[error("node {node}: inconsistent reference for {what} ({deviation:.3e} apart)")]
    InconsistentReference {
        /// Node.
        node: usize,
        /// Which unknown or slot.
        what: String,
        /// Size of the disagreement.
        deviation: f64,
    },
    /// The two facets of a crease node lie on the same side of it.
    #[error("crease segment {segment}, node {node}: {reason}")]
    Crease {
        /// Segment.
        segment: usize,
        /// Node.
        node: usize,
        /// What is wrong.
        reason: String,
    },
}

/// A sheet of general quad elements under construction.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct QuadSheet {
    /// Nodes.
    pub nodes: Vec<QuadNode>,
    /// Elements.
    pub elements: Vec<QuadElement>,
}

impl QuadSheet {
    /// An empty sheet.
    pub fn new() -> Self {
        Self::default()
    }
    /// Add a node; returns its index.
    pub fn add_node(&mut self, flat: [f64; 2], reference: Vec3) -> usize {
        self.nodes.push(QuadNode { flat, reference });
        self.nodes.len() - 1
    }
    /// Add an element; returns its index.
    pub fn add_element(&mut self, corners: [usize; 4], facet: usize) -> usize {
        self.elements.push(QuadElement { corners, facet });
        self.elements.len() - 1
    }

    /// Share the nodes by the rules of the module docs and build the mesh: unknowns with
    /// reference values, elements with slot maps (combinations of ≤ 2 unknowns) and stress-free
    /// coordinates, crease segments and crease nodes (TSDA sites).
    pub fn build(&self, options: &SharingOptions) -> Result<SheetMesh, GeneralMeshError> {
        let geo = geometry::Geometry::new(self, options)?;
        let segments = creases::Segments::new(&geo)?;
        let mut gvecs: Vec<Gvec> = Vec::new();
        let mut slots = vec![[crate::SlotRef::plain(0); 12]; self.elements.len()];
        let mut nodes = Vec::with_capacity(self.nodes.len());
        let mut rays = Vec::new();
        for p in 0..self.nodes.len() {
            let position = sectors::share_node(&geo, &segments, p, &mut gvecs, &mut slots, &mut rays)?;
            let n = &self.nodes[p];
            nodes.push(SheetNode { flat: n.flat, reference: n.reference, position });
        }
        let elements = self
            .elements
            .iter()
            .enumerate()
            .map(|(e, el)| {
                let [a, b] = geo.sizes[e];
                let reference = slots[e].map(|s| s.reference_value(&gvecs));
                SheetElement { facet: el.facet, a, b, nodes: el.corners, slots: slots[e], reference }
            })
            .collect();
        let crease_nodes = segments.crease_nodes(&geo, &rays)?;
        Ok(SheetMesh { gvecs, nodes, elements, crease_nodes, segments: segments.flat_segments(self) })
    }
}
