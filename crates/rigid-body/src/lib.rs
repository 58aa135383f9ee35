//! # rigid-body — rigid bodies in natural coordinates for ancf-origami
//!
//! This crate owns the rigid body as the assembly sees it — an [`ancf_element::Element`] with a
//! constant mass matrix — and its joints to a sheet or to ground:
//!
//! * [`inertia`]: mass properties of a box, cylinder or sphere (density or mass) or a given
//!   tensor, checked (the second moment must be positive definite);
//! * [`body`]: [`RigidBody`], slots `(p, u₁, u₂, u₃)` (a body point and three axes, 12 DOF),
//!   the constant mass matrix, the rigidity penalty on the six conditions `uᵢ·uⱼ = δᵢⱼ` with its
//!   analytic force and tangent, pose, rigidity error, kinetic energy and angular momentum;
//! * [`surface`]: triangulated shape surfaces (frames);
//! * [`samples`]: surface sample points with areas (ground contact of body shapes);
//! * [`weld`]: [`Weld`], the penalty connector tying the axes to a node's material frame;
//! * [`attach`]: [`add_body`] places a body in a [`ancf_assembly::Model`] — free, on a ball
//!   joint to ground, on a ball joint at a node (exact: the point is the node's unknown) or
//!   welded — and [`PlacedBody`] answers pose queries from a state.
//!
//! ## Why natural coordinates (`docs/solver.md`, "Rigid bodies")
//! Every integrator of `solver` needs a constant mass matrix. With a point and three axis vectors
//! as unknowns a body point is a *linear* function of the unknowns, `r = p + Σ Xᵢ uᵢ`, so the
//! kinetic energy is exactly `½ q̇ᵀ M q̇` with `M` constant, gravity is a constant generalized
//! force and a ball joint at a sheet node is exact by sharing the node's position unknown. The
//! price is six rigidity conditions; a stiff penalty keeps them (a rotation parametrisation would
//! need a configuration-dependent mass matrix and a new solver; Lagrange multipliers a DAE solver).
#![warn(missing_docs)]

pub mod attach;
pub mod body;
pub mod inertia;
pub mod samples;
pub mod surface;
pub mod weld;

pub use attach::{add_body, Attachment, BodyDefinition, PlacedBody};
pub use body::{RigidBody, BODY_SLOTS};
pub use inertia::{MassProperties, Shape};
pub use surface::Surface;
pub use weld::Weld;

/// Errors of building a body or its joint.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum BodyError {
    /// A parameter is out of range.
    #[error("invalid {name} = {value}: {reason}")]
    Invalid {
        /// Parameter name.
        name: &'static str,
        /// Offending value.
        value: f64,
        /// What is required.
        reason: &'static str,
    },
    /// The joint node does not exist.
    #[error("node {0} does not exist")]
    NoNode(usize),
    /// The model refused the body's unknowns, element or connector.
    #[error(transparent)]
    Assembly(ancf_assembly::AssemblyError),
    /// The joint cannot be built (e.g. degenerate node gradients).
    #[error("{0}")]
    Joint(String),
}
