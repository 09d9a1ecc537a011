//! Both models behind the FMI 3.0 layer: every function in every state (the matrix of
//! `fmi3/tests/matrix/mod.rs`, as `fmi3/tests/layer.rs` runs it on the layer's test model), through
//! in-process copies of the exported functions typed by the standard's headers.

#[path = "../../fmi3/tests/matrix/mod.rs"]
#[macro_use]
mod matrix;

fmi3::fmi3_export!(@module controller3_abi, quadrotor_controller::fmu::ControllerModel, fmi_sys::fmi3, []);
fmi3::fmi3_export!(@module plant3_abi, quadrotor_plant::fmu::PlantModel, fmi_sys::fmi3, []);

fmi3_state_matrix!(
    controller_matrix,
    crate::controller3_abi,
    fmi2::guid(quadrotor_controller::fmu::info())
);
fmi3_state_matrix!(
    plant_matrix,
    crate::plant3_abi,
    fmi2::guid(quadrotor_plant::fmu::info())
);

#[test]
fn controller_every_function_in_every_state() {
    assert_eq!(controller_matrix::run(), 37 * 5);
}

#[test]
fn plant_every_function_in_every_state() {
    assert_eq!(plant_matrix::run(), 37 * 5);
}
