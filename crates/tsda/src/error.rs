//! The single error type of the crate.

use thiserror::Error;

/// Which of the two facets of a crease a quantity belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Facet {
    /// Facet I, transverse gradient `y_a`.
    A,
    /// Facet II, transverse gradient `y_b`.
    B,
}

/// Errors returned where a TSDA quantity is undefined.
///
/// No function of this crate panics on degenerate input; it returns one of these instead.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Error)]
#[non_exhaustive]
pub enum TsdaError {
    /// An input vector has a NaN or infinite component.
    #[error("non-finite input")]
    NonFiniteInput,
    /// The crease tangent `r_x` is (numerically) zero, so `t̂ = r_x/|r_x|` is undefined.
    #[error("crease tangent r_x is zero")]
    ZeroCreaseTangent,
    /// The transverse gradient of a facet is (numerically) parallel to the crease
    /// (or zero), so its component perpendicular to the crease — and the fold angle — is undefined.
    #[error("transverse gradient of facet {facet:?} is parallel to the crease tangent")]
    TransverseParallelToCrease {
        /// The offending facet.
        facet: Facet,
    },
    /// The nodal gradients `r_x`, `r_y` are (numerically) parallel or zero, so the
    /// Gram–Schmidt triad / unit normal is undefined.
    #[error("nodal gradients r_x and r_y are parallel or zero; triad undefined")]
    DegenerateTriad,
    /// The revolute axis has zero length.
    #[error("revolute axis is zero")]
    ZeroAxis,
    /// The signed revolute angle `2 atan2(q_v·ĥ, q_w)` is undefined (`q_v·ĥ = q_w = 0`:
    /// a half-turn about an axis perpendicular to the revolute axis).
    #[error("revolute angle undefined (half-turn about an axis perpendicular to the revolute axis)")]
    RevoluteAngleUndefined,
    /// An actuation table is empty, unsorted or has non-finite entries.
    #[error("invalid actuation table at entry {index}: {reason}")]
    InvalidActuationTable {
        /// Index of the offending entry.
        index: usize,
        /// What is wrong with it.
        reason: &'static str,
    },
}
