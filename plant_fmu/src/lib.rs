//! QuadrotorPlant FMU: quadrotor dynamics (paper eq. 1) with wind, payload, rotor and sensor models.
//!
//! [`physics`] is the pure model — [`physics::Plant`], [`physics::PlantParams`],
//! [`physics::PlantInputs`], [`physics::PlantOutputs`] — with no FMI types; the FMI layer
//! wraps it.

pub mod fmu;
pub mod physics;
