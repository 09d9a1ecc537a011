//! A generic FMI 2.0 Co-Simulation layer. No model knowledge lives here: a model implements
//! [`model::Model`] (its variable table and physics) and its crate invokes
//! [`fmi2_export!`](crate::fmi2_export) once to get the 34 C entry points.
//!
//! - [`ffi`]: the C types of the standard headers.
//! - [`export`]: the C boundary (the only `unsafe` code): panic boundary, null checks, delegation.
//! - [`instance`]: the state machine, get/set with their checks, stepping, FMU states.
//! - [`states`]: the table of allowed calls per state.
//! - [`variables`]: the variable declarations, the one source of truth.
//! - [`block`]: structs whose fields are variables, declared once ([`block!`]), and FMI
//!   enumerations of Rust enums ([`enumeration!`]).
//! - [`logging`]: categories and the instance logger.
//! - [`snapshot`]: FMU states and their versioned, checksummed serialization.

pub mod block;
pub mod export;
pub mod ffi;
pub mod instance;
pub mod logging;
pub mod model;
pub mod snapshot;
pub mod states;
pub mod variables;

pub mod persist;

pub use block::{Block, Enumeration, Param};
pub use model::{guid, Context, DefaultExperiment, Model, ModelInfo};
pub use variables::{EnumType, Kind, Values, Variable};
