//! The QuadrotorPlant FMU's FMI 3.0 shared library. Its only content is the FMI 3.0 entry
//! points of [`quadrotor_plant::fmu::PlantModel`], the model the FMI 2.0 library
//! (`fmus/plant`) exports too.

fmi3::fmi3_export!(quadrotor_plant::fmu::PlantModel);
