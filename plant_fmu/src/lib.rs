//! QuadrotorPlant FMU: quadrotor dynamics (paper eq. 1) with wind, payload, rotor and sensor models.

pub mod physics;
