//! # solver — time integration and static equilibrium of second-order systems
//!
//! This crate will own the second-order system trait, generalized-α and Newmark integrators, the
//! static Newton solver, and the sparse linear-solver wrapper over faer (symbolic analysis once,
//! numeric factorizations many). It knows nothing of ANCF. Its content lands with issue #4.
#![warn(missing_docs)]
