//! The QuadrotorController FMU's shared library. Its only content is the FMI 2.0 entry points of
//! [`quadrotor_controller::fmu::ControllerModel`]; the model lives in the `quadrotor_controller`
//! crate, which tests and tools link without these unmangled symbols.

fmi2::fmi2_export!(quadrotor_controller::fmu::ControllerModel);
