//! The QuadrotorController FMU's FMI 3.0 shared library. Its only content is the FMI 3.0 entry
//! points of [`quadrotor_controller::fmu::ControllerModel`], the model the FMI 2.0 library
//! (`fmus/controller`) exports too.

fmi3::fmi3_export!(quadrotor_controller::fmu::ControllerModel);
