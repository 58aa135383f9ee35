//! # ancf-assembly — the model: many elements, creases, supports, masses and connectors
//!
//! This crate will own the global description of an origami sheet and its assembly into one system:
//! the DOF map in which crease nodes share position and along-crease gradient between facets
//! (the revolute joint of seed Eq. 14 eliminated exactly), supports, point masses, loads, the fixed
//! sparse pattern and the parallel residual/tangent assembly. Its content lands with issue #3.
#![warn(missing_docs)]
