//! A generic FMI 3.0 Co-Simulation layer. No model knowledge lives here: a model implements
//! [`fmi2::Model`] (its variable table and physics, shared with the FMI 2.0 layer) and its FMI
//! 3.0 crate invokes [`fmi3_export!`](crate::fmi3_export) once to get the C entry points.
//!
//! What is version-neutral comes from the `fmi2` crate and is not copied: the [`fmi2::Model`]
//! trait, the variable declarations and `block!`, the values, the logger, persistence and the
//! versioned, checksummed snapshot format. This crate adds what FMI 3.0 defines differently:
//!
//! - [`ffi`]: the C types of the FMI 3.0 headers.
//! - [`export`]: the C boundary (the only `unsafe` code): panic boundary, null checks, delegation.
//! - [`instance`]: get/set with their checks, stepping, FMU states.
//! - [`states`]: the FMI 3.0 co-simulation state machine as one table.
//! - [`variables`]: the FMI 3.0 types and value references of the shared declarations.

pub mod export;
pub mod ffi;
pub mod instance;
pub mod states;
pub mod variables;

pub use variables::{fmi3_type, vr3, Fmi3Type, BOOLEAN_BASE, INTEGER_BASE, TIME_VR};
