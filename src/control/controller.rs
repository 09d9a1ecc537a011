//! The complete quadrotor controller, independent of the position algorithm: reference,
//! three axis laws, allocation with limits, applied-force feedback, command filters, attitude
//! loop. Plain Rust; the FMI layer wraps it.
//!
//! # One sample ([`Controller::sample`] at time `t`)
//!
//! 1. Reference: the analytic [`Trajectory`](super::trajectory::Trajectory) at `t`, or the
//!    external reference inputs — as given (`reference_filter = none`) or their positions
//!    through the type-3 tracking loop of [`reference_filter`](super::reference_filter), which
//!    derives velocity and acceleration (`third_order`, the default). With a built-in trajectory
//!    a non-zero reference input is ignored, and said once (a `logEvents` notice).
//! 2. Each axis law ([`AxisLaw::update`]) turns its measured position and reference into a
//!    virtual force `u_i` (N, world frame; `u_z` includes the weight support).
//! 3. [`allocate`]: `(u_x, u_y, u_z)` and a heading (the measured yaw, or `ψ_d`: `tilt_heading`)
//!    → total thrust `u1` and raw `φ_d`, `θ_d`, by exact inversion of eq. (1), with the tilt and
//!    thrust limits.
//! 4. The force actually applied, `u1·b3(φ, θ, ψ)` with the *measured* attitude
//!    ([`applied_forces`]), goes back to each law ([`AxisLaw::applied`]) so observers do not
//!    mistake saturation or attitude lag for disturbance.
//! 5. Command filters ([`CommandFilter`], one per angle) give the desired angles with their
//!    first and second derivatives.
//! 6. The attitude loop ([`AttitudeController`]) gives `u2`, `u3` (N) and `u4` (N·m), eq. (1)'s
//!    units (errata item 12).
//!
//! The output `a_cmd` is step 3's force as an acceleration: `u1·b3(φ_d, θ_d, ψ)/m − g·e_z`
//! (ψ the heading of `tilt_heading`; m/s², world frame, z up, gravity excluded, so 0 at hover)
//! with the allocation's thrust and
//! unfiltered desired angles — what the position loop asks of the vehicle after the tilt and
//! thrust limits. A user with a point-mass plant `ẍ = a_cmd (+ disturbances)` feeds back the
//! attitude that realises it; the controller's `phi_d`, `theta_d`, `psi_d` (command-filtered,
//! ≈ 50 ms behind) serve (`point_mass_plant_driven_by_a_cmd_tracks_a_circle` below).
//!
//! With `inner_loop = cascaded` steps 4–6 become: command filters → the cascaded angle → rate
//! loop ([`CascadedAttitude`]) → the prioritised mixer into the rotor envelope → the outputs
//! `u1..u4` are the mix of the desaturated rotor thrusts, and step 4 uses the thrust *after* the
//! mixer, `mix.u[0]·b3(φ, θ, ψ)` with the measured attitude, so no law integrates a force the
//! rotors did not give. `inner_loop = paper_pd` (the default) is exactly the sequence above.
//!
//! The laws are `Box<dyn AxisLaw>` so every algorithm of the comparison plugs in unchanged;
//! [`build_laws`](super::algorithms::build_laws) builds the laws of any algorithm.
//!
//! No allocation happens per sample.
//!
//! The parameters live in [`params`](super::params), the inputs and outputs in
//! [`signals`](super::signals); both are re-exported here.

use super::allocation::{allocate, applied_forces, body_to_world, body_z, Allocation, TiltHeading};
use super::attitude::{wrap_pi, AttitudeCommand, AttitudeController};
use super::cascade::{CascadedAttitude, InnerLoop};
use super::command_filter::CommandFilter;
use super::indi_attitude::IndiAttitude;
use super::law::{AxisLaw, AxisSensing};
use super::reference_filter::{AxisTracker, ReferenceFilter};
use super::signals::ActuatorFeedback;
use super::trajectory::{ReferencePoint, Trajectory};
use fmi2::persist::{Persist, StateError, StateReader, StateWriter};
use fmi2::persist_fields;

pub use super::params::{axis_contexts, ControllerParams};
pub use super::signals::{ControllerOutput, ExternalReference, Measurement};

persist_fields!(Allocation {
    u1,
    phi_d,
    theta_d,
    force,
    tilt_limited,
    thrust_limited
});

/// The controller: three axis laws plus the shared allocation and attitude loop.
#[derive(Debug, Clone)]
pub struct Controller {
    p: ControllerParams,
    laws: [Box<dyn AxisLaw>; 3],
    filters: [CommandFilter; 3],
    attitude: AttitudeController,
    cascade: CascadedAttitude,
    indi: IndiAttitude,
    out: ControllerOutput,
    alloc: Allocation,
    initialized: bool,
    samples: u64,
    tilt_limited_samples: u64,
    thrust_limited_samples: u64,
    /// Samples in which the mixer cut roll/pitch, thrust or yaw (cascaded only).
    mixer_limited_samples: u64,
    /// The collective thrust the rotors give now by the actuator model, N: the command with
    /// paper_pd, the first-order rotor model with cascaded (NaN before the first sample).
    thrust_now: f64,
    /// The reference filter's tracking loops, x, y, z (trajectory = external, reference_filter
    /// = third_order).
    trackers: [AxisTracker; 3],
    /// Whether the notice "a reference input is ignored (built-in trajectory)" was given.
    ignored_input_noticed: bool,
    /// Whether the notice "vx_ref..az_ref are ignored (third_order)" was given.
    ignored_derivative_noticed: bool,
    /// A notice of the controller itself waiting for [`Controller::take_notice`] (taken at the
    /// end of every step, so never part of a saved state).
    notice: Option<String>,
}

impl Controller {
    /// Builds the controller from the parameters (the derived ones resolved, every one
    /// validated: [`ControllerParams::resolved`]) and three laws (x, y, z) built with
    /// [`axis_contexts`]`(&params)`.
    pub fn new(params: ControllerParams, laws: [Box<dyn AxisLaw>; 3]) -> Result<Self, String> {
        let params = params.resolved()?;
        let f = || CommandFilter::new(params.cmd_filter_omega, params.cmd_filter_zeta, params.dt);
        Ok(Controller {
            filters: [f(), f(), f()],
            attitude: AttitudeController::new(params.attitude),
            cascade: {
                let c =
                    CascadedAttitude::new(params.attitude, params.rotor, params.cascade, params.dt);
                if params.inner_loop == InnerLoop::Geometric {
                    c.with_so3_error()
                } else {
                    c
                }
            },
            indi: IndiAttitude::new(
                params.attitude,
                params.rotor,
                params.cascade,
                params.indi_attitude,
                params.dt,
            ),
            out: ControllerOutput::hover_trim(&params),
            alloc: Allocation::default(),
            laws,
            p: params,
            initialized: false,
            samples: 0,
            tilt_limited_samples: 0,
            thrust_limited_samples: 0,
            mixer_limited_samples: 0,
            thrust_now: f64::NAN,
            trackers: std::array::from_fn(|_| {
                AxisTracker::new(params.reference_filter_bandwidth, params.dt)
            }),
            ignored_input_noticed: false,
            ignored_derivative_noticed: false,
            notice: None,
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

    /// Samples since reset in which the cascaded loop's mixer had to cut a demand.
    pub fn mixer_limited_samples(&self) -> u64 {
        self.mixer_limited_samples
    }

    pub fn laws(&self) -> &[Box<dyn AxisLaw>; 3] {
        &self.laws
    }

    /// Resets to the start state at time `t0` (s) for the measured state `meas`: laws start at
    /// the measured positions (with the trajectory's reference; with the external reference the
    /// measured position and zero velocity), the command filters at the measured attitude with
    /// zero rates. The output becomes the hover trim.
    ///
    /// With `reference_filter = third_order` the tracking loops start at rest at the measured
    /// position, so the reference moves smoothly from there to the external one.
    pub fn reset(&mut self, meas: &Measurement, t0: f64) {
        let r = match self.trajectory_point(t0) {
            Some(r) => r,
            None => self.restart_external(&ExternalReference {
                x_ref: meas.x,
                y_ref: meas.y,
                z_ref: meas.z,
                psi_ref: meas.psi,
                ..Default::default()
            }),
        };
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
        let r = match self.trajectory_point(t0) {
            Some(r) => r,
            None => self.restart_external(ext_ref),
        };
        self.reset_with(meas, &r);
    }

    /// The built-in trajectory at `t` (s) at `trajectory_speed`, or `None` with the external
    /// reference.
    fn trajectory_point(&self, t: f64) -> Option<ReferencePoint> {
        self.p
            .trajectory
            .evaluate_at_speed(t, self.p.trajectory_speed)
    }

    /// Whether the external reference goes through the tracking loops.
    fn filters_reference(&self) -> bool {
        self.p.trajectory == Trajectory::External
            && self.p.reference_filter == ReferenceFilter::ThirdOrder
    }

    /// The external reference at a reset: the inputs as given, or, with the filter, their
    /// positions at rest (where the tracking loops restart).
    fn restart_external(&mut self, ext_ref: &ExternalReference) -> ReferencePoint {
        let mut r = ext_ref.point();
        if self.filters_reference() {
            for (axis, tracker) in r.axes.iter_mut().zip(&mut self.trackers) {
                tracker.reset(axis.pos);
                *axis = tracker.reference();
            }
        }
        r
    }

    /// The reference of the sample at `t` (s): the trajectory's, or the external one (through
    /// the tracking loops with `third_order`). Notes, once, inputs that are set but ignored.
    fn reference(&mut self, t: f64, ext_ref: &ExternalReference) -> ReferencePoint {
        if let Some(r) = self.trajectory_point(t) {
            if !self.ignored_input_noticed {
                let values = ext_ref.values();
                if let Some(i) = values.iter().position(|&v| v != 0.0) {
                    self.ignored_input_noticed = true;
                    self.notice = Some(format!(
                        "At t = {t} s the reference input {} = {} is ignored: trajectory = {} follows its built-in reference, and the inputs x_ref ... psi_ref act only with trajectory = external. (Said once.)",
                        ExternalReference::NAMES[i],
                        values[i],
                        self.p.trajectory.name()
                    ));
                }
            }
            return r;
        }
        let mut r = ext_ref.point();
        if self.filters_reference() {
            for (axis, tracker) in r.axes.iter_mut().zip(&mut self.trackers) {
                *axis = tracker.update(axis.pos);
            }
            if !self.ignored_derivative_noticed {
                let values = ext_ref.values();
                if let Some(i) = (3..9).find(|&i| values[i] != 0.0) {
                    self.ignored_derivative_noticed = true;
                    self.notice = Some(format!(
                        "At t = {t} s the reference input {} = {} is ignored: reference_filter = third_order derives velocity and acceleration from x_ref, y_ref, z_ref; set reference_filter = none to use vx_ref ... az_ref as given. (Said once.)",
                        ExternalReference::NAMES[i],
                        values[i]
                    ));
                }
            }
        }
        r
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
        self.mixer_limited_samples = 0;
        self.thrust_now = f64::NAN;
        self.cascade.reset();
        self.indi.reset();
    }

    /// The sensors of this sample per axis ([`AxisSensing`]): the accelerometer's specific
    /// force turned into the world frame by the measured attitude, gravity removed, and the
    /// collective thrust the rotors give now (`actuator_feedback`) along the measured body z.
    /// Before the first sample the model's thrust is the hover trim.
    fn sensing(&self, meas: &Measurement) -> [AxisSensing; 3] {
        let (phi, theta, psi) = (meas.phi, meas.theta, meas.psi);
        let mut acc = body_to_world([meas.acc_x, meas.acc_y, meas.acc_z], phi, theta, psi);
        acc[2] -= self.p.gravity;
        let thrust = match self.p.actuator_feedback {
            ActuatorFeedback::Model if self.thrust_now.is_finite() => self.thrust_now,
            ActuatorFeedback::Model => self.p.mass * self.p.gravity,
            ActuatorFeedback::Telemetry => {
                meas.rotor_thrust_1
                    + meas.rotor_thrust_2
                    + meas.rotor_thrust_3
                    + meas.rotor_thrust_4
            }
        };
        let b = body_z(phi, theta, psi);
        let accelerometer = !(meas.acc_x == 0.0 && meas.acc_y == 0.0 && meas.acc_z == 0.0);
        std::array::from_fn(|i| AxisSensing {
            acc: acc[i],
            force: thrust * b[i],
            accelerometer,
        })
    }

    /// A notice the controller or one of the laws wants logged (e.g. an ignored reference
    /// input, the first projection of Ĝ), or `None`.
    pub fn take_notice(&mut self) -> Option<String> {
        self.notice
            .take()
            .or_else(|| self.laws.iter_mut().find_map(|l| l.take_notice()))
    }

    /// One controller sample at time `t` (s) with the measured state and the external reference
    /// (used only with [`Trajectory::External`](super::trajectory::Trajectory::External)).
    /// Resets first if no reset came yet.
    pub fn sample(
        &mut self,
        t: f64,
        meas: &Measurement,
        ext_ref: &ExternalReference,
    ) -> &ControllerOutput {
        if !self.initialized {
            self.reset_with_reference(meas, t, ext_ref);
        }
        let r = self.reference(t, ext_ref);
        let pos = [meas.x, meas.y, meas.z];
        if self.laws.iter().any(|l| l.senses()) {
            let sensing = self.sensing(meas);
            for (law, s) in self.laws.iter_mut().zip(&sensing) {
                law.sense(s);
            }
        }
        let mut f = [0.0; 3];
        for i in 0..3 {
            f[i] = self.laws[i].update(pos[i], &r.axes[i]);
        }
        let heading = match self.p.allocation.tilt_heading {
            TiltHeading::Measured => meas.psi,
            TiltHeading::Desired => r.psi,
        };
        let a = allocate(f, heading, &self.p.allocation);
        if self.p.inner_loop == InnerLoop::PaperPd {
            let applied = applied_forces(a.u1, meas.phi, meas.theta, meas.psi);
            for (law, &fa) in self.laws.iter_mut().zip(&applied) {
                law.applied(fa);
            }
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
        let angle = [meas.phi, meas.theta, meas.psi];
        let rate = [meas.phi_dot, meas.theta_dot, meas.psi_dot];
        let [u1, u2, u3, u4] = match self.p.inner_loop {
            InnerLoop::PaperPd => {
                let [u2, u3, u4] = self.attitude.control(&cmd, angle, rate);
                self.thrust_now = a.u1;
                [a.u1, u2, u3, u4]
            }
            InnerLoop::Cascaded | InnerLoop::Geometric => {
                let o = self.cascade.control(&cmd, angle, rate, a.u1);
                let m = o.mix;
                self.mixer_limited_samples +=
                    u64::from(m.roll_pitch_limited || m.thrust_limited || m.yaw_limited);
                // The thrust the rotors deliver over the coming sample (the commanded one
                // through the rotor lag), along the measured attitude.
                let u1_realised = self.cascade.realised_collective(m.u[0]);
                self.thrust_now = self.cascade.collective_now();
                let applied = applied_forces(u1_realised, meas.phi, meas.theta, meas.psi);
                for (law, &fa) in self.laws.iter_mut().zip(&applied) {
                    law.applied(fa);
                }
                m.u
            }
            InnerLoop::Indi => {
                let telemetry = (self.p.actuator_feedback == ActuatorFeedback::Telemetry)
                    .then_some([
                        meas.rotor_thrust_1,
                        meas.rotor_thrust_2,
                        meas.rotor_thrust_3,
                        meas.rotor_thrust_4,
                    ]);
                let o = self.indi.control(&cmd, angle, rate, a.u1, telemetry);
                let m = o.mix;
                self.mixer_limited_samples +=
                    u64::from(m.roll_pitch_limited || m.thrust_limited || m.yaw_limited);
                let applied = applied_forces(
                    self.indi.realised_collective(),
                    meas.phi,
                    meas.theta,
                    meas.psi,
                );
                for (law, &fa) in self.laws.iter_mut().zip(&applied) {
                    law.applied(fa);
                }
                self.thrust_now = self.indi.collective_now();
                m.u
            }
        };
        let e = [
            self.laws[0].estimates(),
            self.laws[1].estimates(),
            self.laws[2].estimates(),
        ];
        let norm = |v: [f64; 3]| (v[0].powi(2) + v[1].powi(2) + v[2].powi(2)).sqrt();
        let wn = norm(e.map(|e| e.weight_norm));
        let m = self.p.mass;
        self.out = ControllerOutput {
            u1,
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
            switching_gain_norm: norm(e.map(|e| e.switching_gain)),
            e_x: r.axes[0].pos - meas.x,
            e_y: r.axes[1].pos - meas.y,
            e_z: r.axes[2].pos - meas.z,
            x_ref_used: r.axes[0].pos,
            y_ref_used: r.axes[1].pos,
            z_ref_used: r.axes[2].pos,
            a_cmd_x: a.force[0] / m,
            a_cmd_y: a.force[1] / m,
            a_cmd_z: a.force[2] / m - self.p.gravity,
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
        self.mixer_limited_samples.save(w);
        self.cascade.save(w);
        self.thrust_now.save(w);
        self.indi.save(w);
        self.trackers.save(w);
        self.ignored_input_noticed.save(w);
        self.ignored_derivative_noticed.save(w);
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
        self.mixer_limited_samples.load(r)?;
        self.cascade.load(r)?;
        self.thrust_now.load(r)?;
        self.indi.load(r)?;
        self.trackers.load(r)?;
        self.ignored_input_noticed.load(r)?;
        self.ignored_derivative_noticed.load(r)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    //! The sample loop, persistence and validation without a plant. The closed-loop tests fly
    //! the real plant in `closed_loop/tests/controller.rs` (the controller crate must not
    //! depend on the plant crate).
    use super::*;
    use crate::control::algorithms::{build_laws, Algorithm, AlgorithmParams};
    use crate::control::eso_rbf::{Adaptation, EsoRbfParams};
    use crate::control::law::AxisContext;

    /// The laws of `algorithm` with the given gains, for the contexts' sample period and model.
    fn laws_of(
        algorithm: Algorithm,
        laws: AlgorithmParams,
        ctx: &[AxisContext; 3],
    ) -> Result<[Box<dyn AxisLaw>; 3], String> {
        let p = ControllerParams {
            dt: ctx[0].dt,
            mass: 1.0 / ctx[0].nominal_gain,
            gravity: ctx[2].gravity,
            ..ControllerParams::preset()
        };
        build_laws(algorithm, &laws, &p)
    }

    fn eso_rbf_laws(
        lp: &EsoRbfParams,
        ctx: &[AxisContext; 3],
    ) -> Result<[Box<dyn AxisLaw>; 3], String> {
        let laws = AlgorithmParams {
            eso_rbf: *lp,
            ..AlgorithmParams::preset()
        };
        laws_of(Algorithm::EsoRbf, laws, ctx)
    }

    fn eso_rbf_controller(traj: Trajectory, adaptation: Adaptation) -> Controller {
        let p = ControllerParams {
            trajectory: traj,
            ..ControllerParams::preset()
        };
        let lp = EsoRbfParams {
            adaptation,
            ..EsoRbfParams::preset()
        };
        Controller::new(p, eso_rbf_laws(&lp, &axis_contexts(&p)).unwrap()).unwrap()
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
    fn never_nan_from_finite_inputs() {
        use crate::control::differentiator::testkit::Rng;
        /// A value spanning decades: 0, 1e-3 … 1e6 times `scale`, either sign.
        fn wide(rng: &mut Rng, scale: f64) -> f64 {
            let m = [0.0, 1e-3, 1.0, 10.0, 1e3, 1e6][(rng.next() * 6.0) as usize];
            (2.0 * rng.next() - 1.0) * m * scale
        }
        let mut rng = Rng(7);
        for adaptation in Adaptation::ALL {
            let p = ControllerParams {
                trajectory: Trajectory::External,
                ..ControllerParams::preset()
            };
            let lp = EsoRbfParams {
                adaptation,
                ..EsoRbfParams::preset()
            };
            let mut laws: Vec<Controller> = vec![
                Controller::new(p, eso_rbf_laws(&lp, &axis_contexts(&p)).unwrap()).unwrap(),
                Controller::new(
                    p,
                    laws_of(
                        Algorithm::Ladrc,
                        AlgorithmParams::preset(),
                        &axis_contexts(&p),
                    )
                    .unwrap(),
                )
                .unwrap(),
            ];
            for c in &mut laws {
                for k in 0..5000 {
                    let m = Measurement {
                        x: wide(&mut rng, 1.0),
                        y: wide(&mut rng, 1.0),
                        z: wide(&mut rng, 1.0),
                        phi: wide(&mut rng, 1e-2),
                        theta: wide(&mut rng, 1e-2),
                        psi: wide(&mut rng, 1e-2),
                        phi_dot: wide(&mut rng, 1.0),
                        theta_dot: wide(&mut rng, 1.0),
                        psi_dot: wide(&mut rng, 1.0),
                        acc_x: wide(&mut rng, 10.0),
                        acc_y: wide(&mut rng, 10.0),
                        acc_z: wide(&mut rng, 10.0),
                        rotor_thrust_1: wide(&mut rng, 10.0),
                        rotor_thrust_2: wide(&mut rng, 10.0),
                        rotor_thrust_3: wide(&mut rng, 10.0),
                        rotor_thrust_4: wide(&mut rng, 10.0),
                    };
                    let e = ExternalReference {
                        x_ref: wide(&mut rng, 1.0),
                        y_ref: wide(&mut rng, 1.0),
                        z_ref: wide(&mut rng, 1.0),
                        vx_ref: wide(&mut rng, 1.0),
                        vy_ref: wide(&mut rng, 1.0),
                        vz_ref: wide(&mut rng, 1.0),
                        ax_ref: wide(&mut rng, 1.0),
                        ay_ref: wide(&mut rng, 1.0),
                        az_ref: wide(&mut rng, 1.0),
                        psi_ref: wide(&mut rng, 1e-2),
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

    /// A controller of `algorithm` with default gains and these parameters.
    fn controller(algorithm: Algorithm, p: ControllerParams) -> Controller {
        let laws = laws_of(algorithm, AlgorithmParams::preset(), &axis_contexts(&p)).unwrap();
        Controller::new(p, laws).unwrap()
    }

    fn out_bits(o: &ControllerOutput) -> Vec<u8> {
        let mut w = StateWriter::new();
        o.save(&mut w);
        w.into_bytes()
    }

    /// A wobbling measurement, so every estimate is busy.
    fn wobble(k: usize) -> Measurement {
        let t = k as f64 * 1e-3;
        Measurement {
            x: 0.3 * libm::sin(2.0 * t),
            y: -0.2 * t,
            z: 1.0 + 0.1 * t,
            phi: 0.01,
            theta: -0.02,
            ..Default::default()
        }
    }

    /// With a built-in trajectory the reference inputs change nothing, and the first non-zero
    /// one is said once.
    #[test]
    fn built_in_trajectories_ignore_the_reference_inputs_and_say_so_once() {
        let p = ControllerParams::preset();
        assert_eq!(p.trajectory, Trajectory::Case1);
        let mut quiet = controller(Algorithm::EsoRbf, p);
        let mut set = controller(Algorithm::EsoRbf, p);
        let ext = ExternalReference {
            vy_ref: -0.25,
            z_ref: 2.0,
            ..Default::default()
        };
        let mut notices = Vec::new();
        for k in 0..2000 {
            let t = k as f64 * 1e-3;
            let a = out_bits(quiet.sample(t, &wobble(k), &ExternalReference::default()));
            let b = out_bits(set.sample(t, &wobble(k), &ext));
            assert_eq!(a, b, "sample {k}");
            let about_inputs = |n: &String| n.contains("reference input");
            assert!(!std::iter::from_fn(|| quiet.take_notice()).any(|n| about_inputs(&n)));
            notices.extend(std::iter::from_fn(|| set.take_notice()).filter(about_inputs));
        }
        assert_eq!(notices.len(), 1, "{notices:?}");
        assert!(
            notices[0].starts_with(
                "At t = 0 s the reference input z_ref = 2 is ignored: trajectory = case1"
            ),
            "{}",
            notices[0]
        );
        // The flag is part of the state: a restored controller does not say it again.
        let mut w = StateWriter::new();
        set.save(&mut w);
        let mut again = controller(Algorithm::EsoRbf, p);
        again.load(&mut StateReader::new(&w.into_bytes())).unwrap();
        again.sample(2.0, &wobble(2000), &ext);
        assert!(!std::iter::from_fn(|| again.take_notice()).any(|n| n.contains("reference input")));
    }

    /// third_order reads positions only: velocity and acceleration inputs change nothing and
    /// are said once; none uses them.
    #[test]
    fn third_order_ignores_the_derivative_inputs_and_none_uses_them() {
        let external = |filter| ControllerParams {
            trajectory: Trajectory::External,
            reference_filter: filter,
            ..ControllerParams::preset()
        };
        let p = external(ReferenceFilter::ThirdOrder);
        let positions = |k: usize| {
            let t = k as f64 * 1e-3;
            ExternalReference {
                x_ref: 2.0 * libm::cos(0.5 * t),
                y_ref: 2.0 * libm::sin(0.5 * t),
                z_ref: 1.0,
                ..Default::default()
            }
        };
        let with_derivatives = |k: usize| {
            let t = k as f64 * 1e-3;
            ExternalReference {
                vx_ref: -libm::sin(0.5 * t),
                vy_ref: libm::cos(0.5 * t),
                ax_ref: -0.5 * libm::cos(0.5 * t),
                ..positions(k)
            }
        };
        let mut a = controller(Algorithm::Ladrc, p);
        let mut b = controller(Algorithm::Ladrc, p);
        let mut c = controller(Algorithm::Ladrc, external(ReferenceFilter::None));
        let mut notices = Vec::new();
        let mut differs = false;
        for k in 0..3000 {
            let t = k as f64 * 1e-3;
            let oa = *a.sample(t, &wobble(k), &positions(k));
            let ob = *b.sample(t, &wobble(k), &with_derivatives(k));
            let oc = *c.sample(t, &wobble(k), &with_derivatives(k));
            assert_eq!(out_bits(&oa), out_bits(&ob), "sample {k}");
            differs |= out_bits(&oa) != out_bits(&oc);
            assert!(a.take_notice().is_none() && c.take_notice().is_none());
            notices.extend(std::iter::from_fn(|| b.take_notice()));
            // The filtered reference starts at the input's position and stays close to it.
            let r = positions(k);
            assert!(
                (oa.x_ref_used - r.x_ref).abs() < 0.02 && (oa.y_ref_used - r.y_ref).abs() < 0.1
            );
            assert_eq!(oa.z_ref_used, 1.0);
            assert_eq!(oc.x_ref_used, r.x_ref);
        }
        assert!(
            differs,
            "reference_filter = none must use the velocity inputs"
        );
        assert_eq!(notices.len(), 1, "{notices:?}");
        assert!(
            notices[0].starts_with("At t = 0 s the reference input vy_ref = 1 is ignored: reference_filter = third_order"),
            "{}",
            notices[0]
        );
    }

    /// The tracking loops are part of the saved state: a restored controller continues bit
    /// for bit.
    #[test]
    fn the_reference_filter_state_round_trips() {
        let p = ControllerParams {
            trajectory: Trajectory::External,
            ..ControllerParams::preset()
        };
        let ext = |k: usize| ExternalReference {
            x_ref: libm::sin(0.5 * k as f64 * 1e-3),
            z_ref: 1.0 + 1e-4 * k as f64,
            ..Default::default()
        };
        let mut a = controller(Algorithm::EsoRbf, p);
        for k in 0..500 {
            a.sample(k as f64 * 1e-3, &wobble(k), &ext(k));
        }
        let mut w = StateWriter::new();
        a.save(&mut w);
        let mut b = controller(Algorithm::EsoRbf, p);
        b.load(&mut StateReader::new(&w.into_bytes())).unwrap();
        let mut moved = false;
        for k in 500..1000 {
            let t = k as f64 * 1e-3;
            let oa = *a.sample(t, &wobble(k), &ext(k));
            let ob = *b.sample(t, &wobble(k), &ext(k));
            assert_eq!(out_bits(&oa), out_bits(&ob), "sample {k}");
            moved |= oa.x_ref_used != ext(k).x_ref;
        }
        assert!(moved, "the reference went through the filter");
    }

    /// a_cmd is the allocation's force as an acceleration, gravity excluded: 0 at hover.
    #[test]
    fn a_cmd_is_the_allocated_force_over_the_mass_minus_gravity() {
        let mut c = eso_rbf_controller(Trajectory::Hover, Adaptation::SemiImplicit);
        let m = Measurement {
            z: 1.0,
            ..Default::default()
        };
        c.reset(&m, 0.0);
        let o = *c.sample(0.0, &m, &ExternalReference::default());
        assert!(o.a_cmd_x.abs() < 1e-12 && o.a_cmd_y.abs() < 1e-12 && o.a_cmd_z.abs() < 1e-12);
        let p = *c.params();
        let mut c = eso_rbf_controller(Trajectory::Case2, Adaptation::SemiImplicit);
        for k in 0..3000 {
            let o = *c.sample(k as f64 * 1e-3, &wobble(k), &ExternalReference::default());
            let f = c.allocation().force;
            assert_eq!(
                [o.a_cmd_x, o.a_cmd_y, o.a_cmd_z],
                [f[0] / p.mass, f[1] / p.mass, f[2] / p.mass - p.gravity]
            );
            // Its direction is the desired attitude's body z axis (before the command filters).
            let a = c.allocation();
            let b = super::super::allocation::body_z(a.phi_d, a.theta_d, 0.0);
            let g = [o.a_cmd_x, o.a_cmd_y, o.a_cmd_z + p.gravity];
            for i in 0..3 {
                assert!((g[i] - a.u1 / p.mass * b[i]).abs() < 1e-9, "sample {k}");
            }
        }
    }

    /// A point-mass plant ẍ = a_cmd, fed back the command-filtered desired attitude, flies the
    /// position-only circle (2 m, 0.5 rad/s) with the default reference filter: a_cmd's sign
    /// and frame are the ones the laws assume. Measured: max error over 10–30 s 0.019 m
    /// (eso_rbf) and 0.024 m (ladrc), as on the plant FMU.
    #[test]
    fn point_mass_plant_driven_by_a_cmd_tracks_a_circle() {
        let p = ControllerParams {
            trajectory: Trajectory::External,
            ..ControllerParams::preset()
        };
        for alg in [Algorithm::EsoRbf, Algorithm::Ladrc] {
            let mut c = controller(alg, p);
            let (mut pos, mut vel) = ([2.0, 0.0, 1.0], [0.0; 3]);
            let mut meas = Measurement {
                x: 2.0,
                z: 1.0,
                ..Default::default()
            };
            let h = 1e-3;
            let mut worst = 0.0f64;
            for k in 0..30_000 {
                let t = k as f64 * h;
                let r = [2.0 * libm::cos(0.5 * t), 2.0 * libm::sin(0.5 * t), 1.0];
                if t >= 10.0 {
                    let e = ((pos[0] - r[0]).powi(2)
                        + (pos[1] - r[1]).powi(2)
                        + (pos[2] - r[2]).powi(2))
                    .sqrt();
                    worst = worst.max(e);
                }
                let ext = ExternalReference {
                    x_ref: r[0],
                    y_ref: r[1],
                    z_ref: r[2],
                    ..Default::default()
                };
                let o = *c.sample(t, &meas, &ext);
                let acc = [o.a_cmd_x, o.a_cmd_y, o.a_cmd_z];
                for i in 0..3 {
                    pos[i] += vel[i] * h + 0.5 * acc[i] * h * h;
                    vel[i] += acc[i] * h;
                }
                meas = Measurement {
                    x: pos[0],
                    y: pos[1],
                    z: pos[2],
                    phi: o.phi_d,
                    theta: o.theta_d,
                    psi: o.psi_d,
                    ..Default::default()
                };
            }
            println!(
                "point mass, {}: max error over 10-30 s {worst:.4} m",
                alg.name()
            );
            assert!(worst < 0.05, "{}: {worst} m", alg.name());
        }
    }

    #[test]
    fn validation_messages() {
        let d = ControllerParams::preset();
        assert!(d.validate().is_ok());
        let e = ControllerParams { dt: 0.0, ..d }.validate().unwrap_err();
        assert!(e.contains("sample_period = 0"), "{e}");
        let e = ControllerParams { mass: -1.0, ..d }.validate().unwrap_err();
        assert!(e.contains("m = -1"), "{e}");
        let e = ControllerParams {
            reference_filter_bandwidth: 0.0,
            ..d
        }
        .validate()
        .unwrap_err();
        assert!(e.contains("reference_filter_bandwidth = 0"), "{e}");
        for (bad, shown) in [
            (0.0, "trajectory_speed = 0 "),
            (-1.0, "trajectory_speed = -1 "),
            (f64::NAN, "trajectory_speed = NaN "),
            (10.01, "trajectory_speed = 10.01 "),
        ] {
            let e = ControllerParams {
                trajectory_speed: bad,
                ..d
            }
            .validate()
            .unwrap_err();
            assert!(e.contains(shown), "{e}");
        }
        assert_eq!(d.trajectory_speed, 1.0);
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
        let laws = eso_rbf_laws(&EsoRbfParams::preset(), &axis_contexts(&d)).unwrap();
        assert!(Controller::new(ControllerParams { gravity: -9.8, ..d }, laws).is_err());
    }
}
