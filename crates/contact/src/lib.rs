//! # contact — ground contact and self-contact of the sheet, as assembly connectors
//!
//! This crate owns what the seed leaves out when a sheet meets the ground or itself (issue 15):
//!
//! * [`law`]: the smooth penalty normal pressure with damping and the regularised Coulomb
//!   friction, per unit area (`docs/contact.md` gives the formulation and why);
//! * [`points`]: contact point sets — points moving linearly with a few slots, each with an area
//!   and a contact radius (a plate's Gauss points; a rigid body's surface points fit the same
//!   form);
//! * [`ground`]: [`GroundContact`], one [`ancf_assembly::Connector`] per point set against a
//!   rigid plane, with exact tangents `K = −∂Q/∂e`, `C = −∂Q/∂ė` and the penalty potential for
//!   energy-conserving integration;
//! * [`self_contact`]: [`SelfContact`], point–surface contact between two plates (closest-point
//!   projection, signed gap with side memory, crease neighbourhood excluded, exact tangent
//!   through the implicit projection);
//! * [`sheet`]: the sheet's plates as contact surfaces ([`PlateSurface`]), [`add_ground_contact`]
//!   and [`add_self_contact`] (all pairs, at most [`MAX_SELF_CONTACT_PLATES`] plates).
//!
//! Everything here is a connector on the fixed pattern of [`ancf_assembly::System`]: a model
//! without contact connectors assembles exactly what it did before.
#![warn(missing_docs)]

pub mod ground;
pub mod law;
pub mod points;
pub mod self_contact;
pub mod sheet;

#[cfg(test)]
mod fd;

pub use ground::{GroundContact, Plane};
pub use law::{Friction, NormalLaw, Penalty};
pub use points::PointSet;
pub use self_contact::SelfContact;
pub use sheet::{
    add_ground_contact, add_self_contact, default_exclusion_radius, AddError, GroundSpec, PlateSurface,
    SelfContactSpec, MAX_SELF_CONTACT_PLATES,
};

/// Errors of contact parameters and point sets.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum ContactError {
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
    /// Inconsistent sizes of a point set.
    #[error("point set: {0}")]
    Shape(String),
}
