//! The plant as an FMI 2.0 co-simulation model: its variable table and the glue between the
//! layer's values and [`Plant`]. No physics here.
//!
//! Outputs are computed at the end of each `fmi2DoStep` (and at initialization) from the state
//! and the inputs held over that step; setting an input does not change an output at the same
//! communication point, so no output has direct feedthrough (the model structure's empty
//! dependency lists say so).

use crate::physics::{
    PayloadModel, Plant, PlantInputs, PlantOutputs, PlantParams, RotorModel, WindModel,
};
use fmi2::persist::{Persist, StateError, StateReader, StateWriter};
use fmi2::variables::{EnumType, Kind, Values, Variable};
use fmi2::{Context, DefaultExperiment, Model, ModelInfo};

const P: Kind = Kind::FixedParameter;
const IN: Kind = Kind::Input;
const OUT: Kind = Kind::Output;

pub static PAYLOAD_MODEL: EnumType = EnumType {
    name: "PayloadModel",
    description: "The payload disturbance d_q of eq. (1).",
    items: PayloadModel::ITEMS,
};
pub static WIND_MODEL: EnumType = EnumType {
    name: "WindModel",
    description: "The wind disturbance d_w of eq. (1).",
    items: WindModel::ITEMS,
};
pub static ROTOR_MODEL: EnumType = EnumType {
    name: "RotorModel",
    description: "The actuator model between requested and achieved u1..u4.",
    items: RotorModel::ITEMS,
};

/// Declares the variables once and derives from the same lists the conversion to
/// [`PlantParams`] (an exhaustive struct literal: a parameter without a variable, or the other
/// way round, does not compile) and the writing of [`PlantOutputs`].
macro_rules! plant_interface {
    (
        params { $($p:ident : $pv:expr),* $(,)? }
        inputs { $($i:ident : $iv:expr),* $(,)? }
        outputs { $($o:ident : $ov:expr),* $(,)? }
        int_params { $($ip:ident : $ipv:expr),* $(,)? }
        enum_params { $($ep:ident : $ety:ident = $epv:expr),* $(,)? }
        bool_params { $($bp:ident : $bpv:expr),* $(,)? }
    ) => {
        fmi2::fmi2_variables! {
            reals { $($p: $pv,)* $($i: $iv,)* $($o: $ov,)* }
            integers { $($ip: $ipv,)* $($ep: $epv,)* }
            booleans { $($bp: $bpv,)* }
        }

        /// The parameters as the importer set them.
        pub fn params_from(v: &Values) -> Result<PlantParams, String> {
            Ok(PlantParams {
                $($p: v.real[R::$p as usize],)*
                $($ip: v.integer[I::$ip as usize],)*
                $($ep: {
                    let i = v.integer[I::$ep as usize];
                    $ety::from_index(i).ok_or_else(|| format!(
                        "Parameter {} = {i} is not one of its enumeration items.", stringify!($ep)))?
                },)*
                $($bp: v.boolean[B::$bp as usize],)*
            })
        }

        fn write_outputs(o: &PlantOutputs, v: &mut Values) {
            $( v.real[R::$o as usize] = o.$o; )*
        }
    };
}

plant_interface! {
    params {
        m: Variable::real(P, 1.2, "kg", "Quadrotor mass (Table 1).").min(1e-6),
        g: Variable::real(P, 9.8, "m/s2", "Gravitational acceleration, along -z (Table 1).").min(0.0),
        l: Variable::real(P, 0.16, "m", "Arm length: centre of mass to rotor axis (Table 1).").min(1e-6),
        Ix: Variable::real(P, 1.7e-2, "kg.m2", "Roll moment of inertia (Table 1).").min(1e-9),
        Iy: Variable::real(P, 1.7e-2, "kg.m2", "Pitch moment of inertia (Table 1).").min(1e-9),
        Iz: Variable::real(P, 2.8e-2, "kg.m2", "Yaw moment of inertia (Table 1).").min(1e-9),
        x0: Variable::real(P, 0.0, "m", "Initial position x, world frame (z up)."),
        y0: Variable::real(P, 0.0, "m", "Initial position y."),
        z0: Variable::real(P, 0.0, "m", "Initial position z."),
        vx0: Variable::real(P, 0.0, "m/s", "Initial velocity x."),
        vy0: Variable::real(P, 0.0, "m/s", "Initial velocity y."),
        vz0: Variable::real(P, 0.0, "m/s", "Initial velocity z."),
        phi0: Variable::real(P, 0.0, "rad", "Initial roll angle, |phi0| < pi/2."),
        theta0: Variable::real(P, 0.0, "rad", "Initial pitch angle, |theta0| < pi/2."),
        psi0: Variable::real(P, 0.0, "rad", "Initial yaw angle."),
        phi_dot0: Variable::real(P, 0.0, "rad/s", "Initial roll-angle rate (eq. 1 integrates Euler-angle rates)."),
        theta_dot0: Variable::real(P, 0.0, "rad/s", "Initial pitch-angle rate."),
        psi_dot0: Variable::real(P, 0.0, "rad/s", "Initial yaw-angle rate."),
        solver_step: Variable::real(P, 1e-4, "s", "Internal fixed RK4 step on the absolute grid start + k*solver_step (1e-4 s: omega*h <= 0.015 for the attitude loop and the cable mode; a 1 ms step is 10 substeps).").min(1e-7).max(0.1),
        disturbance_onset: Variable::real(P, 0.0, "s", "Start of the paper's disturbance signals and of the payload pushes (paper: 20 s in Case 1, 25 s in Case 2)."),
        payload_mass: Variable::real(P, 0.2, "kg", "Pendulum payload mass (the experiment's 200 g bottle).").min(1e-6),
        cable_length: Variable::real(P, 0.5, "m", "Unstretched cable length from the quadrotor's centre of mass.").min(1e-3),
        cable_stiffness: Variable::real(P, 4000.0, "N/m", "Axial cable stiffness (tension only).").min(1e-3),
        cable_damping: Variable::real(P, 1.0, "N.s/m", "Axial cable damping (about 2 % of the axial mode).").min(0.0),
        payload_drag_coefficient: Variable::real(P, 0.008, "N.s2/m2", "Quadratic drag coefficient of the payload, with the dryden and constant winds.").min(0.0),
        push_force: Variable::real(P, 1.0, "N", "Force of each random horizontal push.").min(0.0),
        push_duration: Variable::real(P, 0.2, "s", "Duration of each push.").min(0.0),
        push_window: Variable::real(P, 30.0, "s", "Pushes start uniformly in [disturbance_onset, disturbance_onset + push_window].").min(0.0),
        wind_amplitude: Variable::real(P, 5.0, "m/s2", "Peak of the paper's white-noise wind (uniform in +-amplitude).").min(0.0),
        wind_hold_period: Variable::real(P, 0.1, "s", "Hold period of the paper's white-noise wind (0.1 s: Simulink's Band-Limited White Noise default sample time; the paper does not say).").min(1e-6),
        wind_mean_x: Variable::real(P, 4.0, "m/s", "Mean wind velocity x (the experiment's 4 m/s fan), for dryden and constant."),
        wind_mean_y: Variable::real(P, 0.0, "m/s", "Mean wind velocity y."),
        wind_mean_z: Variable::real(P, 0.0, "m/s", "Mean wind velocity z."),
        turbulence_sigma: Variable::real(P, 0.4, "m/s", "Dryden turbulence intensity per axis.").min(0.0),
        turbulence_length: Variable::real(P, 1.0, "m", "Dryden scale length (correlation time L/V).").min(1e-6),
        turbulence_period: Variable::real(P, 1e-3, "s", "Sample period of the Dryden process on the absolute grid.").min(1e-7),
        drag_linear: Variable::real(P, 0.25, "N.s/m", "Linear aerodynamic drag coefficient.").min(0.0),
        drag_quadratic: Variable::real(P, 0.03, "N.s2/m2", "Quadratic aerodynamic drag coefficient 0.5*rho*Cd*A.").min(0.0),
        rotor_yaw_coefficient: Variable::real(P, 0.016, "m", "Yaw reaction-torque coefficient: u4 = k(f1 - f2 + f3 - f4).").min(0.0),
        motor_time_constant: Variable::real(P, 0.02, "s", "First-order rotor time constant.").min(1e-6),
        rotor_thrust_min: Variable::real(P, 0.0, "N", "Minimum thrust of one rotor."),
        rotor_thrust_max: Variable::real(P, 8.0, "N", "Maximum thrust of one rotor."),
        position_noise_std: Variable::real(P, 0.002, "m", "Position measurement noise standard deviation.").min(0.0),
        attitude_noise_std: Variable::real(P, 0.002, "rad", "Attitude measurement noise standard deviation.").min(0.0),
        rate_noise_std: Variable::real(P, 0.01, "rad/s", "Rate measurement noise standard deviation.").min(0.0),
        noise_period: Variable::real(P, 1e-3, "s", "Measurement noise sample period on the absolute grid.").min(1e-7),
    }
    inputs {
        u1: Variable::real(IN, 0.0, "N", "Total thrust, along the body z axis."),
        u2: Variable::real(IN, 0.0, "N", "Roll input; enters as (l/Ix)*u2 (eq. 1; a force, erratum 12)."),
        u3: Variable::real(IN, 0.0, "N", "Pitch input; enters as (l/Iy)*u3 (eq. 1; a force)."),
        u4: Variable::real(IN, 0.0, "N.m", "Yaw torque; enters as u4/Iz (eq. 1)."),
        d_ext_x: Variable::real(IN, 0.0, "m/s2", "Extra disturbance acceleration x, for any signal an importer injects."),
        d_ext_y: Variable::real(IN, 0.0, "m/s2", "Extra disturbance acceleration y."),
        d_ext_z: Variable::real(IN, 0.0, "m/s2", "Extra disturbance acceleration z."),
    }
    outputs {
        x: Variable::real(OUT, 0.0, "m", "Measured position x (with measurement noise when on)."),
        y: Variable::real(OUT, 0.0, "m", "Measured position y."),
        z: Variable::real(OUT, 0.0, "m", "Measured position z."),
        vx: Variable::real(OUT, 0.0, "m/s", "Velocity x (true)."),
        vy: Variable::real(OUT, 0.0, "m/s", "Velocity y (true)."),
        vz: Variable::real(OUT, 0.0, "m/s", "Velocity z (true)."),
        phi: Variable::real(OUT, 0.0, "rad", "Measured roll angle."),
        theta: Variable::real(OUT, 0.0, "rad", "Measured pitch angle."),
        psi: Variable::real(OUT, 0.0, "rad", "Measured yaw angle."),
        phi_dot: Variable::real(OUT, 0.0, "rad/s", "Measured roll-angle rate."),
        theta_dot: Variable::real(OUT, 0.0, "rad/s", "Measured pitch-angle rate."),
        psi_dot: Variable::real(OUT, 0.0, "rad/s", "Measured yaw-angle rate."),
        x_true: Variable::real(OUT, 0.0, "m", "True position x (no noise)."),
        y_true: Variable::real(OUT, 0.0, "m", "True position y."),
        z_true: Variable::real(OUT, 0.0, "m", "True position z."),
        d_x: Variable::real(OUT, 0.0, "m/s2", "True total disturbance acceleration x: everything beyond eq. 1's thrust and gravity (what an observer should estimate)."),
        d_y: Variable::real(OUT, 0.0, "m/s2", "True total disturbance acceleration y."),
        d_z: Variable::real(OUT, 0.0, "m/s2", "True total disturbance acceleration z."),
        payload_x: Variable::real(OUT, 0.0, "m", "Payload position x (the quadrotor's position without a pendulum)."),
        payload_y: Variable::real(OUT, 0.0, "m", "Payload position y."),
        payload_z: Variable::real(OUT, 0.0, "m", "Payload position z."),
        cable_tension: Variable::real(OUT, 0.0, "N", "Cable tension (0 when slack or without a pendulum)."),
        u1_actual: Variable::real(OUT, 0.0, "N", "Achieved total thrust (after rotor lag and limits)."),
        u2_actual: Variable::real(OUT, 0.0, "N", "Achieved roll input."),
        u3_actual: Variable::real(OUT, 0.0, "N", "Achieved pitch input."),
        u4_actual: Variable::real(OUT, 0.0, "N.m", "Achieved yaw torque."),
        wind_x: Variable::real(OUT, 0.0, "m/s", "Wind velocity x (dryden, constant); for paper_white_noise the applied wind acceleration in m/s2."),
        wind_y: Variable::real(OUT, 0.0, "m/s", "Wind velocity y (see wind_x)."),
        wind_z: Variable::real(OUT, 0.0, "m/s", "Wind velocity z (see wind_x)."),
    }
    int_params {
        seed: Variable::integer(P, 1, "Seed of every random process (each process and axis has its own stream)."),
        push_count: Variable::integer(P, 0, "Number of random pushes on the payload (the experiment's manual adjustments).").min(0.0).max(10000.0),
    }
    enum_params {
        payload_model: PayloadModel = Variable::enumeration(P, &PAYLOAD_MODEL, 1, "Payload disturbance model."),
        wind_model: WindModel = Variable::enumeration(P, &WIND_MODEL, 1, "Wind disturbance model."),
        rotor_model: RotorModel = Variable::enumeration(P, &ROTOR_MODEL, 1, "Actuator model."),
    }
    bool_params {
        disturbance_as_force: Variable::boolean(P, false, "Erratum 2: false (default) reads the paper's disturbance signals as accelerations (m/s2, the unit the paper gives); true reads them as forces divided by m, as eq. 1 writes."),
        measurement_noise: Variable::boolean(P, false, "Adds seeded Gaussian noise to the measured position, attitude and rate outputs."),
    }
}

fn inputs_from(v: &Values) -> PlantInputs {
    let r = |vr: R| v.real[vr as usize];
    PlantInputs {
        u: [r(R::u1), r(R::u2), r(R::u3), r(R::u4)],
        d_ext: [r(R::d_ext_x), r(R::d_ext_y), r(R::d_ext_z)],
    }
}

pub static INFO: ModelInfo = ModelInfo {
    model_name: "QuadrotorPlant",
    model_identifier: "QuadrotorPlant",
    description: "Quadrotor dynamics of eq. (1) of 'ESO based adaptive neural network control for a quadrotor against wind and payload disturbances', with the paper's wind and payload disturbances, a cable-suspended payload, Dryden wind with drag, rotor lag and saturation, and sensor noise.",
    version: env!("CARGO_PKG_VERSION"),
    variables: VARIABLES,
    enum_types: &[&PAYLOAD_MODEL, &WIND_MODEL, &ROTOR_MODEL],
    default_experiment: DefaultExperiment {
        start_time: 0.0,
        stop_time: 10.0,
        step_size: 1e-3,
    },
    documentation: "<p>World frame, z up, SI units. With every model parameter at its default the plant is exactly eq. (1) with Table 1's values (gravity outside the 1/m bracket, erratum 1), undisturbed. Fixed-step RK4 on the absolute grid start + k*solver_step; random signals are counter-based functions of (seed, grid index), so results do not depend on how an importer splits time.</p><p>Outputs are computed at the end of each step from the state and the inputs held over that step: no output depends directly on an input at the same communication point.</p>",
};

/// The accessor `fmutool` uses.
pub fn info() -> &'static ModelInfo {
    &INFO
}

/// The plant FMU's model: the physics once initialized.
#[derive(Clone, Debug, Default)]
pub struct PlantModel {
    plant: Option<Plant>,
}

impl Persist for PlantModel {
    fn save(&self, w: &mut StateWriter) {
        match &self.plant {
            Some(p) => {
                w.bool(true);
                p.save(w);
            }
            None => w.bool(false),
        }
    }
    fn load(&mut self, r: &mut StateReader<'_>) -> Result<(), StateError> {
        if r.bool()? {
            let mut p = Plant::new(PlantParams::default(), 0.0).map_err(StateError)?;
            p.load(r)?;
            self.plant = Some(p);
        } else {
            self.plant = None;
        }
        Ok(())
    }
}

impl Model for PlantModel {
    fn info() -> &'static ModelInfo {
        &INFO
    }

    fn new() -> Self {
        PlantModel::default()
    }

    fn init_outputs(&mut self, values: &mut Values, start_time: f64) {
        if let Ok(p) = params_from(values).and_then(|p| Plant::new(p, start_time)) {
            write_outputs(&p.outputs(), values);
        }
    }

    fn initialize(
        &mut self,
        values: &mut Values,
        start_time: f64,
        ctx: &Context<'_>,
    ) -> Result<(), String> {
        let params = params_from(values)?;
        let plant = Plant::new(params, start_time)?;
        let p = plant.params();
        ctx.notice(&format!(
            "QuadrotorPlant initialized at t = {start_time} s: payload_model = {}, wind_model = {}, rotor_model = {}, measurement_noise = {}, solver_step = {} s.",
            p.payload_model.name(),
            p.wind_model.name(),
            p.rotor_model.name(),
            p.measurement_noise,
            p.solver_step
        ));
        write_outputs(&plant.outputs(), values);
        self.plant = Some(plant);
        Ok(())
    }

    fn do_step(
        &mut self,
        values: &mut Values,
        _t: f64,
        h: f64,
        _ctx: &Context<'_>,
    ) -> Result<(), String> {
        let plant = self
            .plant
            .as_mut()
            .ok_or("the plant was not initialized (internal error).")?;
        plant.step(&inputs_from(values), h)?;
        write_outputs(&plant.outputs(), values);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn start_values_are_the_physics_defaults() {
        let v = Values::from_start(VARIABLES);
        assert_eq!(params_from(&v).unwrap(), PlantParams::default());
    }

    #[test]
    fn every_output_is_declared() {
        for name in PlantOutputs::NAMES {
            assert!(
                VARIABLES
                    .iter()
                    .any(|v| v.name == name && v.kind.is_output()),
                "output {name} has no variable"
            );
        }
    }
}
