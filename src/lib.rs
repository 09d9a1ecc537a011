//! QuadrotorController: the paper's ESO-based adaptive RBF-network controller with its
//! comparison controllers ([`control`]: plain structs, no FMI types), and the FMI 2.0 model that
//! exposes it ([`fmu`]: the variable table and the glue to the generic layer in the `fmi2`
//! crate). The shared library with the C entry points is the `quadrotor_controller_fmu` crate
//! (`fmus/controller`).

pub mod control;
pub mod fmu;
