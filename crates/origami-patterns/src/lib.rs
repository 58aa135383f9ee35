//! # origami-patterns — stress-free reference geometry of origami patterns
//!
//! This crate will own the generators (plate, simple fold, Miura-ori) that turn a flat pattern into
//! folded stress-free reference coordinates with named node sets, and produce assembly models.
//! Its content lands with issue #5.
#![warn(missing_docs)]
