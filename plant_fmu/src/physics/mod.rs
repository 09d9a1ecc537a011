//! Pure physics of the quadrotor plant: no FMI types.
//!
//! The model is the paper's eq. (1) with the Table 1 parameters, corrected by errata 1
//! (gravity outside the 1/m) and 12 (u2, u3 are forces entering as l/I·u, u4 a torque),
//! and with the disturbance reading of erratum 2 as a parameter. Around it, switchable
//! models of what the paper's simulations and experiment contain: its Case 1/Case 2 payload
//! signals and white-noise wind, a physical cable-suspended payload with random pushes,
//! a fan's mean wind with Dryden turbulence acting through drag, four lagging and
//! saturating rotors, and sensor noise. With every switch at its default the plant is
//! exactly eq. (1), undisturbed.
//!
//! Determinism: fixed-step RK4 on the absolute grid `start_time + k·solver_step`, and every
//! random process is a counter-based hash of (seed, stream, grid index). Results therefore
//! depend only on the parameters and on the inputs at the communication points, not on
//! how time is split into grid-landing communication steps, and a restored state
//! ([`Persist`](fmi2::persist::Persist)) continues bit for bit.
//!
//! One concern per file:
//! * [`params`]: parameters, defaults, validation, the model-selection enumerations;
//! * [`dynamics`]: the state vector, eq. (1) and the coupled models, the RK4 substep;
//! * [`plant`]: [`Plant`] — time grid, validity checks, outputs, persistence;
//! * [`wind`], [`payload`], [`rotors`], [`sensors`]: the disturbance, actuator and sensor
//!   models;
//! * [`rng`], [`grid`]: counter-based random numbers and absolute time grids.

pub mod dynamics;
pub mod grid;
pub mod params;
pub mod payload;
pub mod plant;
pub mod rng;
pub mod rotors;
pub mod sensors;
pub mod wind;

pub use params::{Frame, PayloadModel, PlantParams, RotorModel, WindModel};
pub use plant::{Plant, PlantInputs, PlantOutputs, OUTPUT_COUNT};
