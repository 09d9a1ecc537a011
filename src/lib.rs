//! QuadrotorController: the FMI 2.0 co-simulation layer shared by both FMUs ([`fmi2`]), and the
//! paper's ESO-based adaptive RBF-network controller with its comparison controllers
//! ([`control`]), exposed as an FMU by [`fmu`].

pub mod control;
pub mod fmi2;
pub mod fmu;
pub mod persist;
