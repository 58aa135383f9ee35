//! Global unknowns ("gvecs": 3-vectors) and the map from element slots to them.

use ancf_element::Vec3;

/// Index of a global 3-vector unknown.
pub type GvecId = usize;

/// An element (or connector) slot's link to a global unknown: `E_k = coeff · q[gvec]`.
///
/// The coefficient is ±1 for plates meshed with unit reference gradients (design note §6.2–6.3):
/// −1 where the element's local axis runs against the crease's orientation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SlotRef {
    /// Global unknown.
    pub gvec: GvecId,
    /// Linear coefficient.
    pub coeff: f64,
}

impl SlotRef {
    /// `E = q[gvec]`.
    pub fn plain(gvec: GvecId) -> Self {
        SlotRef { gvec, coeff: 1.0 }
    }
}

/// What a global unknown is.
#[derive(Clone, Debug, PartialEq)]
pub enum GvecKind {
    /// Position `r` of a node (shared by every element touching it).
    Position,
    /// Gradient of facet `facet` along the flat in-plane unit direction `flat_direction`
    /// (canonical: angle in [0°, 180°)), shared by the elements of that facet at the node.
    FacetGradient {
        /// Facet index.
        facet: usize,
        /// Flat-pattern unit direction.
        flat_direction: [f64; 2],
    },
    /// Derivative along crease segment `segment` with respect to reference arc length, oriented
    /// from the segment's start to its end; shared by the two facets adjacent to the segment.
    CreaseTangent {
        /// Crease segment index.
        segment: usize,
    },
    /// An unknown added by a user's element or connector.
    Other,
}

/// One global 3-vector unknown with its stress-free reference value.
#[derive(Clone, Debug, PartialEq)]
pub struct Gvec {
    /// What it is.
    pub kind: GvecKind,
    /// Node it belongs to (all gvecs of a clamped node are fixed).
    pub node: Option<usize>,
    /// Reference (stress-free) value.
    pub reference: Vec3,
}
