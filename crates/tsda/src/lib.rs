//! # tsda — torsional spring-damper-actuator connectors (seed Eqs. 10–17)
//!
//! Under construction in this commit; see the following commits.
#![warn(missing_docs)]
