//! Quadrotor position and attitude control: plain structs, no FMI types.
//!
//! One algorithm per file. Every position law implements [`law::AxisLaw`].

pub mod law;

// The paper's method (eqs. 4-22) and what it needs.
pub mod adaptive_law;
pub mod eso;
pub mod eso_rbf;
pub mod lyapunov;
pub mod rbf;

// The comparison controllers of the paper's Tables 2 and 3.
pub mod adfoc;
pub mod differentiator;
pub mod fractional;
pub mod geometric;
pub mod indi;
pub mod l1;
pub mod ladrc;
pub mod mftsmc;
pub mod pid;
pub mod smc;

// Shared by every algorithm: reference, allocation, attitude loop.
pub mod algorithms;
pub mod allocation;
pub mod attitude;
pub mod cascade;
pub mod command_filter;
pub mod controller;
pub mod expm;
pub mod indi_attitude;
pub mod mixer;
pub mod params;
pub mod reference_filter;
pub mod signals;
pub mod time_scale;
pub mod trajectory;

// Every algorithm of the registry through the same tests.
#[cfg(test)]
mod conformance;
