//! The parameters of the algorithm-independent part of the controller ([`ControllerParams`]:
//! sample period, nominal mass and gravity, command filters, reference source, allocation
//! limits, attitude loop), their validation, and the [`axis_contexts`] every law is built with.

use super::allocation::AllocationParams;
use super::attitude::AttitudeParams;
use super::cascade::{CascadeParams, InnerLoop};
use super::indi_attitude::IndiAttitudeParams;
use super::law::{require, Axis, AxisContext};
use super::mixer::RotorParams;
use super::reference_filter::{check_bandwidth, ReferenceFilter};
use super::signals::ActuatorFeedback;
use super::time_scale::derived_scale;
use super::trajectory::{check_speed, Trajectory, SPEED_MAX, SPEED_MIN};
use fmi2::variables::{Kind, Variable, DIMENSIONLESS};

const P: Kind = Kind::FixedParameter;

fmi2::block! {
    /// Parameters of the algorithm-independent part of the controller.
    #[derive(Copy)]
    pub struct ControllerParams {
        /// Controller sample period, s. Default 1e-3 (1 kHz). At least 1e-5 s (100 kHz): a
        /// communication step costs one sample per period, and a faster position controller
        /// has no use; the fuzzer found 1e-6 s making a 1 ms step 1000 samples.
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
        /// Bandwidth ω of the reference filter, rad/s: all three poles at −ω. Default 30
        /// (the measurements behind it are in [`super::reference_filter`]).
        pub reference_filter_bandwidth: f64 = 180 => Variable::real(P, 30.0, "rad/s", "reference_filter = third_order: the tracking loop's three poles at -bandwidth. Constant-acceleration motion is followed without steady lag; otherwise the derived acceleration is off by about 3*jerk/bandwidth and the velocity by 3*jerk/bandwidth^2 (a lemniscate with a 1.5 rad/s component of 1 m: 0.34 m/s2 and 11 mm/s at 30 rad/s). A position step overshoots by 21 %, with peak velocity 0.80*bandwidth and acceleration 0.23*bandwidth^2 per metre of step: shape steps and waypoints before the FMU, or use reference_filter = none.").min(0.0).max(10000.0),
        /// The attitude loop and rotor allocation. Default cascaded (real rotors); the paper's
        /// configuration uses paper_pd.
        /// Time scale `s` of the position laws, dimensionless, `0 < s ≤ 1` ([`super::time_scale`]):
        /// each law is flown `s` times slower than its gains say, to keep its bandwidth below a
        /// slow attitude loop's. Default 1 (as tuned); 0: derived, `min(1, rate_crossover/30
        /// rad/s)` with inner_loop = cascaded (30 rad/s: the attitude loop the gains were tuned
        /// behind), 1 with paper_pd.
        pub position_time_scale: f64 = 194 => Variable::real(P, 1.0, DIMENSIONLESS, "Time scale s of the position laws, 0 < s <= 1: every law runs s times slower than its gains say (its linear poles, crossover and filters times s, its linear margins unchanged), to keep it below a slow attitude loop. 1 (default): as tuned. 0: derived, min(1, rate_crossover/30 rad/s) with inner_loop = cascaded -- 30 rad/s is the attitude loop the committed gains were tuned behind (20 ms rotors) -- and 1 with inner_loop = paper_pd. The laws' nonlinear terms with absolute units (MFTSMC's rate clamp, eso_rbf's RBF centres and normalisation force) are not scaled, so a scaled law is not its own flight slowed down: see the documentation before using it.").min(0.0).max(1.0),
        /// Where the rotors' present thrust comes from for the laws that use the actuator
        /// state (indi). Default model.
        pub actuator_feedback: ActuatorFeedback = 43 => Variable::enumeration_of::<ActuatorFeedback>(P, 1, "Where the rotors' present thrust comes from, for the laws that use the actuator state (algorithm = indi; the others ignore it): model (default: the controller's first-order model of its commanded rotors, time constant motor_time_constant with inner_loop = cascaded, the command itself with paper_pd) or telemetry (the sum of the inputs rotor_thrust_1..4)."),
        pub inner_loop: InnerLoop = 10 => Variable::enumeration_of::<InnerLoop>(P, 2, "The attitude loop and rotor allocation: cascaded (default: angle -> rate loop designed for the rotor lag, prioritised mixer into the rotor envelope) or paper_pd (the paper's feedback-linearising PD, u2..u4 unlimited by the rotors).").preset(1.0),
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
        /// The INDI attitude loop's filter (inner_loop = indi; its gains are cascade's).
        pub indi_attitude: IndiAttitudeParams,
    }
}
/// Thrust kept in reserve at the derived tilt limit: at `max_tilt` the rotors still hold
/// altitude with `u1_max cos(max_tilt) = 1.25 m g`, i.e. 25 % of the weight to spare for climbing
/// and for the roll/pitch torque the mixer must fit beside the collective.
pub const TILT_THRUST_MARGIN: f64 = 1.25;
/// The largest derived tilt limit, rad: π/4 (45°, PX4's `MPC_TILTMAX_AIR`).
pub const TILT_MAX_DERIVED: f64 = std::f64::consts::FRAC_PI_4;
/// The smallest tilt limit a vehicle may be derived to, rad: π/12 (15°, a horizontal
/// acceleration of `g tan 15° ≈ 2.6 m/s²`). A vehicle whose rotors cannot hold altitude with the
/// margin at this tilt (thrust/weight below `1.25/cos 15° ≈ 1.29`) is refused.
pub const TILT_MIN_DERIVED: f64 = std::f64::consts::PI / 12.0;
/// The derived minimum vertical force, as a share of the nominal weight `m g`.
pub const FZ_MIN_SHARE: f64 = 0.1;

/// The derived tilt limit, rad, for a total thrust limit `u1_max` (N) and a weight `m g` (N):
/// `min(π/4, acos(1.25 m g / u1_max))`; an error naming the numbers when that is below π/12.
pub fn derived_tilt(u1_max: f64, weight: f64) -> Result<f64, String> {
    let c = TILT_THRUST_MARGIN * weight / u1_max;
    // NaN (a non-finite thrust or weight) is refused too.
    if c.is_nan() || c >= libm::cos(TILT_MIN_DERIVED) {
        return Err(format!(
            "The vehicle cannot fly safely: its rotors give u1_max = {u1_max} N against the weight m g = {weight} N (thrust/weight {:.3}); holding altitude with {:.0} % thrust to spare at a tilt of at least {:.0} degrees needs thrust/weight {:.3} or more. Declare stronger rotors (rotor_thrust_max) or a lighter vehicle (m), or set max_tilt yourself.",
            u1_max / weight,
            (TILT_THRUST_MARGIN - 1.0) * 100.0,
            TILT_MIN_DERIVED.to_degrees(),
            TILT_THRUST_MARGIN / libm::cos(TILT_MIN_DERIVED),
        ));
    }
    Ok(libm::acos(c).min(TILT_MAX_DERIVED))
}

impl ControllerParams {
    /// The parameters with every vehicle-derived value that is 0 (the default: "derived")
    /// replaced by its rule, then validated:
    ///
    /// - `u1_max = 4 rotor_thrust_max` (what the four rotors give);
    /// - `fz_min = 0.1 m g`;
    /// - `max_tilt` by [`derived_tilt`] from `u1_max` and `m g`;
    /// - the cascaded loop's `rate_crossover`, `angle_gain` and `rate_integral_omega` by
    ///   [`CascadeParams::derived`](super::cascade::CascadeParams::derived) from
    ///   `motor_time_constant` and the sample period;
    /// - `position_time_scale` by [`derived_scale`] from the rate crossover (inner_loop =
    ///   cascaded; 1 with paper_pd).
    ///
    /// (The eso_rbf bounds `g_hat_min`, `g_hat_max` are derived from `1/m` by the law itself.)
    /// Refuses, with the numbers, a vehicle whose rotors cannot fly it: a derived tilt below
    /// 15°, or (inner_loop = cascaded) a `u1_max` beyond what the rotors give. Applying it
    /// twice gives the same parameters.
    pub fn resolved(&self) -> Result<ControllerParams, String> {
        let mut p = *self;
        for (n, v) in [
            ("m", p.mass),
            ("g", p.gravity),
            ("rotor_thrust_max", p.rotor.rotor_thrust_max),
            ("u1_max", p.allocation.u1_max),
            ("max_tilt", p.allocation.max_tilt),
            ("fz_min", p.allocation.fz_min),
        ] {
            require(v.is_finite(), n, v, "it must be a finite number.")?;
        }
        p.rotor.validate()?;
        let weight = p.mass * p.gravity;
        let rotors = 4.0 * p.rotor.rotor_thrust_max;
        if p.allocation.u1_max == 0.0 {
            p.allocation.u1_max = rotors;
        } else if p.inner_loop != InnerLoop::PaperPd && p.allocation.u1_max > rotors {
            return Err(format!(
                "Parameter u1_max = {} is invalid: with inner_loop = {} it cannot exceed what the four rotors give, 4 x rotor_thrust_max = {rotors} N (0 derives it).",
                p.allocation.u1_max,
                p.inner_loop.name()
            ));
        }
        if p.allocation.fz_min == 0.0 {
            p.allocation.fz_min = FZ_MIN_SHARE * p.mass * p.gravity;
            if p.allocation.fz_min.is_nan() || p.allocation.fz_min <= 0.0 {
                return Err(format!(
                    "Parameter g = {} is invalid with fz_min = 0: fz_min is derived as 0.1 m g = {} N, which must be positive; give a positive g or set fz_min yourself.",
                    p.gravity, p.allocation.fz_min
                ));
            }
        }
        if p.allocation.max_tilt == 0.0 && p.allocation.u1_max > 0.0 {
            p.allocation.max_tilt = derived_tilt(p.allocation.u1_max, weight)?;
        }
        p.cascade = p.cascade.derived(p.dt);
        p.position_time_scale = p.position_time_scale_in_use();
        p.validate()?;
        Ok(p)
    }

    /// The position laws' time scale in use: `position_time_scale`, or where it is 0
    /// [`derived_scale`] of the (derived) rate crossover with inner_loop = cascaded and 1 with
    /// paper_pd.
    pub fn position_time_scale_in_use(&self) -> f64 {
        if self.position_time_scale != 0.0 {
            return self.position_time_scale;
        }
        match self.inner_loop {
            InnerLoop::Cascaded | InnerLoop::Indi | InnerLoop::Geometric => {
                derived_scale(self.cascade.derived(self.dt).rate_crossover)
            }
            InnerLoop::PaperPd => 1.0,
        }
    }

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
        require(
            (0.0..=1.0).contains(&self.position_time_scale),
            "position_time_scale",
            self.position_time_scale,
            "the position laws' time scale must lie in (0, 1], or be 0 to derive it.",
        )?;
        check_bandwidth(self.reference_filter_bandwidth)?;
        check_speed(self.trajectory_speed)?;
        self.allocation.validate()?;
        self.attitude.validate()?;
        self.rotor.validate()?;
        self.cascade.validate()?;
        self.indi_attitude.validate()?;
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::algorithms::{build_laws, Algorithm, AlgorithmParams};
    use crate::control::controller::Controller;

    /// The paper's vehicle: the derived values the documentation's table gives.
    #[test]
    fn the_paper_vehicle_derives_the_documented_limits_and_gains() {
        let p = ControllerParams::default().resolved().unwrap();
        assert_eq!(p.allocation.u1_max, 32.0);
        assert_eq!(p.allocation.fz_min, 0.1 * 1.2 * 9.8);
        assert_eq!(p.allocation.max_tilt, std::f64::consts::FRAC_PI_4);
        assert_eq!(
            (
                p.cascade.rate_crossover,
                p.cascade.angle_gain,
                p.cascade.rate_integral_omega
            ),
            (30.0, 7.5, 3.0)
        );
        assert_eq!(p.inner_loop, InnerLoop::Cascaded);
        // Idempotent, and what the user sets is kept.
        assert_eq!(p.resolved().unwrap(), p);
        let mut mine = ControllerParams::default();
        mine.allocation.max_tilt = 0.5;
        mine.cascade.rate_crossover = 20.0;
        let r = mine.resolved().unwrap();
        assert_eq!(
            (r.allocation.max_tilt, r.cascade.rate_crossover),
            (0.5, 20.0)
        );
        assert_eq!(r.cascade.angle_gain, 5.0);
    }

    /// A 0.52 kg vehicle with its own rotors is accepted by every law (the Ĝ bounds follow 1/m);
    /// one whose rotors barely lift it is refused with its numbers.
    #[test]
    fn a_light_vehicle_flies_and_an_unflyable_one_is_refused() {
        let mut light = ControllerParams {
            mass: 0.52,
            ..ControllerParams::default()
        };
        light.rotor.rotor_thrust_max = 3.0;
        light.attitude.ix = 0.004;
        light.attitude.iy = 0.004;
        light.attitude.iz = 0.007;
        light.attitude.arm_length = 0.11;
        for alg in Algorithm::ALL {
            let laws = build_laws(alg, &AlgorithmParams::default(), &light).unwrap();
            Controller::new(light, laws).unwrap_or_else(|e| panic!("{}: {e}", alg.name()));
        }
        let r = light.resolved().unwrap();
        assert_eq!(r.allocation.u1_max, 12.0);
        // acos(1.25 * 0.52 * 9.8 / 12) = 58°: capped at 45°.
        assert_eq!(r.allocation.max_tilt, std::f64::consts::FRAC_PI_4);
        // Thrust/weight 1.2: below 1.25/cos 15° = 1.294.
        let heavy = ControllerParams {
            mass: 2.0,
            rotor: RotorParams {
                rotor_thrust_max: 0.3 * 2.0 * 9.8,
                ..light.rotor
            },
            ..light
        };
        let e = heavy.resolved().unwrap_err();
        assert!(
            e.contains("cannot fly safely") && e.contains("thrust/weight 1.200"),
            "{e}"
        );
        // Between the two: thrust/weight 1.4 gives acos(1.25/1.4) = 26.8°.
        let marginal = ControllerParams {
            rotor: RotorParams {
                rotor_thrust_max: 0.35 * 2.0 * 9.8,
                ..light.rotor
            },
            ..heavy
        };
        let t = marginal.resolved().unwrap().allocation.max_tilt;
        assert!((t - libm::acos(1.25 / 1.4)).abs() < 1e-12, "{t}");
        // With the cascaded loop, a u1_max beyond the rotors is refused.
        let mut beyond = ControllerParams::default();
        beyond.allocation.u1_max = 40.0;
        assert!(beyond.resolved().unwrap_err().contains("u1_max = 40"));
    }

    /// The derived inner loop of slower and faster rotors, and of a faster sample rate.
    #[test]
    fn the_inner_loop_follows_the_motor_lag() {
        let at = |tau: f64, dt: f64| {
            CascadeParams {
                motor_time_constant: tau,
                ..CascadeParams::default()
            }
            .derived(dt)
        };
        assert_eq!(at(0.072, 1e-3).rate_crossover, 0.6 / 0.072);
        assert_eq!(at(0.005, 1e-3).rate_crossover, 60.0);
        assert_eq!(at(0.0, 1e-3).rate_crossover, 60.0);
        assert_eq!(at(0.005, 2e-4).rate_crossover, 120.0);
    }
}
