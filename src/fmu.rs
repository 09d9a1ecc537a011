//! The controller as an FMI 2.0 co-simulation model: its variable table and the glue between
//! the layer's values and [`Controller`]. No control law here.
//!
//! Timing: the controller samples on its own grid t_k = start + k·sample_period. An
//! `fmi2DoStep` from t to t + h runs every sample with t ≤ t_k < t + h, each on the inputs held
//! during the step (the values set before the call), and leaves the outputs of the last sample
//! (zero-order hold). With h = sample_period each step runs exactly the sample at its start t,
//! so a master that sets y(t), steps the controller and passes u on to the plant closes the loop
//! with the delay of a sampled controller and no more. Before the first sample the outputs are
//! the hover trim (u1 = m·g).

use crate::control::algorithms::{build_laws, Algorithm, AlgorithmParams};
use crate::control::controller::{
    Controller, ControllerOutput, ControllerParams, ExternalReference, Measurement,
};
use fmi2::persist::{Persist, StateError, StateReader, StateWriter};
use fmi2::variables::{Kind, Values, Variable, DIMENSIONLESS};
use fmi2::{Block, Context, DefaultExperiment, Model, ModelInfo};
use std::sync::OnceLock;

const P: Kind = Kind::FixedParameter;

fmi2::block! {
    /// Everything the controller is built from: the algorithm, the algorithm-independent
    /// parameters and every algorithm's gains.
    pub struct Setup {
        /// The position-control law.
        pub algorithm: Algorithm = 0 => Variable::enumeration_of::<Algorithm>(P, 1, "The position-control law.").item_groups(crate::control::algorithms::FAMILIES),
    }
    nested {
        /// Sample period, nominal model, limits, attitude loop, reference.
        pub controller: ControllerParams,
        /// Every algorithm's gains.
        pub laws: AlgorithmParams,
    }
}

const CALC: Kind = Kind::CalculatedParameter;

fmi2::block! {
    /// The vehicle-derived values in use, calculated when the FMU leaves initialization mode:
    /// the parameter where it is set, its rule where it is left at 0 (docs/controller.md,
    /// "Your vehicle"; [`ControllerParams::resolved`]).
    #[derive(Copy)]
    pub struct InUse {
        /// Tilt limit in use, rad.
        pub max_tilt_in_use: f64 = 186 => Variable::real(CALC, 0.0, "rad", "The tilt limit in use: max_tilt, or its derived value when max_tilt = 0."),
        /// Total-thrust limit in use, N.
        pub u1_max_in_use: f64 = 187 => Variable::real(CALC, 0.0, "N", "The total-thrust limit in use: u1_max, or 4 x rotor_thrust_max when u1_max = 0."),
        /// Minimum vertical force in use, N.
        pub fz_min_in_use: f64 = 188 => Variable::real(CALC, 0.0, "N", "The minimum vertical force in use: fz_min, or 0.1 m g when fz_min = 0."),
        /// Rate-loop crossover in use, rad/s.
        pub rate_crossover_in_use: f64 = 189 => Variable::real(CALC, 0.0, "rad/s", "The rate-loop crossover in use: rate_crossover, or its derived value when rate_crossover = 0."),
        /// Angle-loop gain in use, 1/s.
        pub angle_gain_in_use: f64 = 190 => Variable::real(CALC, 0.0, "1/s", "The angle-loop gain in use: angle_gain, or rate_crossover/4 when angle_gain = 0."),
        /// Rate-loop integral corner in use, rad/s.
        pub rate_integral_omega_in_use: f64 = 191 => Variable::real(CALC, 0.0, "rad/s", "The rate-loop integral corner in use: rate_integral_omega, or rate_crossover/10 when rate_integral_omega = 0."),
        /// eso_rbf's lower Ĝ bound in use, 1/kg.
        pub g_hat_min_in_use: f64 = 192 => Variable::real(CALC, 0.0, "1/kg", "eso_rbf's lower bound of G-hat in use: g_hat_min, or 0.5/m when g_hat_min = 0."),
        /// eso_rbf's upper Ĝ bound in use, 1/kg.
        pub g_hat_max_in_use: f64 = 193 => Variable::real(CALC, 0.0, "1/kg", "eso_rbf's upper bound of G-hat in use: g_hat_max, or 2/m when g_hat_max = 0."),
        /// Position laws' time scale in use, dimensionless.
        pub position_time_scale_in_use: f64 = 195 => Variable::real(CALC, 0.0, DIMENSIONLESS, "The position laws' time scale in use: position_time_scale, or min(1, rate_crossover_in_use/30 rad/s) when it is 0 (inner_loop = cascaded; 1 with paper_pd)."),
        /// pid's back-calculation time constant in use, s.
        pub pid_tracking_time_in_use: f64 = 196 => Variable::real(CALC, 0.0, "s", "pid's anti-windup time constant in use: pid_tracking_time, or sqrt(Ti Td) of pid's gains when it is 0."),
    }
}

impl InUse {
    /// The values in use of resolved controller parameters and the laws' gains as set.
    fn of(p: &ControllerParams, laws: &AlgorithmParams) -> InUse {
        let g = laws.eso_rbf.for_nominal_gain(1.0 / p.mass);
        InUse {
            max_tilt_in_use: p.allocation.max_tilt,
            u1_max_in_use: p.allocation.u1_max,
            fz_min_in_use: p.allocation.fz_min,
            rate_crossover_in_use: p.cascade.rate_crossover,
            angle_gain_in_use: p.cascade.angle_gain,
            rate_integral_omega_in_use: p.cascade.rate_integral_omega,
            g_hat_min_in_use: g.g_hat_min,
            g_hat_max_in_use: g.g_hat_max,
            position_time_scale_in_use: p.position_time_scale,
            pid_tracking_time_in_use: laws.pid.tracking_time(),
        }
    }
}

/// Everything the controller is built from, as the importer set it.
pub fn params_from(v: &Values) -> Result<(Algorithm, ControllerParams, AlgorithmParams), String> {
    let s = Setup::read(v)?;
    Ok((s.algorithm, s.controller, s.laws))
}

/// The outputs before the first sample: the hover trim, with the reference at the start time.
fn initial_outputs(p: &ControllerParams, start_time: f64, v: &mut Values) {
    let mut o = ControllerOutput::hover_trim(p);
    let point = p
        .trajectory
        .evaluate_at_speed(start_time, p.trajectory_speed)
        .unwrap_or_else(|| ExternalReference::read(v).unwrap_or_default().point());
    o.x_ref_used = point.axes[0].pos;
    o.y_ref_used = point.axes[1].pos;
    o.z_ref_used = point.axes[2].pos;
    write_outputs(&o, v);
}

fn write_outputs(o: &ControllerOutput, v: &mut Values) {
    o.write(v);
}

/// The name, title and reasons of the controller's preset configuration (the `preset` values
/// of its declarations): the paper's configuration, which `scripts/fmutool xml` writes out as
/// the parameter set `scripts/quadsim/parameter_sets/paper.json`.
pub const PRESET: fmi2::model::PresetText = fmi2::model::PresetText {
    name: "paper",
    title: "The paper's configuration: its ESO-RBF law and gains, the feedback-linearising attitude PD with u2..u4 unlimited by the rotors, the 35 degree tilt and 30 N thrust limits, and the comparison laws' reference gains",
    choices: &[
        ("inner_loop", "paper_pd: the paper's simulations apply u1..u4 exactly and instantly, so its attitude loop (a feedback-linearising PD at att_omega = 20 rad/s) knows no rotor limits."),
        ("limits", "max_tilt = 0.61 rad (35 degrees), u1_max = 30 N (about 2.5 m g for 1.2 kg) and fz_min = 1 N: the allocation limits the paper's tables are reproduced with (the paper gives none)."),
        ("eso_rbf", "The paper's gains: omega_o = 20 (beta = 60, 1200, 8000), kp = 5, kd = 8, gamma = 1000 with adaptive_law = paper (eq. 22), G-hat projected onto [0.5/m, 2/m] = [0.4167, 1.667] 1/kg of the 1.2 kg vehicle (errata items 9 and 10)."),
        ("baselines", "LADRC, SMC, MFTSMC, ADFOC and PID with their reference gains (each law's file in src/control/ says where they come from); MFTSMC with its published first-order filter at 30 rad/s, ADFOC with sigma = 0.05."),
        ("cascade", "The cascaded loop's gains (rate crossover 30 rad/s, angle gain 7.5 1/s, integral corner 3 rad/s) are what the derived rule gives the paper's vehicle (20 ms rotors at 1 kHz), written out so that the set does not depend on the rule; they act only with inner_loop = cascaded."),
    ],
};

/// The model's facts and its variable table: the setup, the measurement and reference inputs,
/// the outputs, the values in use.
pub fn info() -> &'static ModelInfo {
    static INFO: OnceLock<ModelInfo> = OnceLock::new();
    INFO.get_or_init(|| {
        static TABLE: fmi2::model::TableCell = fmi2::model::TableCell::new();
        let (variables, enum_types) = TABLE.init(|| {
            let mut vars = Setup::variables();
            Measurement::declare(&mut vars);
            ExternalReference::declare(&mut vars);
            ControllerOutput::declare(&mut vars);
            InUse::declare(&mut vars);
            crate::control::algorithms::name_tuning_groups(&mut vars);
            vars
        });
        ModelInfo {
            model_name: "QuadrotorController",
            model_identifier: "QuadrotorController",
            description: crate::control::algorithms::MODEL_DESCRIPTION,
            version: env!("CARGO_PKG_VERSION"),
            variables,
            enum_types,
            default_experiment: DefaultExperiment {
                start_time: 0.0,
                stop_time: 10.0,
                step_size: 1e-3,
            },
            documentation: "<p>A sampled controller. It samples on its own grid t_k = start + k*sample_period. An fmi2DoStep from t to t + h runs every sample with t &lt;= t_k &lt; t + h, each on the inputs set before the call, and holds the outputs of the last sample (zero-order hold). With h = sample_period every step runs the sample at its start, so a master that sets the plant's outputs at t, steps the controller and passes u1..u4 to the plant closes the loop with the delay of a sampled controller and no more. Before the first sample the outputs are the hover trim u1 = m g.</p><p>Connect the plant's outputs x, y, z, phi, theta, psi, phi_dot, theta_dot, psi_dot to the inputs of the same names and u1..u4 to the plant; algorithm = indi also reads the accelerometer acc_x, acc_y, acc_z (and, with actuator_feedback = telemetry, rotor_thrust_1..4), which the plant outputs under the same names. With a built-in trajectory (case1, the default; case2; hover; case1 and case2 flown trajectory_speed times as fast as the paper's, 1 by default) the reference inputs are ignored, and the first non-zero one is logged once (logEvents).</p><p>With trajectory = external the controller follows the reference inputs x_ref ... psi_ref (world frame, z up) through reference_filter. third_order (its start value, without effect on the built-in trajectories): connect positions only; a type-3 tracking loop per axis with its three poles at -reference_filter_bandwidth (30 rad/s) derives a smooth position, velocity and acceleration, follows constant-acceleration motion without steady lag and overshoots a step by 21 %; vx_ref ... az_ref are ignored (logged once if set). none: the inputs are used as given, so connect the velocities and accelerations as well (unconnected they are 0 and the laws brake against the motion: 1.29 m of error on a 2 m circle at 0.5 rad/s, 0.019 m with third_order).</p><p>a_cmd_x, a_cmd_y, a_cmd_z are the position law's commanded acceleration (m/s2, world frame, z up, gravity excluded, 0 at hover) after the tilt and thrust limits: u1 b3(phi_d, theta_d, psi_d)/m - g e_z with the unfiltered desired angles. A point-mass plant x'' = a_cmd feeds back phi, theta, psi = phi_d, theta_d, psi_d (the observers use the applied force through the measured attitude).</p>",
        }
    })
}

/// The Real outputs, in the order of the variable table.
fn real_outputs() -> impl Iterator<Item = &'static Variable> {
    /// Their indices in the variable table, stored inline (no heap memory that would outlive
    /// the library after `dlclose`).
    struct Indices {
        at: [usize; fmi2::model::MAX_VARIABLES],
        len: usize,
    }
    static OUTPUTS: OnceLock<Indices> = OnceLock::new();
    let vars = info().variables;
    let o = OUTPUTS.get_or_init(|| {
        let mut o = Indices {
            at: [0; fmi2::model::MAX_VARIABLES],
            len: 0,
        };
        for (i, v) in vars.iter().enumerate() {
            if v.kind.is_output() && v.base_type() == fmi2::variables::BaseType::Real {
                o.at[o.len] = i;
                o.len += 1;
            }
        }
        o
    });
    o.at[..o.len].iter().map(move |&i| &vars[i])
}

/// The controller FMU's model: the controller once initialized, and its sample grid.
#[derive(Clone, Debug, Default)]
pub struct ControllerModel {
    controller: Option<Controller>,
    /// Start of the sample grid, s.
    start_time: f64,
    /// Sample period, s.
    dt: f64,
    /// Index of the next sample on the grid start_time + k·dt.
    next_sample: u64,
}

/// Builds the controller from the parameter values (validating every parameter).
fn build(values: &Values) -> Result<Controller, String> {
    let (algorithm, controller, laws) = params_from(values)?;
    build_from(algorithm, controller, &laws)
}

/// [`build`] from the parameters already read.
fn build_from(
    algorithm: Algorithm,
    controller: ControllerParams,
    laws: &AlgorithmParams,
) -> Result<Controller, String> {
    let controller = controller.resolved()?;
    let laws = build_laws(algorithm, laws, &controller)?;
    Controller::new(controller, laws)
}

impl Persist for ControllerModel {
    fn save(&self, w: &mut StateWriter) {
        w.bool(self.controller.is_some());
        w.f64(self.start_time);
        w.f64(self.dt);
        w.u64(self.next_sample);
        if let Some(c) = &self.controller {
            c.save(w);
        }
    }
    /// Loads into a model of the same structure (same parameters); see [`Model::restore`].
    fn load(&mut self, r: &mut StateReader<'_>) -> Result<(), StateError> {
        let has = r.bool()?;
        if has != self.controller.is_some() {
            return Err(StateError(
                "The serialized controller state does not match this instance's initialization."
                    .into(),
            ));
        }
        self.start_time = r.f64()?;
        self.dt = r.f64()?;
        self.next_sample = r.u64()?;
        if let Some(c) = self.controller.as_mut() {
            // The grid must be the one of the parameters (a step runs h / dt samples).
            if !self.start_time.is_finite() || self.dt.to_bits() != c.params().dt.to_bits() {
                return Err(StateError(format!(
                    "The serialized controller samples from t = {} s every {} s, but its parameters say sample_period = {} s.",
                    self.start_time,
                    self.dt,
                    c.params().dt
                )));
            }
            c.load(r)?;
        }
        Ok(())
    }
}

impl Model for ControllerModel {
    fn info() -> &'static ModelInfo {
        info()
    }

    fn new() -> Self {
        ControllerModel::default()
    }

    fn init_outputs(&mut self, values: &mut Values, start_time: f64) {
        if let Ok((_, p, _)) = params_from(values) {
            initial_outputs(&p, start_time, values);
        }
    }

    fn initialize(
        &mut self,
        values: &mut Values,
        start_time: f64,
        ctx: &Context<'_>,
    ) -> Result<(), String> {
        let (algorithm, controller, laws) = params_from(values)?;
        let controller = build_from(algorithm, controller, &laws)?;
        let p = controller.params();
        ctx.notice(&format!(
            "QuadrotorController initialized at t = {start_time} s: algorithm = {}, trajectory = {}, sample period = {} s.",
            algorithm.name(),
            p.trajectory.name(),
            p.dt
        ));
        self.dt = p.dt;
        InUse::of(p, &laws).write(values);
        initial_outputs(p, start_time, values);
        self.controller = Some(controller);
        self.start_time = start_time;
        self.next_sample = 0;
        Ok(())
    }

    fn do_step(
        &mut self,
        values: &mut Values,
        t: f64,
        h: f64,
        ctx: &Context<'_>,
    ) -> Result<(), String> {
        let meas = Measurement::read(values)?;
        let ext = ExternalReference::read(values)?;
        let c = self
            .controller
            .as_mut()
            .ok_or("the controller was not initialized (internal error).")?;
        let t_end = t + h;
        let tol = 1e-9 * t_end.abs().max(1.0);
        // The next sample is never behind the step's start (steps continue where the last one
        // ended); one far behind, from an inconsistent restored state, would make this step run
        // every sample in between.
        let next = self.start_time + self.next_sample as f64 * self.dt;
        if next.is_nan() || next < t - self.dt - tol {
            return Err(format!(
                "At t = {t} s the controller's next sample is at t = {next} s, behind the communication point: its state (restored from a serialized FMU state?) does not belong to this time."
            ));
        }
        loop {
            let tk = self.start_time + self.next_sample as f64 * self.dt;
            if tk >= t_end - tol {
                break;
            }
            c.sample(tk, &meas, &ext);
            self.next_sample += 1;
        }
        while let Some(notice) = c.take_notice() {
            ctx.notice(&notice);
        }
        let out = c.output();
        if !out.u1.is_finite() {
            return Err(format!(
                "At t = {t} s the controller produced a non-finite thrust u1 = {}.",
                out.u1
            ));
        }
        write_outputs(out, values);
        // Every other output too: a state restored from arbitrary bytes (fmi2DeSerializeFMUstate
        // checks the envelope and the layout, not the numbers) can hold weights or estimates
        // that overflow. The values stay readable in state error, for diagnosis.
        if let Some(var) = real_outputs().find(|v| !values.real[v.vr as usize].is_finite()) {
            return Err(format!(
                "At t = {t} s the controller produced a non-finite output {} = {}.",
                var.name, values.real[var.vr as usize]
            ));
        }
        Ok(())
    }

    fn restore(
        values: &Values,
        _start_time: f64,
        r: &mut StateReader<'_>,
    ) -> Result<Self, StateError> {
        // Peek the flag: an initialized snapshot needs the controller built from its parameters.
        let mut probe = r.clone();
        let mut m = ControllerModel::default();
        if probe.bool()? {
            m.controller = Some(build(values).map_err(StateError)?);
        }
        m.load(r)?;
        Ok(m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every tuning box in the table is in the group of an algorithm
    /// (`algorithms::name_tuning_groups`): a gain of that algorithm's parameter block, whose
    /// description starts with the algorithm's name.
    #[test]
    fn every_tuning_box_names_the_algorithm_of_its_gain() {
        let mut tuned = 0;
        for v in info().variables.iter() {
            let Some(t) = v.tuning else { continue };
            assert!(
                Algorithm::from_name(t.group).is_some(),
                "{}: its tuning box is in the group {:?}, no algorithm",
                v.name,
                t.group
            );
            assert!(
                v.description.starts_with(&format!("{}: ", t.group)),
                "{} is tuned with {} but its description does not name it",
                v.name,
                t.group
            );
            tuned += 1;
        }
        assert!(tuned > 0, "no tuning box at all");
    }

    #[test]
    fn start_values_read_back_as_the_blocks_defaults() {
        let v = Values::from_start(info().variables);
        let (alg, c, l) = params_from(&v).unwrap();
        assert_eq!(alg, Algorithm::EsoRbf);
        assert_eq!(c, ControllerParams::default());
        assert_eq!(l, AlgorithmParams::default());
        let mut w = Values::from_start(info().variables);
        Setup::default().write(&mut w);
        assert_eq!(w, v, "writing the defaults gives the start values");
    }

    /// Every rejection names the parameter by its FMU variable name: zero out each Real
    /// parameter (where its range allows) for each algorithm, and when initialization refuses
    /// it, the message must say "NAME = 0".
    #[test]
    fn validation_messages_use_the_fmu_names() {
        use fmi2::variables::Type;
        let mut refused = 0;
        for alg in Algorithm::ALL {
            for var in info()
                .variables
                .iter()
                .filter(|v| v.kind == Kind::FixedParameter)
            {
                let Type::Real { min, .. } = var.ty else {
                    continue;
                };
                if min.is_some_and(|lo| lo > 0.0) {
                    continue;
                }
                let mut v = Values::from_start(info().variables);
                v.integer[info().vr("algorithm") as usize] = alg.index();
                v.real[var.vr as usize] = 0.0;
                if let Err(msg) = build(&v) {
                    refused += 1;
                    assert!(
                        msg.contains(&format!("{} = 0", var.name)),
                        "{} = 0 with {}: the message does not name it: {msg}",
                        var.name,
                        alg.name()
                    );
                }
            }
        }
        assert!(refused > 30, "only {refused} refusals checked");
    }

    /// The outputs checked for finiteness after each step are every Real output, in table
    /// order, each once.
    #[test]
    fn real_outputs_are_every_real_output_once() {
        let names: Vec<&str> = real_outputs().map(|v| v.name).collect();
        let want: Vec<&str> = info()
            .variables
            .iter()
            .filter(|v| v.kind.is_output() && matches!(v.ty, fmi2::variables::Type::Real { .. }))
            .map(|v| v.name)
            .collect();
        assert_eq!(names, want);
        for n in [
            "u1",
            "u4",
            "weight_norm",
            "switching_gain_norm",
            "a_cmd_z",
            "x_d",
        ] {
            assert!(names.contains(&n), "{n} missing from {names:?}");
        }
        assert_eq!(names, real_outputs().map(|v| v.name).collect::<Vec<_>>());
    }
}
