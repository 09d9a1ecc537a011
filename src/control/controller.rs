//! The complete quadrotor controller, independent of the position algorithm: reference,
//! three axis laws, allocation with limits, applied-force feedback, command filters, attitude
//! loop. Plain Rust; the FMI layer wraps it.
//!
//! # One sample ([`Controller::sample`] at time `t`)
//!
//! 1. Reference: the analytic [`Trajectory`] at `t`, or the external reference inputs.
//! 2. Each axis law ([`AxisLaw::update`]) turns its measured position and reference into a
//!    virtual force `u_i` (N, world frame; `u_z` includes the weight support).
//! 3. [`allocate`]: `(u_x, u_y, u_z)` and `ψ_d` → total thrust `u1` and raw `φ_d`, `θ_d`, by exact
//!    inversion of eq. (1), with the tilt and thrust limits.
//! 4. The force actually applied, `u1·b3(φ, θ, ψ)` with the *measured* attitude
//!    ([`applied_forces`]), goes back to each law ([`AxisLaw::applied`]) so observers do not
//!    mistake saturation or attitude lag for disturbance.
//! 5. Command filters ([`CommandFilter`], one per angle) give the desired angles with their
//!    first and second derivatives.
//! 6. The attitude loop ([`AttitudeController`]) gives `u2`, `u3` (N) and `u4` (N·m), eq. (1)'s
//!    units (errata item 12).
//!
//! The laws are `Box<dyn AxisLaw>` so every algorithm of the comparison plugs in unchanged;
//! [`build_laws`](super::algorithms::build_laws) builds the laws of any algorithm.
//!
//! No allocation happens per sample.

use super::allocation::{allocate, applied_forces, Allocation, AllocationParams};
use super::attitude::{wrap_pi, AttitudeCommand, AttitudeController, AttitudeParams};
use super::command_filter::CommandFilter;
use super::law::{require, Axis, AxisContext, AxisLaw, AxisReference};
use super::trajectory::{ReferencePoint, Trajectory};
use fmi2::persist::{Persist, StateError, StateReader, StateWriter};
use fmi2::persist_fields;
use fmi2::variables::{Kind, Variable};

const OUT: Kind = Kind::DiscreteOutput;

const IN: Kind = Kind::Input;

const P: Kind = Kind::FixedParameter;

fmi2::block! {
    /// Parameters of the algorithm-independent part of the controller.
    #[derive(Copy)]
    pub struct ControllerParams {
        /// Controller sample period, s. Default 1e-3 (1 kHz).
        pub dt: f64 = 0 as "sample_period" => Variable::real(P, 1e-3, "s", "Controller sample period.").min(1e-6).max(1.0),
        /// Nominal vehicle mass, kg (Table 1). Default 1.2. Sets the nominal gain `1/m` of every law.
        pub mass: f64 = 1 as "m" => Variable::real(P, 1.2, "kg", "Nominal mass (Table 1): the nominal gain 1/m of every law and the hover trim.").min(1e-06),
        /// Gravitational acceleration, m/s² (Table 1). Default 9.8.
        pub gravity: f64 = 2 as "g" => Variable::real(P, 9.8, "m/s2", "Nominal gravitational acceleration (Table 1).").min(0.0),
        /// Natural frequency of the attitude command filters, rad/s. Default 40.
        pub cmd_filter_omega: f64 = 16 => Variable::real(P, 40.0, "rad/s", "Natural frequency of the attitude command filters (desired rates come from them).").min(0.0).max(10000.0),
        /// Damping ratio of the attitude command filters. Default 1.
        pub cmd_filter_zeta: f64 = 17 => Variable::real(P, 1.0, "", "Damping ratio of the attitude command filters.").min(0.0).max(10.0),
        /// Reference source. Default case1.
        pub trajectory: Trajectory = 1 => Variable::enumeration_of::<Trajectory>(P, 2, "The reference."),
    }
    nested {
        /// Tilt and thrust limits.
        pub allocation: AllocationParams,
        /// Attitude loop (nominal inertias, arm length, bandwidth, torque limits).
        pub attitude: AttitudeParams,
    }
}
impl ControllerParams {
    /// Checks every parameter; the message is a full sentence naming parameter and value.
    pub fn validate(&self) -> Result<(), String> {
        for (n, v) in [
            ("sample_period", self.dt),
            ("m", self.mass),
            ("g", self.gravity),
            ("cmd_filter_omega", self.cmd_filter_omega),
            ("cmd_filter_zeta", self.cmd_filter_zeta),
        ] {
            require(v.is_finite(), n, v, "it must be a finite number.")?;
        }
        require(
            self.dt > 0.0 && self.dt <= 0.1,
            "sample_period",
            self.dt,
            "the sample period must lie in (0, 0.1] s.",
        )?;
        require(
            self.mass > 0.0,
            "m",
            self.mass,
            "the nominal mass must be positive.",
        )?;
        require(
            self.gravity >= 0.0,
            "g",
            self.gravity,
            "gravity must not be negative.",
        )?;
        require(
            self.cmd_filter_omega > 0.0,
            "cmd_filter_omega",
            self.cmd_filter_omega,
            "the command-filter frequency must be positive.",
        )?;
        require(
            self.cmd_filter_zeta > 0.0,
            "cmd_filter_zeta",
            self.cmd_filter_zeta,
            "the command-filter damping must be positive.",
        )?;
        self.allocation.validate()?;
        self.attitude.validate()?;
        let weight = self.mass * self.gravity;
        if self.allocation.u1_max <= weight {
            return Err(format!(
                "Parameter u1_max = {} is invalid: it must exceed the nominal weight m·g = {weight} N or the vehicle cannot hover.",
                self.allocation.u1_max
            ));
        }
        if self.allocation.u1_min >= weight {
            return Err(format!(
                "Parameter u1_min = {} is invalid: it must be below the nominal weight m·g = {weight} N or the vehicle cannot descend.",
                self.allocation.u1_min
            ));
        }
        Ok(())
    }
}

/// The axis contexts every law is built with: sample period, nominal gain `1/m`, gravity on z.
pub fn axis_contexts(p: &ControllerParams) -> [AxisContext; 3] {
    Axis::ALL.map(|axis| AxisContext {
        axis,
        dt: p.dt,
        nominal_gain: 1.0 / p.mass,
        gravity: if axis == Axis::Z { p.gravity } else { 0.0 },
    })
}

fmi2::block! {
    /// Measured state (from the plant's sensors), world frame, z up.
    #[derive(Copy)]
    pub struct Measurement {
        /// Position, m.
        pub x: f64 = 53 => Variable::real(IN, 0.0, "m", "Measured position x, world frame (z up)."),
        pub y: f64 = 54 => Variable::real(IN, 0.0, "m", "Measured position y."),
        pub z: f64 = 55 => Variable::real(IN, 0.0, "m", "Measured position z."),
        /// Euler angles of eq. (1), rad.
        pub phi: f64 = 56 => Variable::real(IN, 0.0, "rad", "Measured roll angle."),
        pub theta: f64 = 57 => Variable::real(IN, 0.0, "rad", "Measured pitch angle."),
        pub psi: f64 = 58 => Variable::real(IN, 0.0, "rad", "Measured yaw angle."),
        /// Their time derivatives, rad/s.
        pub phi_dot: f64 = 59 => Variable::real(IN, 0.0, "rad/s", "Measured roll-angle rate."),
        pub theta_dot: f64 = 60 => Variable::real(IN, 0.0, "rad/s", "Measured pitch-angle rate."),
        pub psi_dot: f64 = 61 => Variable::real(IN, 0.0, "rad/s", "Measured yaw-angle rate."),
    }
}

fmi2::block! {
    /// The reference inputs used with [`Trajectory::External`], world frame.
    #[derive(Copy)]
    pub struct ExternalReference {
        /// Desired position, m.
        pub x_ref: f64 = 62 => Variable::real(IN, 0.0, "m", "Reference position x (trajectory = external)."),
        pub y_ref: f64 = 63 => Variable::real(IN, 0.0, "m", "Reference position y."),
        pub z_ref: f64 = 64 => Variable::real(IN, 0.0, "m", "Reference position z."),
        /// Desired velocity, m/s.
        pub vx_ref: f64 = 65 => Variable::real(IN, 0.0, "m/s", "Reference velocity x."),
        pub vy_ref: f64 = 66 => Variable::real(IN, 0.0, "m/s", "Reference velocity y."),
        pub vz_ref: f64 = 67 => Variable::real(IN, 0.0, "m/s", "Reference velocity z."),
        /// Desired acceleration (feed-forward), m/s².
        pub ax_ref: f64 = 68 => Variable::real(IN, 0.0, "m/s2", "Reference acceleration x (feed-forward)."),
        pub ay_ref: f64 = 69 => Variable::real(IN, 0.0, "m/s2", "Reference acceleration y."),
        pub az_ref: f64 = 70 => Variable::real(IN, 0.0, "m/s2", "Reference acceleration z."),
        /// Desired yaw, rad.
        pub psi_ref: f64 = 71 => Variable::real(IN, 0.0, "rad", "Reference yaw angle."),
    }
}

impl ExternalReference {
    pub fn point(&self) -> ReferencePoint {
        let ax = |pos, vel, acc| AxisReference { pos, vel, acc };
        ReferencePoint {
            axes: [
                ax(self.x_ref, self.vx_ref, self.ax_ref),
                ax(self.y_ref, self.vy_ref, self.ay_ref),
                ax(self.z_ref, self.vz_ref, self.az_ref),
            ],
            psi: self.psi_ref,
        }
    }
}

fmi2::block! {
    /// Everything the controller outputs after a sample.
    #[derive(Copy)]
    pub struct ControllerOutput {
        /// Total thrust, N.
        pub u1: f64 = 72 => Variable::real(OUT, 0.0, "N", "Total thrust."),
        /// Roll input of eq. (1), N (a force, errata item 12).
        pub u2: f64 = 73 => Variable::real(OUT, 0.0, "N", "Roll input (a force entering as l/Ix u2, erratum 12)."),
        /// Pitch input of eq. (1), N.
        pub u3: f64 = 74 => Variable::real(OUT, 0.0, "N", "Pitch input (a force entering as l/Iy u3)."),
        /// Yaw torque of eq. (1), N·m.
        pub u4: f64 = 75 => Variable::real(OUT, 0.0, "N.m", "Yaw torque."),
        /// Desired roll, pitch, yaw as tracked by the attitude loop (command-filter outputs), rad.
        pub phi_d: f64 = 76 => Variable::real(OUT, 0.0, "rad", "Desired roll angle (command-filtered)."),
        pub theta_d: f64 = 77 => Variable::real(OUT, 0.0, "rad", "Desired pitch angle (command-filtered)."),
        pub psi_d: f64 = 78 => Variable::real(OUT, 0.0, "rad", "Desired yaw angle (command-filtered)."),
        /// Estimated position (the laws' observers at this sample), m.
        pub x_hat: f64 = 79 => Variable::real(OUT, 0.0, "m", "Estimated position x (ESO Z1, or the law's observer)."),
        pub y_hat: f64 = 80 => Variable::real(OUT, 0.0, "m", "Estimated position y."),
        pub z_hat: f64 = 81 => Variable::real(OUT, 0.0, "m", "Estimated position z."),
        /// Estimated velocity, m/s.
        pub vx_hat: f64 = 82 => Variable::real(OUT, 0.0, "m/s", "Estimated velocity x (ESO Z2)."),
        pub vy_hat: f64 = 83 => Variable::real(OUT, 0.0, "m/s", "Estimated velocity y."),
        pub vz_hat: f64 = 84 => Variable::real(OUT, 0.0, "m/s", "Estimated velocity z."),
        /// Estimated lumped disturbance acceleration, gravity excluded, m/s².
        pub d_hat_x: f64 = 85 => Variable::real(OUT, 0.0, "m/s2", "Estimated lumped disturbance x (ESO Z3), comparable with the plant's d_x."),
        pub d_hat_y: f64 = 86 => Variable::real(OUT, 0.0, "m/s2", "Estimated lumped disturbance y."),
        pub d_hat_z: f64 = 87 => Variable::real(OUT, 0.0, "m/s2", "Estimated lumped disturbance z, gravity excluded (Z3 + g)."),
        /// Input-gain estimates Ĝ, 1/kg.
        pub g_hat_x: f64 = 88 => Variable::real(OUT, 0.0, "1/kg", "Network estimate G-hat of the input gain, x (eq. 19)."),
        pub g_hat_y: f64 = 89 => Variable::real(OUT, 0.0, "1/kg", "G-hat, y."),
        pub g_hat_z: f64 = 90 => Variable::real(OUT, 0.0, "1/kg", "G-hat, z."),
        /// Norm of all adaptive weights of the three axes together.
        pub weight_norm: f64 = 91 => Variable::real(OUT, 0.0, "1/kg", "Norm of all adaptive weights (network weights; adfoc: switching gains)."),
        /// Tracking error reference − measured, m.
        pub e_x: f64 = 92 => Variable::real(OUT, 0.0, "m", "Tracking error x_d - x."),
        pub e_y: f64 = 93 => Variable::real(OUT, 0.0, "m", "Tracking error y_d - y."),
        pub e_z: f64 = 94 => Variable::real(OUT, 0.0, "m", "Tracking error z_d - z."),
        /// The reference position used in this sample, m.
        pub x_ref_used: f64 = 95 as "x_d" => Variable::real(OUT, 0.0, "m", "Reference position x in use."),
        pub y_ref_used: f64 = 96 as "y_d" => Variable::real(OUT, 0.0, "m", "Reference position y in use."),
        pub z_ref_used: f64 = 97 as "z_d" => Variable::real(OUT, 0.0, "m", "Reference position z in use."),
    }
}
persist_fields!(Allocation {
    u1,
    phi_d,
    theta_d,
    force,
    tilt_limited,
    thrust_limited
});

impl ControllerOutput {
    /// The hover trim: `u1 = m·g`, everything else 0, the gains at `1/m`.
    pub fn hover_trim(p: &ControllerParams) -> ControllerOutput {
        let g = 1.0 / p.mass;
        ControllerOutput {
            u1: p.mass * p.gravity,
            g_hat_x: g,
            g_hat_y: g,
            g_hat_z: g,
            ..Default::default()
        }
    }
}

/// The controller: three axis laws plus the shared allocation and attitude loop.
#[derive(Debug, Clone)]
pub struct Controller {
    p: ControllerParams,
    laws: [Box<dyn AxisLaw>; 3],
    filters: [CommandFilter; 3],
    attitude: AttitudeController,
    out: ControllerOutput,
    alloc: Allocation,
    initialized: bool,
    samples: u64,
    tilt_limited_samples: u64,
    thrust_limited_samples: u64,
}

impl Controller {
    /// Builds the controller from validated parameters and three laws (x, y, z) built with
    /// [`axis_contexts`]`(&params)`.
    pub fn new(params: ControllerParams, laws: [Box<dyn AxisLaw>; 3]) -> Result<Self, String> {
        params.validate()?;
        let f = || CommandFilter::new(params.cmd_filter_omega, params.cmd_filter_zeta, params.dt);
        Ok(Controller {
            filters: [f(), f(), f()],
            attitude: AttitudeController::new(params.attitude),
            out: ControllerOutput::hover_trim(&params),
            alloc: Allocation::default(),
            laws,
            p: params,
            initialized: false,
            samples: 0,
            tilt_limited_samples: 0,
            thrust_limited_samples: 0,
        })
    }

    pub fn params(&self) -> &ControllerParams {
        &self.p
    }

    /// The output of the last sample (the hover trim before the first).
    pub fn output(&self) -> &ControllerOutput {
        &self.out
    }

    /// The last allocation (thrust, raw desired angles, limit flags).
    pub fn allocation(&self) -> &Allocation {
        &self.alloc
    }

    /// Samples since reset, and how many of them had the tilt or the thrust limit active.
    pub fn sample_counts(&self) -> (u64, u64, u64) {
        (
            self.samples,
            self.tilt_limited_samples,
            self.thrust_limited_samples,
        )
    }

    pub fn laws(&self) -> &[Box<dyn AxisLaw>; 3] {
        &self.laws
    }

    /// Resets to the start state at time `t0` (s) for the measured state `meas`: laws start at
    /// the measured positions (with the trajectory's reference; with the external reference the
    /// measured position and zero velocity), the command filters at the measured attitude with
    /// zero rates. The output becomes the hover trim.
    pub fn reset(&mut self, meas: &Measurement, t0: f64) {
        let r = self.p.trajectory.evaluate(t0).unwrap_or_else(|| {
            ExternalReference {
                x_ref: meas.x,
                y_ref: meas.y,
                z_ref: meas.z,
                psi_ref: meas.psi,
                ..Default::default()
            }
            .point()
        });
        self.reset_with(meas, &r);
    }

    /// As [`Controller::reset`] with the external reference given (used for the first sample
    /// when no explicit reset came).
    pub fn reset_with_reference(
        &mut self,
        meas: &Measurement,
        t0: f64,
        ext_ref: &ExternalReference,
    ) {
        let r = self
            .p
            .trajectory
            .evaluate(t0)
            .unwrap_or_else(|| ext_ref.point());
        self.reset_with(meas, &r);
    }

    fn reset_with(&mut self, meas: &Measurement, r: &ReferencePoint) {
        let pos = [meas.x, meas.y, meas.z];
        for (i, law) in self.laws.iter_mut().enumerate() {
            law.reset(pos[i], &r.axes[i]);
        }
        self.filters[0].reset(meas.phi, 0.0);
        self.filters[1].reset(meas.theta, 0.0);
        self.filters[2].reset(meas.psi, 0.0);
        self.out = ControllerOutput::hover_trim(&self.p);
        self.alloc = Allocation::default();
        self.initialized = true;
        self.samples = 0;
        self.tilt_limited_samples = 0;
        self.thrust_limited_samples = 0;
    }

    /// A notice one of the laws wants logged (e.g. the first projection of Ĝ), or `None`.
    pub fn take_notice(&mut self) -> Option<String> {
        self.laws.iter_mut().find_map(|l| l.take_notice())
    }

    /// One controller sample at time `t` (s) with the measured state and the external reference
    /// (used only with [`Trajectory::External`]). Resets first if no reset came yet.
    pub fn sample(
        &mut self,
        t: f64,
        meas: &Measurement,
        ext_ref: &ExternalReference,
    ) -> &ControllerOutput {
        if !self.initialized {
            self.reset_with_reference(meas, t, ext_ref);
        }
        let r = self
            .p
            .trajectory
            .evaluate(t)
            .unwrap_or_else(|| ext_ref.point());
        let pos = [meas.x, meas.y, meas.z];
        let mut f = [0.0; 3];
        for i in 0..3 {
            f[i] = self.laws[i].update(pos[i], &r.axes[i]);
        }
        let a = allocate(f, r.psi, &self.p.allocation);
        let applied = applied_forces(a.u1, meas.phi, meas.theta, meas.psi);
        for (law, &fa) in self.laws.iter_mut().zip(&applied) {
            law.applied(fa);
        }
        // Yaw: command the nearest equivalent of ψ_d to the filter's current value.
        let psi_now = self.filters[2].state()[0];
        let psi_cmd = psi_now + wrap_pi(r.psi - psi_now);
        let fp = self.filters[0].step(a.phi_d);
        let ft = self.filters[1].step(a.theta_d);
        let fy = self.filters[2].step(psi_cmd);
        let cmd = AttitudeCommand {
            angle: [fp.value, ft.value, fy.value],
            rate: [fp.rate, ft.rate, fy.rate],
            acc: [fp.acc, ft.acc, fy.acc],
        };
        let [u2, u3, u4] = self.attitude.control(
            &cmd,
            [meas.phi, meas.theta, meas.psi],
            [meas.phi_dot, meas.theta_dot, meas.psi_dot],
        );
        let e = [
            self.laws[0].estimates(),
            self.laws[1].estimates(),
            self.laws[2].estimates(),
        ];
        let wn =
            (e[0].weight_norm.powi(2) + e[1].weight_norm.powi(2) + e[2].weight_norm.powi(2)).sqrt();
        self.out = ControllerOutput {
            u1: a.u1,
            u2,
            u3,
            u4,
            phi_d: fp.value,
            theta_d: ft.value,
            psi_d: wrap_pi(fy.value),
            x_hat: e[0].pos,
            y_hat: e[1].pos,
            z_hat: e[2].pos,
            vx_hat: e[0].vel,
            vy_hat: e[1].vel,
            vz_hat: e[2].vel,
            d_hat_x: e[0].disturbance,
            d_hat_y: e[1].disturbance,
            d_hat_z: e[2].disturbance,
            g_hat_x: e[0].gain,
            g_hat_y: e[1].gain,
            g_hat_z: e[2].gain,
            weight_norm: wn,
            e_x: r.axes[0].pos - meas.x,
            e_y: r.axes[1].pos - meas.y,
            e_z: r.axes[2].pos - meas.z,
            x_ref_used: r.axes[0].pos,
            y_ref_used: r.axes[1].pos,
            z_ref_used: r.axes[2].pos,
        };
        self.alloc = a;
        self.samples += 1;
        self.tilt_limited_samples += u64::from(a.tilt_limited);
        self.thrust_limited_samples += u64::from(a.thrust_limited);
        &self.out
    }
}

/// Saves the laws (each its own state), the command filters, the last output and allocation,
/// and the counters. The parameters are not saved: a state is restored into a controller built
/// with the same parameters and laws.
impl Persist for Controller {
    fn save(&self, w: &mut StateWriter) {
        for law in &self.laws {
            law.save(w);
        }
        self.filters.save(w);
        self.out.save(w);
        self.alloc.save(w);
        self.initialized.save(w);
        self.samples.save(w);
        self.tilt_limited_samples.save(w);
        self.thrust_limited_samples.save(w);
    }
    fn load(&mut self, r: &mut StateReader<'_>) -> Result<(), StateError> {
        for law in &mut self.laws {
            law.load(r)?;
        }
        self.filters.load(r)?;
        self.out.load(r)?;
        self.alloc.load(r)?;
        self.initialized.load(r)?;
        self.samples.load(r)?;
        self.tilt_limited_samples.load(r)?;
        self.thrust_limited_samples.load(r)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::algorithms::{build_laws, Algorithm, AlgorithmParams};
    use crate::control::allocation::body_z;
    use crate::control::eso_rbf::{Adaptation, EsoRbfParams};
    use crate::control::ladrc::LadrcParams;

    fn eso_rbf_laws(
        lp: &EsoRbfParams,
        ctx: &[AxisContext; 3],
    ) -> Result<[Box<dyn AxisLaw>; 3], String> {
        let p = ControllerParams {
            dt: ctx[0].dt,
            mass: 1.0 / ctx[0].nominal_gain,
            gravity: ctx[2].gravity,
            ..ControllerParams::default()
        };
        let laws = AlgorithmParams {
            eso_rbf: *lp,
            ..AlgorithmParams::default()
        };
        build_laws(Algorithm::EsoRbf, &laws, &p)
    }

    fn ladrc_laws(
        lp: &LadrcParams,
        ctx: &[AxisContext; 3],
    ) -> Result<[Box<dyn AxisLaw>; 3], String> {
        let p = ControllerParams {
            dt: ctx[0].dt,
            mass: 1.0 / ctx[0].nominal_gain,
            gravity: ctx[2].gravity,
            ..ControllerParams::default()
        };
        let laws = AlgorithmParams {
            ladrc: *lp,
            ..AlgorithmParams::default()
        };
        build_laws(Algorithm::Ladrc, &laws, &p)
    }

    // ---------------------------------------------------------------------------------------
    // A minimal eq. (1) simulation (the real plant crate is written elsewhere): Table 1
    // parameters, gravity as in errata item 1 (z̈ = cθcφ·u1/m − g + d), the disturbance as an
    // acceleration (errata item 2, the reading in which the paper's m/s² signals are used as
    // given), RK4 with 1e-4 s steps, inputs held over each 1 ms controller sample.
    // ---------------------------------------------------------------------------------------

    const M: f64 = 1.2;
    const G: f64 = 9.8;
    const IX: f64 = 1.7e-2;
    const IY: f64 = 1.7e-2;
    const IZ: f64 = 2.8e-2;
    const L: f64 = 0.16;

    type State = [f64; 12];
    type Disturbance = Box<dyn Fn(f64) -> [f64; 3]>;

    fn rhs(s: &State, u: [f64; 4], d: [f64; 3]) -> State {
        let b = body_z(s[6], s[7], s[8]);
        let (pd, td, sd) = (s[9], s[10], s[11]);
        [
            s[3],
            s[4],
            s[5],
            b[0] * u[0] / M + d[0],
            b[1] * u[0] / M + d[1],
            b[2] * u[0] / M - G + d[2],
            pd,
            td,
            sd,
            td * sd * (IY - IZ) / IX + L / IX * u[1],
            pd * sd * (IZ - IX) / IY + L / IY * u[2],
            pd * td * (IX - IY) / IZ + u[3] / IZ,
        ]
    }

    fn rk4(s: &mut State, u: [f64; 4], t: f64, h: f64, dist: &dyn Fn(f64) -> [f64; 3]) {
        let add = |a: &State, b: &State, k: f64| {
            let mut o = *a;
            for i in 0..12 {
                o[i] += k * b[i];
            }
            o
        };
        let k1 = rhs(s, u, dist(t));
        let k2 = rhs(&add(s, &k1, h / 2.0), u, dist(t + h / 2.0));
        let k3 = rhs(&add(s, &k2, h / 2.0), u, dist(t + h / 2.0));
        let k4 = rhs(&add(s, &k3, h), u, dist(t + h));
        for i in 0..12 {
            s[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }

    fn measure(s: &State) -> Measurement {
        Measurement {
            x: s[0],
            y: s[1],
            z: s[2],
            phi: s[6],
            theta: s[7],
            psi: s[8],
            phi_dot: s[9],
            theta_dot: s[10],
            psi_dot: s[11],
        }
    }

    /// Advances the plant over one controller sample `[t, t + dt)`.
    fn plant_step(
        s: &mut State,
        o: &ControllerOutput,
        t: f64,
        dt: f64,
        dist: &dyn Fn(f64) -> [f64; 3],
    ) {
        let sub = 10;
        let h = dt / sub as f64;
        for j in 0..sub {
            rk4(s, [o.u1, o.u2, o.u3, o.u4], t + j as f64 * h, h, dist);
        }
    }

    /// The paper's Case 1 payload signals (m/s²) from `t_on`, plus a constant offset.
    fn case1_payload(t_on: f64, offset: [f64; 3]) -> impl Fn(f64) -> [f64; 3] {
        move |t| {
            if t < t_on {
                return [0.0; 3];
            }
            [
                -1.6 * (0.1 * t).sin() + 0.8 * (0.44 * t).sin() + offset[0],
                1.5 * (0.4 * t).sin() + 1.5 * (0.7 * t).cos() + offset[1],
                (0.7 * t).cos() + offset[2],
            ]
        }
    }

    /// The paper's Case 2 payload signals (m/s²) from `t_on`.
    fn case2_payload(t_on: f64) -> impl Fn(f64) -> [f64; 3] {
        move |t| {
            if t < t_on {
                return [0.0; 3];
            }
            [
                -1.5 * (0.2 * t).sin() + 0.7 * (0.6 * t).cos(),
                2.0 * t.sin(),
                2.0 * (0.3 * t).cos(),
            ]
        }
    }

    /// A deterministic stand-in for the paper's "white noise with a peak value of 5" wind: a
    /// uniform value in [−5, 5] N per axis, held for 0.1 s (errata item 11: the hold period is
    /// not given), divided by m as an acceleration.
    fn wind(t: f64) -> [f64; 3] {
        let slot = (t / 0.1).floor() as u64;
        let mut out = [0.0; 3];
        for (i, o) in out.iter_mut().enumerate() {
            let mut z = slot
                .wrapping_mul(3)
                .wrapping_add(i as u64)
                .wrapping_add(0x9e37_79b9_7f4a_7c15);
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            z ^= z >> 31;
            let u = (z >> 11) as f64 / (1u64 << 53) as f64;
            *o = (10.0 * u - 5.0) / M;
        }
        out
    }

    fn eso_rbf_controller(traj: Trajectory, adaptation: Adaptation) -> Controller {
        let p = ControllerParams {
            trajectory: traj,
            ..Default::default()
        };
        let lp = EsoRbfParams {
            adaptation,
            ..Default::default()
        };
        Controller::new(p, eso_rbf_laws(&lp, &axis_contexts(&p)).unwrap()).unwrap()
    }

    #[derive(Debug, Default)]
    struct Run {
        rmse_all: [f64; 3],
        rmse_window: [f64; 3],
        max_err_window: [f64; 3],
        u1_std_window: f64,
        u1_mean_window: f64,
        /// rms of the sample-to-sample change of u1 over the window, N (chatter).
        u1_delta_rms_window: f64,
        /// Dominant frequency of u1 over the window from the crossings of its mean, Hz.
        u1_crossing_hz: f64,
        /// rms over the window of u1 minus the thrust an ideal controller needs,
        /// `m‖(ẍ_d − d_x, ÿ_d − d_y, z̈_d + g − d_z)‖`, N: the part of u1's variation that is not
        /// disturbance rejection.
        u1_excess_rms_window: f64,
        on_bound_fraction: [f64; 3],
        d_hat_err_rms_window: [f64; 3],
        tilt_fraction: f64,
    }

    /// Runs a closed loop for `t_end` s from rest at `start`; statistics "window" are over
    /// `t ≥ t_win`.
    fn simulate(
        ctl: &mut Controller,
        start: [f64; 3],
        t_end: f64,
        t_win: f64,
        dist: &dyn Fn(f64) -> [f64; 3],
    ) -> Run {
        let dt = ctl.params().dt;
        let p = EsoRbfParams::default();
        let mut s: State = [0.0; 12];
        s[..3].copy_from_slice(&start);
        ctl.reset(&measure(&s), 0.0);
        let n = (t_end / dt).round() as usize;
        let (mut se_all, mut se_win, mut max_win) = ([0.0; 3], [0.0; 3], [0.0f64; 3]);
        let (mut u_sum, mut u_sq, mut n_win) = (0.0, 0.0, 0usize);
        let (mut du_sq, mut u_prev) = (0.0, f64::NAN);
        let mut u_hist = Vec::with_capacity(n);
        let mut excess_sq = 0.0;
        let mut on_bound = [0usize; 3];
        let mut d_err = [0.0; 3];
        let ext = ExternalReference::default();
        for k in 0..n {
            let t = k as f64 * dt;
            let o = *ctl.sample(t, &measure(&s), &ext);
            let vals = [
                o.u1,
                o.u2,
                o.u3,
                o.u4,
                o.phi_d,
                o.theta_d,
                o.psi_d,
                o.x_hat,
                o.d_hat_z,
                o.g_hat_z,
                o.weight_norm,
            ];
            assert!(
                vals.iter().all(|v| v.is_finite()),
                "non-finite output at t = {t}: {o:?}"
            );
            let e = [o.e_x, o.e_y, o.e_z];
            let g = [o.g_hat_x, o.g_hat_y, o.g_hat_z];
            let dh = [o.d_hat_x, o.d_hat_y, o.d_hat_z];
            let dtrue = dist(t);
            for i in 0..3 {
                se_all[i] += e[i] * e[i];
                if t >= t_win {
                    se_win[i] += e[i] * e[i];
                    max_win[i] = max_win[i].max(e[i].abs());
                    let tol = 1e-9;
                    if (g[i] - p.g_hat_min).abs() < tol || (g[i] - p.g_hat_max).abs() < tol {
                        on_bound[i] += 1;
                    }
                    d_err[i] += (dh[i] - dtrue[i]).powi(2);
                }
            }
            if t >= t_win {
                n_win += 1;
                u_sum += o.u1;
                u_sq += o.u1 * o.u1;
                if u_prev.is_finite() {
                    du_sq += (o.u1 - u_prev).powi(2);
                }
                u_prev = o.u1;
                u_hist.push(o.u1);
                let acc = ctl
                    .params()
                    .trajectory
                    .evaluate(t)
                    .map_or([0.0; 3], |r| r.axes.map(|a| a.acc));
                let need = [acc[0] - dtrue[0], acc[1] - dtrue[1], acc[2] + G - dtrue[2]];
                let ideal = M * (need[0] * need[0] + need[1] * need[1] + need[2] * need[2]).sqrt();
                excess_sq += (o.u1 - ideal).powi(2);
            }
            plant_step(&mut s, &o, t, dt, dist);
        }
        let mean = u_sum / n_win as f64;
        let crossings = u_hist
            .windows(2)
            .filter(|w| (w[0] - mean) * (w[1] - mean) < 0.0)
            .count();
        let (samples, tilt, _) = ctl.sample_counts();
        Run {
            rmse_all: se_all.map(|v| (v / n as f64).sqrt()),
            rmse_window: se_win.map(|v| (v / n_win as f64).sqrt()),
            max_err_window: max_win,
            u1_std_window: (u_sq / n_win as f64 - mean * mean).max(0.0).sqrt(),
            u1_mean_window: mean,
            u1_delta_rms_window: (du_sq / (n_win - 1) as f64).sqrt(),
            u1_crossing_hz: crossings as f64 / 2.0 / (n_win as f64 * dt),
            u1_excess_rms_window: (excess_sq / n_win as f64).sqrt(),
            on_bound_fraction: on_bound.map(|c| c as f64 / n_win as f64),
            d_hat_err_rms_window: d_err.map(|v| (v / n_win as f64).sqrt()),
            tilt_fraction: tilt as f64 / samples as f64,
        }
    }

    fn fmt3(v: [f64; 3]) -> String {
        format!("[{:.4}, {:.4}, {:.4}]", v[0], v[1], v[2])
    }

    #[test]
    fn hover_trim_before_the_first_sample() {
        let c = eso_rbf_controller(Trajectory::Hover, Adaptation::SemiImplicit);
        let o = c.output();
        assert_eq!(o.u1, 1.2 * 9.8);
        assert_eq!(
            (o.u2, o.u3, o.u4, o.phi_d, o.theta_d, o.psi_d),
            (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
        );
        let mut c2 = c.clone();
        c2.reset(&Measurement::default(), 0.0);
        assert_eq!(c2.output(), o);
    }

    #[test]
    fn hover_at_the_reference_is_an_exact_equilibrium() {
        let mut c = eso_rbf_controller(Trajectory::Hover, Adaptation::SemiImplicit);
        let m = Measurement {
            z: 1.0,
            ..Default::default()
        };
        c.reset(&m, 0.0);
        let o = *c.sample(0.0, &m, &ExternalReference::default());
        assert!((o.u1 - 11.76).abs() < 1e-12);
        assert!(o.u2.abs() < 1e-12 && o.u3.abs() < 1e-12 && o.u4.abs() < 1e-12);
        assert_eq!((o.e_x, o.e_y, o.e_z), (0.0, 0.0, 0.0));
    }

    #[test]
    fn persist_round_trip_is_bit_identical() {
        let dist = case1_payload(0.2, [0.3, -0.2, 0.5]);
        let mut a = eso_rbf_controller(Trajectory::Case1, Adaptation::SemiImplicit);
        let mut s: State = [0.0; 12];
        a.reset(&measure(&s), 0.0);
        let ext = ExternalReference::default();
        let dt = 1e-3;
        let mut k = 0usize;
        let run =
            |c: &mut Controller, s: &mut State, k: &mut usize, n: usize| -> Vec<ControllerOutput> {
                let mut outs = Vec::new();
                for _ in 0..n {
                    let t = *k as f64 * dt;
                    let o = *c.sample(t, &measure(s), &ext);
                    outs.push(o);
                    plant_step(s, &o, t, dt, &dist);
                    *k += 1;
                }
                outs
            };
        run(&mut a, &mut s, &mut k, 500);
        let o500 = *a.output();
        let mut w = StateWriter::new();
        a.save(&mut w);
        let bytes = w.into_bytes();
        let (s_saved, k_saved) = (s, k);
        let oa = run(&mut a, &mut s, &mut k, 500);
        // A controller built from scratch, restored from the bytes saved after sample 500,
        // replays samples 500..1000 with the plant state of that moment.
        let mut b = eso_rbf_controller(Trajectory::Case1, Adaptation::SemiImplicit);
        let mut r = StateReader::new(&bytes);
        b.load(&mut r).unwrap();
        r.finish().unwrap();
        let bits = |o: &ControllerOutput| {
            let mut w = StateWriter::new();
            o.save(&mut w);
            w.into_bytes()
        };
        assert_eq!(bits(b.output()), bits(&o500));
        let (mut s2, mut k2) = (s_saved, k_saved);
        let ob = run(&mut b, &mut s2, &mut k2, 500);
        assert_eq!(oa.len(), 500);
        for (i, (x, y)) in oa.iter().zip(&ob).enumerate() {
            assert_eq!(bits(x), bits(y), "sample {} differs after restore", 500 + i);
        }
        assert_eq!(s, s2, "plant trajectories diverged");
        // The restored controller's state equals the original's at the same sample.
        let mut wa = StateWriter::new();
        a.save(&mut wa);
        let mut wb = StateWriter::new();
        b.save(&mut wb);
        assert_eq!(wa.into_bytes(), wb.into_bytes());
        // A clone continues identically as well.
        let mut c = a.clone();
        let (mut s3, mut k3) = (s, k);
        let oa = run(&mut a, &mut s, &mut k, 500);
        let oc = run(&mut c, &mut s3, &mut k3, 500);
        assert!(oa.iter().zip(&oc).all(|(x, y)| bits(x) == bits(y)));
        // Every truncation is refused.
        for cut in [0, 1, bytes.len() / 2, bytes.len() - 1] {
            let mut d = eso_rbf_controller(Trajectory::Case1, Adaptation::SemiImplicit);
            assert!(d.load(&mut StateReader::new(&bytes[..cut])).is_err());
        }
    }

    #[test]
    fn never_nan_from_finite_inputs() {
        struct Rng(u64);
        impl Rng {
            fn next(&mut self) -> f64 {
                self.0 ^= self.0 >> 12;
                self.0 ^= self.0 << 25;
                self.0 ^= self.0 >> 27;
                (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
            }
            fn wide(&mut self, scale: f64) -> f64 {
                let m = [0.0, 1e-3, 1.0, 10.0, 1e3, 1e6][(self.next() * 6.0) as usize];
                (2.0 * self.next() - 1.0) * m * scale
            }
        }
        let mut rng = Rng(7);
        for adaptation in Adaptation::ALL {
            let p = ControllerParams {
                trajectory: Trajectory::External,
                ..Default::default()
            };
            let lp = EsoRbfParams {
                adaptation,
                ..Default::default()
            };
            let mut laws: Vec<Controller> = vec![
                Controller::new(p, eso_rbf_laws(&lp, &axis_contexts(&p)).unwrap()).unwrap(),
                Controller::new(
                    p,
                    ladrc_laws(&LadrcParams::default(), &axis_contexts(&p)).unwrap(),
                )
                .unwrap(),
            ];
            for c in &mut laws {
                for k in 0..5000 {
                    let m = Measurement {
                        x: rng.wide(1.0),
                        y: rng.wide(1.0),
                        z: rng.wide(1.0),
                        phi: rng.wide(1e-2),
                        theta: rng.wide(1e-2),
                        psi: rng.wide(1e-2),
                        phi_dot: rng.wide(1.0),
                        theta_dot: rng.wide(1.0),
                        psi_dot: rng.wide(1.0),
                    };
                    let e = ExternalReference {
                        x_ref: rng.wide(1.0),
                        y_ref: rng.wide(1.0),
                        z_ref: rng.wide(1.0),
                        vx_ref: rng.wide(1.0),
                        vy_ref: rng.wide(1.0),
                        vz_ref: rng.wide(1.0),
                        ax_ref: rng.wide(1.0),
                        ay_ref: rng.wide(1.0),
                        az_ref: rng.wide(1.0),
                        psi_ref: rng.wide(1e-2),
                    };
                    let o = *c.sample(k as f64 * 1e-3, &m, &e);
                    let mut w = StateWriter::new();
                    o.save(&mut w);
                    let b = w.into_bytes();
                    for ch in b.chunks(8) {
                        let v = f64::from_bits(u64::from_le_bytes(ch.try_into().unwrap()));
                        assert!(v.is_finite(), "sample {k}: {o:?}");
                    }
                    let p = c.params().allocation;
                    assert!(o.u1 >= p.u1_min && o.u1 <= p.u1_max);
                }
            }
        }
    }

    #[test]
    fn validation_messages() {
        let d = ControllerParams::default();
        assert!(d.validate().is_ok());
        let e = ControllerParams { dt: 0.0, ..d }.validate().unwrap_err();
        assert!(e.contains("sample_period = 0"), "{e}");
        let e = ControllerParams { mass: -1.0, ..d }.validate().unwrap_err();
        assert!(e.contains("m = -1"), "{e}");
        let e = ControllerParams {
            cmd_filter_omega: f64::NAN,
            ..d
        }
        .validate()
        .unwrap_err();
        assert!(e.contains("cmd_filter_omega = NaN"), "{e}");
        let mut p = d;
        p.allocation.u1_max = 10.0;
        let e = p.validate().unwrap_err();
        assert!(e.contains("u1_max = 10") && e.contains("hover"), "{e}");
        let mut p = d;
        p.allocation.u1_min = 20.0;
        let e = p.validate().unwrap_err();
        assert!(e.contains("u1_min = 20"), "{e}");
        let mut p = d;
        p.attitude.att_omega = -2.0;
        assert!(p.validate().unwrap_err().contains("att_omega = -2"));
        let laws = eso_rbf_laws(&EsoRbfParams::default(), &axis_contexts(&d)).unwrap();
        assert!(Controller::new(ControllerParams { gravity: -9.8, ..d }, laws).is_err());
    }

    #[test]
    fn external_reference_is_followed() {
        let p = ControllerParams {
            trajectory: Trajectory::External,
            ..Default::default()
        };
        let mut c = Controller::new(
            p,
            eso_rbf_laws(&EsoRbfParams::default(), &axis_contexts(&p)).unwrap(),
        )
        .unwrap();
        let mut s: State = [0.0; 12];
        let ext = ExternalReference {
            x_ref: 1.0,
            y_ref: -0.5,
            z_ref: 2.0,
            psi_ref: 0.3,
            ..Default::default()
        };
        c.reset_with_reference(&measure(&s), 0.0, &ext);
        let none = |_t: f64| [0.0; 3];
        for k in 0..15_000 {
            let t = k as f64 * 1e-3;
            let o = *c.sample(t, &measure(&s), &ext);
            assert_eq!((o.x_ref_used, o.y_ref_used, o.z_ref_used), (1.0, -0.5, 2.0));
            plant_step(&mut s, &o, t, 1e-3, &none);
        }
        assert!(
            (s[0] - 1.0).abs() < 0.02 && (s[1] + 0.5).abs() < 0.02 && (s[2] - 2.0).abs() < 0.02,
            "{s:?}"
        );
        assert!((s[8] - 0.3).abs() < 1e-3, "yaw {}", s[8]);
    }

    /// The closed loops of the paper's Case 1 and Case 2 on the eq. (1) simulation above:
    /// undisturbed and with the paper's payload signals (plus a constant offset in Case 1).
    #[test]
    fn closed_loop_case1_case2_tracks_with_bounded_error() {
        let t_end = 60.0;
        let scenarios: Vec<(&str, Trajectory, Disturbance, f64, f64)> = vec![
            (
                "case1 undisturbed",
                Trajectory::Case1,
                Box::new(|_| [0.0; 3]),
                10.0,
                0.05,
            ),
            (
                "case1 payload(t≥20 s)+const",
                Trajectory::Case1,
                Box::new(case1_payload(20.0, [0.5, -0.5, -1.0])),
                20.0,
                0.08,
            ),
            (
                "case2 undisturbed",
                Trajectory::Case2,
                Box::new(|_| [0.0; 3]),
                10.0,
                0.05,
            ),
            (
                "case2 payload(t≥25 s)",
                Trajectory::Case2,
                Box::new(case2_payload(25.0)),
                25.0,
                0.08,
            ),
            (
                "case1 payload+wind(t≥20 s)",
                Trajectory::Case1,
                Box::new(|t| {
                    let (p, w) = (
                        case1_payload(20.0, [0.0; 3])(t),
                        if t >= 20.0 { wind(t) } else { [0.0; 3] },
                    );
                    [p[0] + w[0], p[1] + w[1], p[2] + w[2]]
                }),
                20.0,
                0.3,
            ),
            (
                "case2 payload+wind(t≥25 s)",
                Trajectory::Case2,
                Box::new(|t| {
                    let (p, w) = (
                        case2_payload(25.0)(t),
                        if t >= 25.0 { wind(t) } else { [0.0; 3] },
                    );
                    [p[0] + w[0], p[1] + w[1], p[2] + w[2]]
                }),
                25.0,
                0.3,
            ),
        ];
        for (name, traj, dist, t_win, bound) in scenarios {
            let mut c = eso_rbf_controller(traj, Adaptation::SemiImplicit);
            let r = simulate(&mut c, [0.0; 3], t_end, t_win, &*dist);
            println!(
                "eso_rbf {name:30}: RMSE whole 60 s {} m, RMSE t≥{t_win} s {} m, max|e| t≥{t_win} s {} m, \
                 d̂ error rms {} m/s², Ĝ on bound {}, tilt-limited {:.3}",
                fmt3(r.rmse_all),
                fmt3(r.rmse_window),
                fmt3(r.max_err_window),
                fmt3(r.d_hat_err_rms_window),
                fmt3(r.on_bound_fraction),
                r.tilt_fraction
            );
            for i in 0..3 {
                assert!(
                    r.max_err_window[i] < bound,
                    "{name}: axis {i} max error {} ≥ {bound}",
                    r.max_err_window[i]
                );
            }
            assert!(r.rmse_all.iter().all(|v| v.is_finite() && *v < 5.0));
        }
    }

    /// The figures of errata item 10: std of u1 at undisturbed hover and under the Case 1
    /// payload signals (from t = 0 at hover; from t = 20 s on the Case 1 trajectory), explicit
    /// vs semi-implicit weight update, for the paper's γ = 1000 and for γ = 100; and the time Ĝ
    /// spends on its bounds.
    #[test]
    fn explicit_vs_semi_implicit_u1_std_and_time_on_bounds() {
        let mut figures = Vec::new();
        for gamma in [1000.0, 100.0] {
            for adaptation in Adaptation::ALL {
                let scenarios: [(&str, Trajectory, Disturbance, f64, f64); 3] = [
                    (
                        "hover undisturbed",
                        Trajectory::Hover,
                        Box::new(|_: f64| [0.0; 3]),
                        40.0,
                        10.0,
                    ),
                    (
                        "hover case1 payload",
                        Trajectory::Hover,
                        Box::new(case1_payload(0.0, [0.0; 3])),
                        40.0,
                        10.0,
                    ),
                    (
                        "case1 payload t≥20",
                        Trajectory::Case1,
                        Box::new(case1_payload(20.0, [0.0; 3])),
                        60.0,
                        20.0,
                    ),
                ];
                for (name, traj, dist, t_end, t_win) in scenarios {
                    let p = ControllerParams {
                        trajectory: traj,
                        ..Default::default()
                    };
                    let lp = EsoRbfParams {
                        adaptation,
                        gamma,
                        ..Default::default()
                    };
                    let mut c =
                        Controller::new(p, eso_rbf_laws(&lp, &axis_contexts(&p)).unwrap()).unwrap();
                    let r = simulate(&mut c, [0.0; 3], t_end, t_win, &*dist);
                    println!(
                        "γ={gamma:<5} {:13} {name:20} (t ≥ {t_win} s): u1 mean {:.3} N, std {:.3e} N, u1 − ideal rms {:.3e} N, \
                         rms Δu1/sample {:.3e} N, mean crossings {:5.1} Hz, RMSE {} m, Ĝ on bound {}",
                        adaptation.name(),
                        r.u1_mean_window,
                        r.u1_std_window,
                        r.u1_excess_rms_window,
                        r.u1_delta_rms_window,
                        r.u1_crossing_hz,
                        fmt3(r.rmse_window),
                        fmt3(r.on_bound_fraction)
                    );
                    figures.push((gamma, adaptation, name, r));
                }
            }
        }
        let get = |g: f64, a: Adaptation, n: &str| {
            &figures
                .iter()
                .find(|f| f.0 == g && f.1 == a && f.2 == n)
                .unwrap()
                .3
        };
        // Semi-implicit: a quiet hover; explicit: the ~30 Hz limit cycle of errata item 10.
        let semi = get(1000.0, Adaptation::SemiImplicit, "hover undisturbed");
        let expl = get(1000.0, Adaptation::Explicit, "hover undisturbed");
        assert!(semi.u1_std_window < 0.01, "{semi:?}");
        assert!(expl.u1_std_window > 1.0, "{expl:?}");
        assert!((20.0..45.0).contains(&expl.u1_crossing_hz), "{expl:?}");
        // Under disturbance the semi-implicit update has far less excess thrust than explicit.
        for n in ["hover case1 payload", "case1 payload t≥20"] {
            let (s, e) = (
                get(1000.0, Adaptation::SemiImplicit, n),
                get(1000.0, Adaptation::Explicit, n),
            );
            assert!(
                s.u1_excess_rms_window < 0.5 * e.u1_excess_rms_window,
                "{n}: {s:?} vs {e:?}"
            );
        }
    }

    #[test]
    fn ladrc_controller_flies_case1() {
        let p = ControllerParams::default();
        let mut c = Controller::new(
            p,
            ladrc_laws(&LadrcParams::default(), &axis_contexts(&p)).unwrap(),
        )
        .unwrap();
        let r = simulate(&mut c, [0.0; 3], 40.0, 20.0, &case1_payload(20.0, [0.0; 3]));
        println!(
            "ladrc case1 payload(t≥20 s): RMSE whole {} m, t≥20 s {} m",
            fmt3(r.rmse_all),
            fmt3(r.rmse_window)
        );
        assert!(r.max_err_window.iter().all(|e| *e < 0.5));
    }

    /// Cost of one whole controller sample (three ESO-RBF axes + allocation + filters +
    /// attitude), replaying the measurements of a recorded Case 1 closed loop so the inputs are
    /// realistic. Run with `cargo test --release -- --ignored --nocapture timing`.
    #[test]
    #[ignore]
    fn timing_per_sample() {
        let mut c = eso_rbf_controller(Trajectory::Case1, Adaptation::SemiImplicit);
        let mut s: State = [0.0; 12];
        c.reset(&measure(&s), 0.0);
        let ext = ExternalReference::default();
        let dist = case1_payload(5.0, [0.0; 3]);
        let n = 20_000;
        let mut meas = Vec::with_capacity(n);
        for k in 0..n {
            let t = k as f64 * 1e-3;
            meas.push(measure(&s));
            let o = *c.sample(t, &measure(&s), &ext);
            plant_step(&mut s, &o, t, 1e-3, &dist);
        }
        let reps = 50;
        let mut ctls: Vec<Controller> = (0..reps)
            .map(|_| {
                let mut c = eso_rbf_controller(Trajectory::Case1, Adaptation::SemiImplicit);
                c.reset(&meas[0], 0.0);
                c
            })
            .collect();
        let start = std::time::Instant::now();
        let mut acc = 0.0;
        for c in &mut ctls {
            for (k, m) in meas.iter().enumerate() {
                acc += c.sample(k as f64 * 1e-3, m, &ext).u1;
            }
        }
        let ns = start.elapsed().as_nanos() as f64 / (n * reps) as f64;
        println!("controller sample: {ns:.1} ns (checksum {acc:.3})");
        if !cfg!(debug_assertions) {
            assert!(ns < 1000.0, "{ns} ns per sample");
        }
    }
}
