//! The parameters of the algorithm-independent part of the controller ([`ControllerParams`]:
//! sample period, nominal mass and gravity, command filters, reference source, allocation
//! limits, attitude loop), their validation, and the [`axis_contexts`] every law is built with.

use super::allocation::AllocationParams;
use super::attitude::AttitudeParams;
use super::cascade::{CascadeParams, InnerLoop};
use super::law::{require, Axis, AxisContext};
use super::mixer::RotorParams;
use super::reference_filter::{check_bandwidth, ReferenceFilter};
use super::trajectory::{check_speed, Trajectory, SPEED_MAX, SPEED_MIN};
use fmi2::variables::{Kind, Variable, DIMENSIONLESS};

const P: Kind = Kind::FixedParameter;

fmi2::block! {
    /// Parameters of the algorithm-independent part of the controller.
    #[derive(Copy)]
    pub struct ControllerParams {
        /// Controller sample period, s. Default 1e-3 (1 kHz). At least 1e-5 s (100 kHz): a
        /// communication step costs one sample per period, and a faster position controller
        /// has no use; the fuzzer (issue 17) found 1e-6 s making a 1 ms step 1000 samples.
        pub dt: f64 = 0 as "sample_period" => Variable::real(P, 1e-3, "s", "Controller sample period, 1e-5 to 0.1 s (at least 1e-5 s: each communication step costs one sample per period).").min(1e-5).max(0.1),
        /// Nominal vehicle mass, kg (Table 1). Default 1.2. Sets the nominal gain `1/m` of every law.
        pub mass: f64 = 1 as "m" => Variable::real(P, 1.2, "kg", "Nominal mass (Table 1): the nominal gain 1/m of every law and the hover trim.").min(1e-06),
        /// Gravitational acceleration, m/s² (Table 1). Default 9.8.
        pub gravity: f64 = 2 as "g" => Variable::real(P, 9.8, "m/s2", "Nominal gravitational acceleration (Table 1).").min(0.0),
        /// Natural frequency of the attitude command filters, rad/s. Default 40.
        pub cmd_filter_omega: f64 = 16 => Variable::real(P, 40.0, "rad/s", "Natural frequency of the attitude command filters (desired rates come from them).").min(0.0).max(10000.0),
        /// Damping ratio of the attitude command filters. Default 1.
        pub cmd_filter_zeta: f64 = 17 => Variable::real(P, 1.0, DIMENSIONLESS, "Damping ratio of the attitude command filters.").min(0.0).max(10.0),
        /// Reference source. Default case1.
        pub trajectory: Trajectory = 1 => Variable::enumeration_of::<Trajectory>(P, 2, "The reference: a built-in trajectory of the paper (case1, case2, hover), or external (the inputs x_ref ... psi_ref, through reference_filter)."),
        /// Time scale `s` of the built-in trajectories: the reference is `p0(s t)` with velocity
        /// `s ṗ0(s t)` and acceleration `s² p̈0(s t)`, `p0` the trajectory as the paper flies it
        /// ([`Trajectory::evaluate_at_speed`]). Default 1 (the paper's); no effect on hover and
        /// external.
        pub trajectory_speed: f64 = 185 => Variable::real(P, 1.0, DIMENSIONLESS, "trajectory = case1 or case2 (no effect on hover, which is constant, or external): flies the built-in trajectory s = trajectory_speed times as fast, reference position p0(s*t), velocity s*p0'(s*t), acceleration s^2*p0''(s*t), with p0 the trajectory as listed (s = 1, the default: the paper's). case2 at 0.6 is the helix at 0.2 rad/s climbing at 0.48 m/s. 0.001 to 10.").min(SPEED_MIN).max(SPEED_MAX),
        /// How the external reference inputs become the reference (trajectory = external
        /// only; the built-in trajectories are analytic in position, velocity and acceleration
        /// and never filtered). Default third_order: positions only, velocity and acceleration
        /// derived ([`super::reference_filter`]).
        pub reference_filter: ReferenceFilter = 40 => Variable::enumeration_of::<ReferenceFilter>(P, 2, "trajectory = external only (no effect on case1, case2, hover): third_order (default) takes the positions x_ref, y_ref, z_ref and derives velocity and acceleration with a type-3 tracking loop, ignoring vx_ref..az_ref; none uses x_ref..az_ref as given."),
        /// Bandwidth ω of the reference filter, rad/s: all three poles at −ω. Default 10
        /// (the measurements behind it are in [`super::reference_filter`]).
        pub reference_filter_bandwidth: f64 = 180 => Variable::real(P, 10.0, "rad/s", "reference_filter = third_order: the tracking loop's three poles at -bandwidth. Constant-acceleration motion is followed without steady lag; otherwise the derived acceleration is off by about 3*jerk/bandwidth and the velocity by 3*jerk/bandwidth^2 (the 2 m circle at 0.5 rad/s: 0.075 m/s2 and 7.5 mm/s at 10 rad/s). A position step overshoots by 21 %, with peak velocity 0.80*bandwidth and acceleration 0.23*bandwidth^2 per metre of step.").min(0.0).max(10000.0),
        /// The attitude loop and rotor allocation. Default paper_pd (as before).
        pub inner_loop: InnerLoop = 10 => Variable::enumeration_of::<InnerLoop>(P, 1, "The attitude loop and rotor allocation: paper_pd (feedback-linearising PD, unlimited u2..u4) or cascaded (angle -> rate loop, prioritised mixer into the rotor envelope)."),
    }
    nested {
        /// Tilt and thrust limits.
        pub allocation: AllocationParams,
        /// Attitude loop (nominal inertias, arm length, bandwidth, torque limits).
        pub attitude: AttitudeParams,
        /// The rotor envelope (inner_loop = cascaded).
        pub rotor: RotorParams,
        /// The cascaded angle -> rate loop (inner_loop = cascaded).
        pub cascade: CascadeParams,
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
            (
                "reference_filter_bandwidth",
                self.reference_filter_bandwidth,
            ),
            ("trajectory_speed", self.trajectory_speed),
        ] {
            require(v.is_finite(), n, v, "it must be a finite number.")?;
        }
        require(
            self.dt >= 1e-5 && self.dt <= 0.1,
            "sample_period",
            self.dt,
            "the sample period must lie in [1e-5, 0.1] s.",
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
        check_bandwidth(self.reference_filter_bandwidth)?;
        check_speed(self.trajectory_speed)?;
        self.allocation.validate()?;
        self.attitude.validate()?;
        self.rotor.validate()?;
        self.cascade.validate()?;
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
