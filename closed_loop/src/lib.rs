//! The controller flying the plant. This crate holds what needs both models at once: the
//! in-process closed-loop tests (`tests/`), the benchmark of both FMUs' steps through the C ABI
//! (`benches/fmu_step.rs`) and the baselines' grid search (`examples/tune.rs`). Neither model
//! crate depends on the other; this one depends on both.

use quadrotor_controller::control::controller::{ControllerOutput, Measurement};
use quadrotor_plant::physics::{PlantInputs, PlantOutputs};

/// What the controller measures: the plant's outputs of the same names (as the FMUs connect).
pub fn measurement(y: &PlantOutputs) -> Measurement {
    Measurement {
        x: y.x,
        y: y.y,
        z: y.z,
        phi: y.phi,
        theta: y.theta,
        psi: y.psi,
        phi_dot: y.phi_dot,
        theta_dot: y.theta_dot,
        psi_dot: y.psi_dot,
        acc_x: y.acc_x,
        acc_y: y.acc_y,
        acc_z: y.acc_z,
        rotor_thrust_1: y.rotor_thrust_1,
        rotor_thrust_2: y.rotor_thrust_2,
        rotor_thrust_3: y.rotor_thrust_3,
        rotor_thrust_4: y.rotor_thrust_4,
    }
}

/// The plant's inputs from the controller's outputs u1..u4, with an external disturbance
/// acceleration `d_ext` (m/s², world frame).
pub fn plant_inputs(o: &ControllerOutput, d_ext: [f64; 3]) -> PlantInputs {
    PlantInputs {
        u: [o.u1, o.u2, o.u3, o.u4],
        d_ext,
    }
}
