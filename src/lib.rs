//! QuadrotorController: the FMI 2.0 co-simulation layer shared by both FMUs, and the paper's
//! ESO-based adaptive RBF-network controller with its comparison controllers.

pub mod control;
pub mod persist;
