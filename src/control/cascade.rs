//! The inner loop that respects the actuators: a cascaded angle → rate attitude controller
//! whose torques go through the prioritised rotor mixer ([`mixer`](super::mixer)), selected
//! with `inner_loop = cascaded`, the default. (`inner_loop = paper_pd`, the paper's configuration,
//! is the feedback-linearising PD of [`attitude`](super::attitude) with its unlimited allocation.)
//!
//! # The design
//!
//! The structure is PX4's multicopter controller (`mc_att_control`: a proportional angle loop
//! that gives a rate set-point; `mc_rate_control`: a PI(D) rate loop whose integrator stops in
//! the direction the allocator reports saturated) and Brescianini, Hehn & D'Andrea, "Nonlinear
//! quadrocopter attitude control", ETH Zürich technical report, 2013 (the cascaded
//! angle → rate form with the rate loop several times faster than the angle loop). Per axis
//! (Euler angles and their rates, as eq. (1) writes them; `r`, `ṙ`, `r̈` from the command
//! filters):
//!
//! ```text
//! ω_sp = ṙ + K_a (r − angle)                   |ω_sp| ≤ max_tilt_rate on roll and pitch
//! e_ω  = ω_sp − ω
//! α    = r̈ + Lead(K_r e_ω + I)                  I[k+1] = I[k] + K_r ω_i e_ω T  (|I| ≤ rate_integral_max)
//! Lead(s) = (1 + τ s) / (1 + τ s / 3)           (Tustin at the sample period T)
//! u2 = (I_x / l)(α_φ − θ̇ψ̇ (I_y − I_z)/I_x), u3, u4 as in attitude.rs (the same inversion)
//! ```
//!
//! `r̈` is dropped on an axis whose rate set-point is clamped (it would ask for the motion the
//! clamp just refused). `Lead` cancels the rotor's first-order lag `1/(1 + τ s)` (τ =
//! `motor_time_constant`, 20 ms like the plant) and puts the pole three times further out
//! (Faessler, Falanga & Scaramuzza, "Thrust mixing, saturation, and body-rate control for
//! accurate aggressive quadrotor flight", IEEE RA-L 2017, likewise design the body-rate loop on
//! a first-order motor model).
//!
//! **Numbers** (defaults: `rate_crossover` ω_c = 30 rad/s, `rate_integral_omega` ω_i = 3 rad/s,
//! `angle_gain` K_a = 7.5 1/s = ω_c/4, τ = 20 ms, T = 1 ms; `K_r = ω_c`; margins of the
//! linearised sampled loop — PI·Lead × ZOH × one extra sample of delay × rotor lag × inertia ×
//! integrators, computed by the test `margins_of_the_cascaded_attitude_loop`):
//!
//! | loop (broken at) | crossover | phase margin | gain margin |
//! |---|---|---|---|
//! | rate loop (angle loop open) | 29.6 rad/s | 70° | 27 dB |
//! | attitude, both loops closed (plant input) | 30.5 rad/s | 56° | — |
//! | angle loop (rate set-point) | 8.1 rad/s | 75° | 23 dB |
//!
//! Without the lead (plain P+I with `K_r` chosen for the same crossover through the lag) the
//! same crossovers leave 51° / 37° / 78°: the lag would eat the margin. For comparison, the
//! `paper_pd` loop (`kp = 400`, `kd = 40`) on the same lagging plant has 36° at 34 rad/s.
//!
//! Behind it, the position loop of each law at its published gains (the preset; linearised on the small-angle x
//! channel with the command filter and the attitude tracking response, broken at the force
//! demand; Ĝ and ρ̂ frozen, the sliding laws inside their boundary layers — test
//! `position_loop_margin_behind_the_attitude_loops`, which also prints the `paper_pd` loops and
//! the FMU's defaults, the tuned gains; `margins_for_each_vehicle` prints both loops for every
//! vehicle file):
//!
//! | position law | crossover | phase margin | gain margin |
//! |---|---|---|---|
//! | eso_rbf (ω_o 20, kp 5, kd 8) | 7.89 rad/s | 65° | 11.6 dB |
//! | ladrc (ω_c = √5) | 4.55 rad/s | 64° | 16.5 dB |
//! | smc (k + η/Φ = 11 1/s on s) | 14.0 rad/s | 44° | 6.7 dB |
//! | mftsmc (small signal, \|ε̇\| < v0) | 82.5 rad/s | −112° | −24 dB |
//! | adfoc (ρ̂ = ρ̂(0) = 0) | 9.00 rad/s | 95° | 12.1 dB |
//! | pid | 7.75 rad/s | 66° | 11.8 dB |
//!
//! and at the FMU's defaults (the committed tuning), behind the same loop: eso_rbf 5.98 rad/s,
//! 65°, 14.0 dB; ladrc 5.99 rad/s, 60°, 14.0 dB; smc 11.4 rad/s, 47°, 8.2 dB; adfoc 9.65 rad/s,
//! 59°, 10.7 dB; pid 7.24 rad/s, 49°, 12.5 dB; mftsmc as below.
//!
//! MFTSMC's equivalent term, continued linearly below v0, is a velocity gain 1/(2h) = 500 1/s
//! whatever its gains, so no gain set gives it 30° at small signals; by its describing function
//! it has 30° for velocity-error amplitudes above 15 mm/s (docs/guide/inner-loop.md, "Margins").
//!
//! The tilt itself stays limited by the allocation's `max_tilt`; `max_tilt_rate` (4 rad/s,
//! PX4's `MC_ROLLRATE_MAX` is 220°/s) keeps the rate set-points to what the rotors can reverse:
//! at hover the roll authority without airmode is `l·2·(m g/4)/I_x ≈ 55 rad/s²`, i.e. 4 rad/s
//! is stopped within about 75 ms.
//!
//! # Anti-windup through the cascade
//!
//! - The rate integrator stops integrating in the direction in which the mixer cut that axis
//!   (PX4's saturation flags), and is bounded by `rate_integral_max`.
//! - The angle loop has no integrator; the rate set-point is clamped to `max_tilt_rate`.
//! - The position laws get (through `AxisLaw::applied`) the force of the thrust *after* the
//!   mixer along the measured attitude (see `controller.rs`).

use super::attitude::{wrap_pi, AttitudeCommand, AttitudeParams};
use super::law::require_positive;
use super::mixer::{desaturate, Mix, RotorParams};
use fmi2::persist_fields;
use fmi2::variables::{Kind, Variable};
use nalgebra::{Matrix3, Vector3};

const P: Kind = Kind::FixedParameter;

/// The ratio between the lead's pole and its zero (which sits at the rotor pole 1/τ).
pub const LEAD_RATIO: f64 = 3.0;

fmi2::enumeration! {
    /// Which attitude loop and mixer run behind the position law.
    #[derive(Default)]
    InnerLoop, "inner_loop", "InnerLoop", "The attitude loop and rotor allocation behind the position law." {
        /// The feedback-linearising PD of attitude.rs with the unlimited allocation (the paper's).
        PaperPd = 1, "paper_pd", "Feedback-linearising PD on the angles (att_omega, att_zeta), u2..u4 unlimited by the rotors (the paper's configuration).";
        /// The cascaded angle -> rate loop with the prioritised rotor mixer.
        #[default]
        Cascaded = 2, "cascaded", "Cascaded angle -> rate loop (PX4, Brescianini 2013) designed for the rotor lag, prioritised desaturating mixer into the rotor envelope.";
        /// The cascaded loop with the attitude error on SO(3) (Lee, Leok & McClamroch 2010).
        Geometric = 4, "geometric", "The cascaded loop with the attitude error and the desired body rates of Lee, Leok and McClamroch's geometric control on SO(3) instead of Euler-angle differences; same rate loop and mixer.";
        /// Incremental nonlinear dynamic inversion on the angular acceleration (indi_attitude.rs).
        Indi = 3, "indi", "INDI (Smeur et al. 2016): the angle loop of cascaded, then moment increments from the measured angular acceleration and the rotors' present moments, same mixer; no integrator.";
    }
}

fmi2::block! {
    /// Gains and limits of the cascaded loop.
    #[derive(Copy)]
    pub struct CascadeParams {
        /// Rotor (motor) time constant τ the rate loop is designed for, s. Default 0.02 (the plant's).
        pub motor_time_constant: f64 = 123 => Variable::real(P, 0.02, "s", "Rotor time constant the rate loop compensates (inner_loop = cascaded; the plant's default).").min(0.0).max(1.0),
        /// Rate-loop crossover ω_c, rad/s (K_r = ω_c). Default 0: derived,
        /// `min(0.6/τ, 0.06/T)` ([`derived`](CascadeParams::derived); 30 for τ = 20 ms).
        pub rate_crossover: f64 = 124 => Variable::real(P, 0.0, "rad/s", "Rate-loop crossover frequency (inner_loop = cascaded). 0 (default): derived from the motor lag and the sample period, min(0.6/motor_time_constant, 0.06/sample_period) (30 rad/s for 20 ms rotors at 1 kHz).").min(0.0).max(1000.0).preset(30.0),
        /// Integral corner ω_i of the rate PI, rad/s (K_i = K_r ω_i). Default 0: derived, ω_c/10.
        pub rate_integral_omega: f64 = 125 => Variable::real(P, 0.0, "rad/s", "Rate-loop integral corner: K_i = K_r omega_i (inner_loop = cascaded). 0 (default): derived, rate_crossover/10; rate_integral_max = 0 switches the integrator off.").min(0.0).max(1000.0).preset(3.0),
        /// Angle-loop gain K_a, 1/s. Default 0: derived, ω_c/4.
        pub angle_gain: f64 = 126 => Variable::real(P, 0.0, "1/s", "Angle-loop gain: rate set-point per angle error (inner_loop = cascaded). 0 (default): derived, rate_crossover/4.").min(0.0).max(1000.0).preset(7.5),
        /// Limit of the roll and pitch rate set-points, rad/s. Default 4 (≈ 230°/s).
        pub max_tilt_rate: f64 = 127 => Variable::real(P, 4.0, "rad/s", "Limit of the roll and pitch rate set-points (inner_loop = cascaded).").min(0.0).max(100.0),
        /// Bound of the rate integrator's output, rad/s². Default 20.
        pub rate_integral_max: f64 = 128 => Variable::real(P, 20.0, "rad/s2", "Bound of the rate integrator's angular-acceleration output (inner_loop = cascaded).").min(0.0),
    }
}

/// The derived rate-loop crossover per unit of motor bandwidth: `ω_c = 0.6/τ`. The lead
/// cancels the rotor pole `1/τ` and puts its own pole at `3/τ` ([`LEAD_RATIO`]); at `ω_c τ =
/// 0.6` that pole costs `atan(0.2) ≈ 11°` of phase, which leaves the margins of the table in the
/// module documentation (70° rate loop, 56° attitude) for any τ.
pub const CROSSOVER_PER_MOTOR_BANDWIDTH: f64 = 0.6;
/// The derived rate-loop crossover per unit of sample rate: `ω_c ≤ 0.06/T`. The zero-order hold
/// and the sample of delay cost `1.5 ω_c T` rad of phase: 5° at this bound (60 rad/s at 1 kHz).
pub const CROSSOVER_PER_SAMPLE_RATE: f64 = 0.06;
/// Derived angle-loop gain per unit of rate crossover, `K_a = ω_c/4`: the angle loop four times
/// slower than the rate loop it commands (Brescianini, Hehn & D'Andrea 2013 use 3–5).
pub const ANGLE_GAIN_PER_CROSSOVER: f64 = 0.25;
/// Derived integral corner per unit of rate crossover, `ω_i = ω_c/10`: a decade below the
/// crossover, where the PI costs `atan(0.1) ≈ 6°`.
pub const INTEGRAL_PER_CROSSOVER: f64 = 0.1;

impl CascadeParams {
    /// The gains with every 0 (derived) replaced by its rule, for the sample period `dt` (s):
    /// `ω_c = min(0.6/τ, 0.06/T)` (`0.06/T` for τ = 0), `K_a = ω_c/4`, `ω_i = ω_c/10`. The rate
    /// loop works in angular acceleration and [`CascadedAttitude`] turns it into u2..u4 through
    /// the nominal inertias and arm (`u2 = (I_x/l) α_φ`, …), so with the vehicle's inertias and
    /// arm declared the rule needs only the motor lag and the sample period.
    pub fn derived(&self, dt: f64) -> CascadeParams {
        let mut p = *self;
        if p.rate_crossover == 0.0 {
            let by_sample = CROSSOVER_PER_SAMPLE_RATE / dt;
            p.rate_crossover = if p.motor_time_constant > 0.0 {
                (CROSSOVER_PER_MOTOR_BANDWIDTH / p.motor_time_constant).min(by_sample)
            } else {
                by_sample
            };
        }
        if p.angle_gain == 0.0 {
            p.angle_gain = ANGLE_GAIN_PER_CROSSOVER * p.rate_crossover;
        }
        if p.rate_integral_omega == 0.0 {
            p.rate_integral_omega = INTEGRAL_PER_CROSSOVER * p.rate_crossover;
        }
        p
    }

    pub fn validate(&self) -> Result<(), String> {
        require_positive(
            "rate_crossover",
            self.rate_crossover,
            "the rate-loop crossover must be positive.",
        )?;
        require_positive(
            "angle_gain",
            self.angle_gain,
            "the angle-loop gain must be positive.",
        )?;
        require_positive(
            "max_tilt_rate",
            self.max_tilt_rate,
            "the tilt-rate limit must be positive.",
        )?;
        for (n, v) in [
            ("motor_time_constant", self.motor_time_constant),
            ("rate_integral_omega", self.rate_integral_omega),
            ("rate_integral_max", self.rate_integral_max),
        ] {
            if !v.is_finite() || v < 0.0 {
                return Err(format!(
                    "Parameter {n} = {v} is invalid: it must be a finite non-negative number."
                ));
            }
        }
        Ok(())
    }
}

/// Tustin coefficients of `(1 + a s)/(1 + b s)` at the sample period `dt`:
/// `y[k] = c0 x[k] + c1 x[k−1] − d1 y[k−1]`.
pub fn lead_coefficients(tau: f64, dt: f64) -> [f64; 3] {
    let (a, b) = (tau, tau / LEAD_RATIO);
    let den = dt + 2.0 * b;
    [
        (dt + 2.0 * a) / den,
        (dt - 2.0 * a) / den,
        (dt - 2.0 * b) / den,
    ]
}

/// Shares `[c_mean, c_end]` of a command step held over one sample `dt` that a first-order
/// lag of time constant `tau` passes on average over the sample and at its end:
/// `c_end = 1 − e^(−dt/τ)`, `c_mean = 1 − (τ/dt)·c_end` (both 1 for τ = 0).
pub fn lag_shares(tau: f64, dt: f64) -> [f64; 2] {
    if tau <= 0.0 || dt <= 0.0 {
        return [1.0, 1.0];
    }
    let r = dt / tau;
    let c_end = -libm::expm1(-r);
    [1.0 - c_end / r, c_end]
}

/// One sample of the first-order rotor model: `state` (what the rotors give now; NaN starts it
/// at the command) moves towards `cmd` held over the sample with the shares `lag` of
/// [`lag_shares`]; returns the mean over the sample.
pub fn lag_step(state: &mut f64, cmd: f64, lag: [f64; 2]) -> f64 {
    if !state.is_finite() {
        *state = cmd;
    }
    let [c_mean, c_end] = lag;
    let step = cmd - *state;
    let mean = *state + c_mean * step;
    *state += c_end * step;
    mean
}

/// `R = Rz(ψ) Ry(θ) Rx(φ)` of the Euler angles `[φ, θ, ψ]` (rad), body to world.
pub fn rotation(e: [f64; 3]) -> Matrix3<f64> {
    let (sf, cf) = libm::sincos(e[0]);
    let (st, ct) = libm::sincos(e[1]);
    let (sp, cp) = libm::sincos(e[2]);
    Matrix3::new(
        cp * ct,
        cp * st * sf - sp * cf,
        cp * st * cf + sp * sf,
        sp * ct,
        sp * st * sf + cp * cf,
        sp * st * cf - cp * sf,
        -st,
        ct * sf,
        ct * cf,
    )
}

/// The body rates `Ω = W(φ, θ) η̇` of the Euler-angle rates `η̇` (rad/s) at the angles `e`.
pub fn body_rates(e: [f64; 3], eta_dot: [f64; 3]) -> Vector3<f64> {
    let (sf, cf) = libm::sincos(e[0]);
    let (st, ct) = libm::sincos(e[1]);
    Vector3::new(
        eta_dot[0] - st * eta_dot[2],
        cf * eta_dot[1] + sf * ct * eta_dot[2],
        -sf * eta_dot[1] + cf * ct * eta_dot[2],
    )
}

/// The Euler-angle rates `η̇ = W(φ, θ)⁻¹ Ω` of the body rates `Ω` (rad/s) at the angles `e`
/// (|θ| < 90°, which the plant's validity range guarantees).
pub fn euler_rates(e: [f64; 3], omega: Vector3<f64>) -> [f64; 3] {
    let (sf, cf) = libm::sincos(e[0]);
    let (st, ct) = libm::sincos(e[1]);
    let t = st / ct;
    [
        omega[0] + sf * t * omega[1] + cf * t * omega[2],
        cf * omega[1] - sf * omega[2],
        (sf * omega[1] + cf * omega[2]) / ct,
    ]
}

/// The angle loop of `inner_loop = geometric`: Lee, Leok & McClamroch, "Geometric tracking
/// control of a quadrotor UAV on SE(3)", CDC 2010, eqs. (10)–(11). With `R` the measured and
/// `R_d` the desired attitude (command-filtered angles) and `Ω_d` the desired body rates,
///
/// ```text
///   e_R  = ½ (R_dᵀ R − Rᵀ R_d)^∨                      (rad, body frame)
///   Ω_sp = Rᵀ R_d Ω_d − K_a e_R                       (rad/s, body frame)
/// ```
///
/// so Lee's moment `−k_R e_R − k_Ω (Ω − Rᵀ R_d Ω_d)` is this angle loop and the rate loop's
/// proportional part with `k_R = K_r K_a`, `k_Ω = K_r` (per unit inertia). The set-point is
/// returned as Euler-angle rates (`W⁻¹ Ω_sp`), the coordinates of eq. (1) the rate loop runs in.
/// Small errors give the Euler loop's set-point; large ones (a yaw error beside a tilt) are
/// measured along the geodesic instead of per angle.
pub fn so3_rate_setpoint(cmd: &AttitudeCommand, angle: [f64; 3], angle_gain: f64) -> [f64; 3] {
    let r = rotation(angle);
    let rd = rotation(cmd.angle);
    let m = rd.transpose() * r - r.transpose() * rd;
    let e_r = 0.5 * Vector3::new(m[(2, 1)], m[(0, 2)], m[(1, 0)]);
    let omega_d = body_rates(cmd.angle, cmd.rate);
    let sp = r.transpose() * rd * omega_d - angle_gain * e_r;
    euler_rates(angle, sp)
}

/// The angle loop of the attitude loops behind the mixer (`cascaded`, `geometric`, `indi`):
/// per axis the rate set-point `ω_sp = ṙ + K_a (r − angle)` (the yaw error wrapped; with `so3`
/// [`so3_rate_setpoint`]), clamped to `max_tilt_rate` on roll and pitch, and the feed-forward
/// `r̈`, dropped on an axis whose set-point is clamped (it would ask for the motion the clamp
/// just refused). Returns the set-points (rad/s), the feed-forwards (rad/s²) and which of roll
/// and pitch were clamped.
pub fn angle_loop(
    cmd: &AttitudeCommand,
    angle: [f64; 3],
    p: &CascadeParams,
    so3: bool,
) -> ([f64; 3], [f64; 3], [bool; 2]) {
    let so3_sp = so3.then(|| so3_rate_setpoint(cmd, angle, p.angle_gain));
    let (mut rate_sp, mut ff, mut limited) = ([0.0; 3], [0.0; 3], [false; 2]);
    for i in 0..3 {
        let mut sp = match so3_sp {
            Some(sp) => sp[i],
            None => {
                let e = if i == 2 {
                    wrap_pi(cmd.angle[i] - angle[i])
                } else {
                    cmd.angle[i] - angle[i]
                };
                cmd.rate[i] + p.angle_gain * e
            }
        };
        ff[i] = cmd.acc[i];
        if i < 2 && sp.abs() > p.max_tilt_rate {
            sp = sp.clamp(-p.max_tilt_rate, p.max_tilt_rate);
            limited[i] = true;
            ff[i] = 0.0;
        }
        rate_sp[i] = sp;
    }
    (rate_sp, ff, limited)
}

/// The cascaded attitude controller with its mixer. State: the rate integrators and the lead
/// filters.
#[derive(Debug, Clone, PartialEq)]
pub struct CascadedAttitude {
    att: AttitudeParams,
    rotor: RotorParams,
    p: CascadeParams,
    dt: f64,
    lead: [f64; 3],
    /// Integrator outputs, rad/s².
    integ: [f64; 3],
    /// Lead filter input and output of the last sample.
    lead_x: [f64; 3],
    lead_y: [f64; 3],
    /// The collective thrust the rotors deliver now by the first-order rotor model, N (NaN
    /// until the first sample).
    u1_realised: f64,
    /// Over one sample: the share of a command step that reaches the rotors' mean thrust
    /// (`c_mean`) and their thrust at its end (`c_end`); see [`Self::realised_collective`].
    lag: [f64; 2],
    /// The angle loop's error on SO(3) (`inner_loop = geometric`, [`so3_rate_setpoint`])
    /// instead of the Euler-angle differences.
    so3: bool,
}

persist_fields!(CascadedAttitude {
    integ,
    lead_x,
    lead_y,
    u1_realised
});

/// What one sample of the cascaded loop commands.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CascadeOutput {
    /// The mixer's result: rotor thrusts and the commanded u1..u4.
    pub mix: Mix,
    /// The rate set-points, rad/s.
    pub rate_sp: [f64; 3],
    /// Whether the roll/pitch rate set-point was clamped.
    pub rate_limited: [bool; 2],
}

impl CascadedAttitude {
    pub fn new(att: AttitudeParams, rotor: RotorParams, p: CascadeParams, dt: f64) -> Self {
        CascadedAttitude {
            att,
            rotor,
            p,
            dt,
            lead: lead_coefficients(p.motor_time_constant, dt),
            integ: [0.0; 3],
            lead_x: [0.0; 3],
            lead_y: [0.0; 3],
            u1_realised: f64::NAN,
            lag: lag_shares(p.motor_time_constant, dt),
            so3: false,
        }
    }

    /// The same loop with the attitude error on SO(3) (`inner_loop = geometric`).
    pub fn with_so3_error(mut self) -> Self {
        self.so3 = true;
        self
    }

    /// Zeroes the integrators and filters; the rotor model starts at the first command.
    pub fn reset(&mut self) {
        self.integ = [0.0; 3];
        self.lead_x = [0.0; 3];
        self.lead_y = [0.0; 3];
        self.u1_realised = f64::NAN;
    }

    /// The collective thrust (N) the rotors deliver on average over the coming sample when
    /// `u1_cmd` (the mixer's collective, inside the rotor envelope) is held over it, by the
    /// first-order rotor model `ḟ = (f_cmd − f)/τ` with τ = `motor_time_constant`; advances
    /// the model to the end of the sample. The lag is linear and the mixer keeps every rotor
    /// inside its limits, so the four rotors' lags add up to this one lag of their sum.
    ///
    /// Why: the position laws' observers (and MFTSMC's time-delay estimate) integrate the
    /// force they are told was applied. Telling them the *command* while the rotors are still
    /// 20 ms behind puts the lag's dynamics into their disturbance estimate, which they then
    /// feed back — the loop the rotor lag destabilises. τ = 0 gives the command itself.
    pub fn realised_collective(&mut self, u1_cmd: f64) -> f64 {
        if !u1_cmd.is_finite() {
            return u1_cmd;
        }
        lag_step(&mut self.u1_realised, u1_cmd, self.lag)
    }

    /// The collective thrust the rotor model says the rotors give now, at the end of the last
    /// [`Self::realised_collective`] sample, N (NaN before the first).
    pub fn collective_now(&self) -> f64 {
        self.u1_realised
    }

    /// The rate integrators' outputs, rad/s².
    pub fn integrators(&self) -> [f64; 3] {
        self.integ
    }

    /// One sample: the command (angles, rates, accelerations), the measured angles and rates and
    /// the collective thrust demand `u1` (N) → the desaturated rotor commands. Updates the
    /// integrators with the saturation the mixer reports.
    pub fn control(
        &mut self,
        cmd: &AttitudeCommand,
        angle: [f64; 3],
        rate: [f64; 3],
        u1: f64,
    ) -> CascadeOutput {
        let (p, a) = (&self.p, &self.att);
        let kr = p.rate_crossover;
        let mut alpha = [0.0; 3];
        let mut e_rate = [0.0; 3];
        let (rate_sp, ff, rate_limited) = angle_loop(cmd, angle, p, self.so3);
        for i in 0..3 {
            e_rate[i] = rate_sp[i] - rate[i];
            let x = kr * e_rate[i] + self.integ[i];
            let [c0, c1, d1] = self.lead;
            let y = c0 * x + c1 * self.lead_x[i] - d1 * self.lead_y[i];
            self.lead_x[i] = x;
            self.lead_y[i] = y;
            alpha[i] = ff[i] + y;
        }
        let [pd, td, sd] = rate;
        // Torque per unit angular acceleration, and the inversion of eq. (1).
        let gain = [a.ix / a.arm_length, a.iy / a.arm_length, a.iz];
        let demand = [
            u1,
            gain[0] * (alpha[0] - td * sd * (a.iy - a.iz) / a.ix),
            gain[1] * (alpha[1] - pd * sd * (a.iz - a.ix) / a.iy),
            gain[2] * (alpha[2] - pd * td * (a.ix - a.iy) / a.iz),
        ];
        let mix = desaturate(demand, &self.rotor);
        // Conditional integration: not in the direction the mixer cut.
        let tol = 1e-12;
        for i in 0..3 {
            let cut = demand[i + 1] - mix.u[i + 1];
            let inc = kr * p.rate_integral_omega * e_rate[i] * self.dt;
            let into_saturation = (cut > tol && inc > 0.0) || (cut < -tol && inc < 0.0);
            if !into_saturation && inc.is_finite() {
                self.integ[i] =
                    (self.integ[i] + inc).clamp(-p.rate_integral_max, p.rate_integral_max);
            }
        }
        CascadeOutput {
            mix,
            rate_sp,
            rate_limited,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::adfoc::AdfocParams;
    use crate::control::eso::Eso;
    use crate::control::eso_rbf::EsoRbfParams;
    use crate::control::fractional::GlWeights;
    use crate::control::geometric::GeometricParams;
    use crate::control::indi::IndiParams;
    use crate::control::l1::L1Params;
    use crate::control::ladrc::LadrcParams;
    use crate::control::law::AxisContext;
    use crate::control::mftsmc::{Mftsmc, MftsmcParams};
    use crate::control::params::{axis_contexts, ControllerParams};
    use crate::control::pid::PidParams;
    use crate::control::smc::SmcParams;
    use crate::control::time_scale::scaled_context;
    use nalgebra::{Complex, Matrix3, Vector3};

    type C = Complex<f64>;

    /// Frequency responses of the sampled loop at ω (rad/s): the controller at z = e^{jωT},
    /// the plant with a zero-order hold, `extra` further samples of delay and the rotor lag.
    struct Loop {
        tau: f64,
        dt: f64,
        extra: i32,
        p: CascadeParams,
    }

    impl Loop {
        fn z(&self, w: f64) -> C {
            C::new(0.0, w * self.dt).exp()
        }
        /// From the angular-acceleration command to the angular acceleration achieved.
        fn actuator(&self, w: f64) -> C {
            let s = C::new(0.0, w);
            let zoh = (C::new(1.0, 0.0) - (-s * self.dt).exp()) / (s * self.dt);
            zoh * self.z(w).powi(-self.extra) / (s * self.tau + 1.0)
        }
        fn rate_controller(&self, w: f64) -> C {
            let z = self.z(w);
            let [c0, c1, d1] = lead_coefficients(self.p.motor_time_constant, self.dt);
            let lead = (z * c0 + c1) / (z + d1);
            let pi = C::new(1.0, 0.0) + z * (self.p.rate_integral_omega * self.dt) / (z - 1.0);
            lead * pi * self.p.rate_crossover
        }
        fn s(w: f64) -> C {
            C::new(0.0, w)
        }
        /// The rate loop alone (angle loop open), broken at the plant input.
        fn rate(&self, w: f64) -> C {
            self.rate_controller(w) * self.actuator(w) / Self::s(w)
        }
        /// The attitude loop with both loops closed, broken at the plant input.
        fn attitude(&self, w: f64) -> C {
            let s = Self::s(w);
            self.rate_controller(w) * self.actuator(w) * (C::new(self.p.angle_gain, 0.0) / s + 1.0)
                / s
        }
        /// The angle loop, broken at the rate set-point.
        fn angle(&self, w: f64) -> C {
            let r = self.rate(w);
            r / (r + 1.0) * self.p.angle_gain / Self::s(w)
        }
        /// Angle response to the command-filtered reference with the feed-forward rate and
        /// acceleration (what the position loop sees behind the allocation).
        fn tracking(&self, w: f64) -> C {
            let s = Self::s(w);
            let cr = self.rate_controller(w);
            let g = self.actuator(w);
            let ka = self.p.angle_gain;
            let num = s * s + cr * (s + ka);
            g / (s * s) * num / (C::new(1.0, 0.0) + cr * g * (s + ka) / (s * s))
        }
    }

    /// (crossover rad/s, phase margin deg, gain margin dB) of an open-loop response. The phase
    /// is unwrapped from its value at 0.01 rad/s taken in (−360°, 0] (every loop here starts
    /// with one to three integrators: −90° … −288°); the crossover is the last downward
    /// crossing of |L| = 1, the gain margin is read where the phase first *falls* through
    /// −180° (mod 360°) — a loop that starts below −180° (PID, the attitude loop) rises
    /// through −180° at low frequency first, which is a gain-reduction margin, not this one.
    fn margins(l: impl Fn(f64) -> C) -> (f64, f64, f64) {
        margins_on(l, 200_000)
    }

    /// [`margins`] on `n` frequencies (log-spaced, 0.01 … 2512 rad/s).
    fn margins_on(l: impl Fn(f64) -> C, n: usize) -> (f64, f64, f64) {
        let w = |k: usize| libm::pow(10.0, -2.0 + 5.4 * k as f64 / n as f64);
        let two_pi = 2.0 * std::f64::consts::PI;
        let mut phase_prev = l(w(0)).arg();
        let mut unwrapped = if phase_prev > 0.0 {
            phase_prev - two_pi
        } else {
            phase_prev
        };
        let (mut wc, mut pm, mut gm) = (f64::NAN, f64::NAN, f64::INFINITY);
        let mut mag_prev = l(w(0)).norm();
        let mut gm_found = false;
        // Which 360° band the phase + 180° is in: it drops by one where the phase falls
        // through −180° − k·360°.
        let band = |ph: f64| libm::floor((ph + std::f64::consts::PI) / two_pi);
        for k in 1..=n {
            let v = l(w(k));
            let mut d = v.arg() - phase_prev;
            while d > std::f64::consts::PI {
                d -= two_pi;
            }
            while d < -std::f64::consts::PI {
                d += two_pi;
            }
            let before = unwrapped;
            unwrapped += d;
            phase_prev = v.arg();
            if mag_prev >= 1.0 && v.norm() < 1.0 {
                wc = w(k);
                pm = 180.0 + unwrapped.to_degrees();
            }
            if !gm_found && band(unwrapped) < band(before) {
                gm = -20.0 * libm::log10(v.norm());
                gm_found = true;
            }
            mag_prev = v.norm();
        }
        (wc, pm, gm)
    }

    #[test]
    fn margins_of_the_cascaded_attitude_loop() {
        let p = CascadeParams::preset().derived(1e-3);
        for (name, tau, extra) in [
            ("20 ms rotor lag, ZOH + one sample delay", 0.02, 1),
            ("20 ms rotor lag, ZOH only", 0.02, 0),
        ] {
            let lp = Loop {
                tau,
                dt: 1e-3,
                extra,
                p,
            };
            let r = margins(|w| lp.rate(w));
            let a = margins(|w| lp.attitude(w));
            let g = margins(|w| lp.angle(w));
            println!("cascaded attitude loop, {name}:");
            println!(
                "  rate loop:     crossover {:.1} rad/s, PM {:.1} deg, GM {:.1} dB",
                r.0, r.1, r.2
            );
            println!(
                "  attitude loop: crossover {:.1} rad/s, PM {:.1} deg (broken at the plant input)",
                a.0, a.1
            );
            println!(
                "  angle loop:    crossover {:.1} rad/s, PM {:.1} deg, GM {:.1} dB",
                g.0, g.1, g.2
            );
            assert!(
                r.1 >= 45.0 && a.1 >= 45.0 && g.1 >= 45.0,
                "{r:?} {a:?} {g:?}"
            );
            assert!(r.2 >= 10.0, "{r:?}");
            assert!((25.0..=35.0).contains(&r.0), "{r:?}");
            assert!(
                g.0 < r.0 / 3.0,
                "the angle loop must be well inside the rate loop"
            );
            // For comparison, today's PD (kp = 400, kd = 40) at the plant input, same plant.
            let old = margins(|w| {
                let s = C::new(0.0, w);
                (s * 40.0 + 400.0) * lp.actuator(w) / (s * s)
            });
            println!(
                "  paper_pd attitude loop: crossover {:.1} rad/s, PM {:.1} deg, GM {:.1} dB",
                old.0, old.1, old.2
            );
        }
    }

    // ---- The position loop behind the attitude loops ------------------------------------
    //
    // One horizontal axis, small angles, in acceleration units: a force u counts as b0·u with
    // b0 = 1/m, the nominal gain every law is built with, so the vehicle is 1/s². ẍ = g θ and
    // θ_d = u_x/(m g): between the law's force demand and the force the vehicle gets lie the
    // command filter and the attitude tracking response, P(s) = filter × tracking. The loop is
    // broken at the force demand: a demand u_in = 1 reaches the vehicle as P·u_in, which is
    // also the force `AxisLaw::applied` reports to the law (controller.rs, step 4: the thrust
    // along the *measured* attitude), and the measured position is y = P/s². Each law function
    // below returns the loop gain L = −u_out for that input; what a law remembers of its own
    // output (PID's back-calculation) stays on the law's side of the break. Continuous time:
    // the laws' 1 kHz sampling is left out (a sample of delay costs 0.5° at 8 rad/s); the
    // attitude responses keep theirs.
    //
    // Every observer (the ESO of eso_rbf and ladrc, the velocity observer of smc, mftsmc,
    // adfoc and pid, MFTSMC's time-delay estimate) is fed that applied force, so in the
    // undisturbed linear loop its estimates are exact and its bandwidth drops out of L
    // (asserted below): the numbers are those of each law's feedback structure behind the
    // attitude loop. (Broken instead behind the applied-force report, at a gain error the
    // report cannot see such as the mass, the observers would stay in the loop.)

    /// The position loop at ω: s = jω, the applied force P (per unit demand) and the measured
    /// position y = P/s².
    struct AxisLoop {
        s: C,
        applied: C,
        y: C,
    }

    impl AxisLoop {
        fn new(w: f64, p: C) -> Self {
            let s = C::new(0.0, w);
            AxisLoop {
                s,
                applied: p,
                y: p / (s * s),
            }
        }
    }

    /// The attitude command filter at ω: ω_n²/(s² + 2ζω_n s + ω_n²), s = jω.
    fn command_filter(cp: &ControllerParams, w: f64) -> C {
        let s = C::new(0.0, w);
        let wn = cp.cmd_filter_omega;
        re(wn * wn) / (s * s + s * (2.0 * cp.cmd_filter_zeta * wn) + wn * wn)
    }

    fn re(x: f64) -> C {
        C::new(x, 0.0)
    }

    /// The ESO of eq. (4) (eso.rs, gains `Eso::gains` of eq. 7) fed the measured position and
    /// the applied force: `[Z1, Z2, Z3]`.
    fn eso(a: &AxisLoop, omega_o: f64) -> Vector3<C> {
        let [b1, b2, b3] = Eso::gains(omega_o);
        let (one, zero, s) = (re(1.0), re(0.0), a.s);
        // (s + β1) Z1 − Z2 = β1 y,  β2 Z1 + s Z2 − Z3 = β2 y + b0 u,  β3 Z1 + s Z3 = β3 y.
        let m = Matrix3::new(s + b1, -one, zero, re(b2), s, -one, re(b3), zero, s);
        let rhs = Vector3::new(re(b1), re(b2), re(b3)) * a.y + Vector3::new(zero, a.applied, zero);
        m.try_inverse().unwrap() * rhs
    }

    /// The velocity observer of smc, mftsmc, adfoc and pid (differentiator.rs: dp̂/dt = v̂ +
    /// 2ω(y − p̂), dv̂/dt = b0·u_applied − g + ω²(y − p̂), g = 0 on x): `(p̂, v̂)`.
    fn velocity_observer(a: &AxisLoop, omega: f64) -> (C, C) {
        let (l1, l2, s) = (2.0 * omega, omega * omega, a.s);
        let p = (a.applied + (s * l1 + l2) * a.y) / (s * s + s * l1 + l2);
        (p, (s + l1) * p - a.y * l1)
    }

    /// eso_rbf (eso_rbf.rs, "Per sample"): q = x_d − X1 with the *measured* position (eq. 17),
    /// q̇ = ẋ_d − Z2, u = (−Z3 + ẍ_d + kp q + kd q̇)/Ĝ (eq. 21), with Ĝ frozen at its nominal
    /// value b0: the adaptive law (22) off (γ = 0; Ŵ0 gives Ĝ = b0 at zero error, errata item
    /// 11). The adaptive law's own high-gain loop (ω ≈ |u|·‖h‖·√(γΞ22)) is documented in
    /// adaptive_law.rs and in docs/guide/realistic-flight.md ("The robust weight updates"). The ESO integrates
    /// b0·u_applied (errata item 4), so with Ĝ = b0 the law is linear.
    fn eso_rbf_loop(p: &EsoRbfParams, a: &AxisLoop) -> C {
        let z = eso(a, p.omega_o);
        // The reference is 0: q = −y, q̇ = −Z2; u as the acceleration b0·u.
        let u = -z[2] - a.y * p.kp - z[1] * p.kd;
        -u
    }

    /// ladrc (ladrc.rs, module docs and `update`): u = [kp (x_d − Z1) + kd (ẋ_d − Z2) + ẍ_d −
    /// Z3]/b0 with `(kp, kd) = LadrcParams::gains()` = (ω_c², 2ω_c): the PD on the observer's
    /// position (Gao's form), the fixed gain b0.
    fn ladrc_loop(p: &LadrcParams, a: &AxisLoop) -> C {
        let (kp, kd) = p.gains();
        let z = eso(a, p.omega_o);
        let u = -z[0] * kp - z[1] * kd - z[2];
        -u
    }

    /// smc (smc.rs, "Published form" and `update`): e = x_d − x (measured), ė = ẋ_d − v̂,
    /// σ = ė + λe, u = (ẍ_d + λė + kσ + η sat(σ/Φ) + g)/b0. Inside the boundary layer
    /// (|σ| < Φ) sat(σ/Φ) = σ/Φ: a linear law with the gain k + η/Φ on σ (module docs, step 4).
    fn smc_loop(p: &SmcParams, a: &AxisLoop) -> C {
        let (_, v) = velocity_observer(a, p.smc_observer_omega);
        let (e, de) = (-a.y, -v);
        let sigma = de + e * p.smc_lambda;
        let u = de * p.smc_lambda + sigma * (p.smc_k + p.smc_eta / p.smc_phi);
        -u
    }

    /// The slope of MFTSMC's `equivalent_term` at ε̇ = 0 (mftsmc.rs): `β (q/p)|ε̇|^{2−r}` has an
    /// infinite slope there and the law continues it linearly below `v0 = linear_threshold()`,
    /// slope `(β/r)·v0^{1−r}` = 1/(2h) whatever β, p, q (v0^{r−1} = 2βh/r).
    fn mftsmc_slope(p: &MftsmcParams, ctx: &AxisContext) -> f64 {
        let v0 = Mftsmc::new(p, ctx).unwrap().linear_threshold();
        let r = p.mftsmc_p / p.mftsmc_q;
        p.mftsmc_beta / r * libm::pow(v0, 1.0 - r)
    }

    /// mftsmc (mftsmc.rs, "Published form", `equivalent_term`, `update`), linearised about
    /// ε̇ = 0, inside the boundary layer:
    /// - s = ε + (1/β)|ε̇|^r sgn ε̇ has slope 0 in ε̇ there (r = p/q > 1), so s = ε = x − x_d,
    ///   and k sat(s/Φ) = (k/Φ) s;
    /// - the equivalent term is `slope·ε̇` ([`mftsmc_slope`]: 1/(2h) = 500 1/s at 1 kHz). That
    ///   is what the sampled law does for |ε̇| < v0 only (7.6e-5 m/s at the defaults); above
    ///   v0 the term's gain falls like |ε̇|^{−2/3}, so this is the small-signal loop;
    /// - the time-delay estimate F̂ = LP(ÿ − α u_applied), LP = (ω_f/(s + ω_f))^order (the
    ///   continuous form of the exact first-order stages), ÿ = s² y (the second difference of
    ///   the positions; its half-sample offset against u_applied is left out with the
    ///   sampling);
    /// - u = (ẍ_d − F̂ − slope·ε̇ − (k/Φ) s)/α, α = `mftsmc_alpha_ratio`·b0.
    fn mftsmc_loop(p: &MftsmcParams, slope: f64, a: &AxisLoop) -> C {
        let (_, v) = velocity_observer(a, p.mftsmc_observer_omega);
        let lp = (re(p.mftsmc_filter_omega) / (a.s + p.mftsmc_filter_omega))
            .powi(p.mftsmc_filter_order as i32);
        let f_hat = lp * (a.s * a.s * a.y - a.applied * p.mftsmc_alpha_ratio);
        let (eps, deps) = (a.y, v);
        let acc = -f_hat - deps * slope - eps * (p.mftsmc_k / p.mftsmc_phi);
        let u = acc / p.mftsmc_alpha_ratio;
        -u
    }

    /// MFTSMC beyond v0: the describing function of the equivalent term `c|ε̇|^{2−r} sgn ε̇`
    /// (c = β/r) for a sinusoidal ε̇ of amplitude A is the velocity gain
    /// `N(A) = c·A^{1−r}·(4/π)∫₀^{π/2} sin^{3−r}θ dθ` (1.16·c·A^{−2/3} for r = 5/3). Returns the
    /// amplitude A (m/s) at which N(A) = `k_v` (1/s).
    fn mftsmc_amplitude_for_gain(p: &MftsmcParams, k_v: f64) -> f64 {
        use std::f64::consts::{FRAC_PI_2, PI};
        let r = p.mftsmc_p / p.mftsmc_q;
        let n = 10_000;
        let h = FRAC_PI_2 / n as f64;
        let integral: f64 = (0..n)
            .map(|i| libm::pow(libm::sin((i as f64 + 0.5) * h), 3.0 - r) * h)
            .sum();
        let unit_gain = p.mftsmc_beta / r * 4.0 / PI * integral;
        libm::pow(k_v / unit_gain, 1.0 / (1.0 - r))
    }

    /// The largest gain k ≤ `k_max` whose loop `pm_of(k)` has at least `pm_min` degrees: a
    /// scan down from `k_max` over three decades, then bisection (the upper end of the band of
    /// gains with that margin).
    fn largest_gain_with_margin(pm_min: f64, k_max: f64, pm_of: impl Fn(f64) -> f64) -> f64 {
        let (mut lo, mut hi) = (f64::NAN, k_max);
        for i in 0..=24 {
            let k = k_max * libm::pow(10.0, -3.0 * i as f64 / 24.0);
            if pm_of(k) >= pm_min {
                lo = k;
                break;
            }
            hi = k;
        }
        assert!(
            lo.is_finite(),
            "no gain above {} has {pm_min}°",
            k_max / 1e3
        );
        for _ in 0..20 {
            let mid = (lo * hi).sqrt();
            if pm_of(mid) >= pm_min {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        lo
    }

    /// adfoc (adfoc.rs, "Published form" and `update`): e1 = x − x_d, α1 = ẋ_d − c1 e1,
    /// e2 = v̂ − α1, α̇1 = ẍ_d − c1 (v̂ − ẋ_d), s = e2 + λ D^{a−1} e2,
    /// u = (α̇1 − e1 − c2 e2 − λ D^a e2 − ρ̂ tanh(s/ε) + g)/b0. Linearised: the Grünwald–Letnikov
    /// operators as (jω)^{a−1} and (jω)^a (their 5 s memory and first-order discretisation
    /// matter below 0.2 rad/s and near 1/h; checked at 5 rad/s below); ρ̂ frozen at its
    /// initial value `adfoc_rho0` (the adaptation off), so ρ̂ tanh(s/ε) = (ρ̂(0)/ε) s inside
    /// the layer (to first order δρ̂ multiplies tanh(0) = 0 anyway). With the default
    /// ρ̂(0) = 0 the switching term is absent from the small-signal loop; in flight ρ̂ settles
    /// near mean|s|/σ and adds ρ̂/ε to the gain on s, which this loop leaves out.
    fn adfoc_loop(p: &AdfocParams, a: &AxisLoop) -> C {
        let (_, v) = velocity_observer(a, p.adfoc_observer_omega);
        let order = p.adfoc_order;
        let e1 = a.y;
        let e2 = v + e1 * p.adfoc_c1;
        let alpha1_dot = -v * p.adfoc_c1;
        let s = e2 + a.s.powf(order - 1.0) * e2 * p.adfoc_lambda;
        let acc = alpha1_dot
            - e1
            - e2 * p.adfoc_c2
            - a.s.powf(order) * e2 * p.adfoc_lambda
            - s * (p.adfoc_rho0 / p.adfoc_epsilon);
        -acc
    }

    /// pid (pid.rs, "Published form", `update` and `applied`): e = x_d − x, ė = ẋ_d − v̂,
    /// u = (ẍ_d + Kp e + Kd ė + I + g)/b0, dI/dt = Ki e + b0 (u_applied − u)/T_t, Ki = Kp/T_i
    /// (the clamp on |I| inactive). The back-calculation sees the attitude response:
    /// u_applied = P·u_in while u = u_out, so
    /// u_out (1 + 1/(T_t s)) = Kp e + Kd ė + (Ki e + u_applied/T_t)/s.
    fn pid_loop(p: &PidParams, a: &AxisLoop) -> C {
        let (_, v) = velocity_observer(a, p.pid_observer_omega);
        let ki = p.pid_kp / p.pid_integral_time;
        let tt = p.tracking_time();
        let (e, de) = (-a.y, -v);
        let u = (e * p.pid_kp + de * p.pid_kd + (e * ki + a.applied / tt) / a.s)
            / (re(1.0) + re(1.0) / (a.s * tt));
        -u
    }

    /// geometric (geometric.rs, `thrust_vector`), l1 and indi at the nominal model: u = (ẍ_d +
    /// k_x e + k_v ė + g)/b0, e = x_d − x, ė = ẋ_d − v̂. The augmentations drop out of the
    /// linear nominal loop: l1's σ̂ estimates what the predictor's model misses (nothing here,
    /// the applied force being exact), and indi's increment `H u_meas + (ν − H a_meas)/b0` is
    /// ν/b0 when the measured acceleration is the applied force's (`a_meas = b0 P u`); its
    /// observer integrates that acceleration, which is the applied force again. So their
    /// margins are those of the PD at their gains; what they add shows only under a
    /// disturbance or a model error.
    fn pd_loop(kx: f64, kv: f64, omega: f64, a: &AxisLoop) -> C {
        let (_, v) = velocity_observer(a, omega);
        let (e, de) = (-a.y, -v);
        -(e * kx + de * kv)
    }

    /// The (law, attitude loop, gain set) whose position loop has 30° of phase margin or less
    /// behind the paper's vehicle's loops (MFTSMC apart, whose small-signal loop has none).
    const SHORT_OF_30_DEGREES: &[&str] = &[];

    /// One gain set of one law: its name and the loop gain as a function of the loop.
    type GainSet = (&'static str, Box<dyn Fn(&AxisLoop) -> C>);

    /// Every position law of the registry (algorithms.rs), each with its gain sets:
    /// "defaults" (the params struct's `Default`: the published gains), "realistic" (the
    /// documented parameter set scripts/quadsim/parameter_sets/realistic.json, its
    /// `algorithm_params`; its inner_loop = cascaded and max_tilt are not in a linear model)
    /// and "tuned" (the gains of scripts/quadsim/tuned/ALGORITHM.json, tuned on top of
    /// realistic; the numbers typed in from those files).
    fn position_laws(ctx: AxisContext) -> Vec<(&'static str, Vec<GainSet>)> {
        let eso_rbf = |p: EsoRbfParams| Box::new(move |a: &AxisLoop| eso_rbf_loop(&p, a)) as _;
        let ladrc = |p: LadrcParams| Box::new(move |a: &AxisLoop| ladrc_loop(&p, a)) as _;
        let smc = |p: SmcParams| Box::new(move |a: &AxisLoop| smc_loop(&p, a)) as _;
        let mftsmc = |p: MftsmcParams| {
            let slope = mftsmc_slope(&p, &ctx);
            Box::new(move |a: &AxisLoop| mftsmc_loop(&p, slope, a)) as _
        };
        let adfoc = |p: AdfocParams| Box::new(move |a: &AxisLoop| adfoc_loop(&p, a)) as _;
        let pid = |p: PidParams| Box::new(move |a: &AxisLoop| pid_loop(&p, a)) as _;
        let pd = |kx: f64, kv: f64, omega: f64| {
            Box::new(move |a: &AxisLoop| pd_loop(kx, kv, omega, a)) as _
        };
        let geometric =
            |p: GeometricParams| pd(p.geometric_kx, p.geometric_kv, p.geometric_observer_omega);
        let l1 = |p: L1Params| pd(p.l1_kx, p.l1_kv, p.l1_observer_omega);
        let indi = |p: IndiParams| pd(p.indi_kp, p.indi_kd, p.indi_observer_omega);
        // "defaults": the FMU's start values (the committed tuning); "paper": the preset (the
        // paper's configuration); "realistic": the preset with realistic.json's filters.
        vec![
            (
                "eso_rbf",
                vec![
                    ("defaults", eso_rbf(EsoRbfParams::default())),
                    ("paper", eso_rbf(EsoRbfParams::preset())),
                ],
            ),
            (
                "ladrc",
                vec![
                    ("defaults", ladrc(LadrcParams::default())),
                    ("paper", ladrc(LadrcParams::preset())),
                ],
            ),
            (
                "smc",
                vec![
                    ("defaults", smc(SmcParams::default())),
                    ("paper", smc(SmcParams::preset())),
                ],
            ),
            (
                "mftsmc",
                vec![
                    ("defaults", mftsmc(MftsmcParams::default())),
                    ("paper", mftsmc(MftsmcParams::preset())),
                    (
                        "realistic",
                        mftsmc(MftsmcParams {
                            mftsmc_filter_omega: 10.0,
                            mftsmc_filter_order: 2,
                            ..MftsmcParams::preset()
                        }),
                    ),
                ],
            ),
            (
                "adfoc",
                vec![
                    ("defaults", adfoc(AdfocParams::default())),
                    ("paper", adfoc(AdfocParams::preset())),
                    // realistic.json: adfoc_sigma = 1 (it acts on ρ̂, frozen here).
                    (
                        "realistic",
                        adfoc(AdfocParams {
                            adfoc_sigma: 1.0,
                            ..AdfocParams::preset()
                        }),
                    ),
                ],
            ),
            (
                "pid",
                vec![
                    ("defaults", pid(PidParams::default())),
                    ("paper", pid(PidParams::preset())),
                ],
            ),
            (
                "geometric",
                vec![
                    ("defaults", geometric(GeometricParams::default())),
                    ("paper", geometric(GeometricParams::preset())),
                ],
            ),
            (
                "l1",
                vec![
                    ("defaults", l1(L1Params::default())),
                    ("paper", l1(L1Params::preset())),
                ],
            ),
            (
                "indi",
                vec![
                    ("defaults", indi(IndiParams::default())),
                    ("paper", indi(IndiParams::preset())),
                ],
            ),
        ]
    }

    /// Each law's linear loop against its textbook form (P = 1), and the claim that the
    /// observers' bandwidths drop out at this break point.
    #[test]
    fn linearised_position_laws_reduce_to_their_textbook_forms() {
        let ctx = axis_contexts(&ControllerParams::preset())[0];
        let w = 3.0;
        let s = C::new(0.0, w);
        let unit = AxisLoop::new(w, re(1.0));
        let close = |a: C, b: C| (a - b).norm() <= 1e-9 * b.norm().max(1.0);
        // eso_rbf: (kd s + kp)/s² (with P = 1 the ESO's estimates are exact).
        let p = EsoRbfParams::preset();
        assert!(close(eso_rbf_loop(&p, &unit), (s * p.kd + p.kp) / (s * s)));
        // ladrc: (2ω_c s + ω_c²)/s², the double pole at −ω_c.
        let p = LadrcParams::preset();
        let wc = p.omega_c;
        assert!(close(
            ladrc_loop(&p, &unit),
            (s * (2.0 * wc) + wc * wc) / (s * s)
        ));
        // smc: (λ s + (k + η/Φ)(s + λ))/s².
        let p = SmcParams::preset();
        let kk = p.smc_k + p.smc_eta / p.smc_phi;
        assert!(close(
            smc_loop(&p, &unit),
            (s * p.smc_lambda + (s + p.smc_lambda) * kk) / (s * s)
        ));
        // mftsmc: (s/(2h) + k/Φ)/s²; the slope is 1/(2h) whatever β.
        let p = MftsmcParams::preset();
        let slope = mftsmc_slope(&p, &ctx);
        assert!((slope * 2.0 * ctx.dt - 1.0).abs() < 1e-9, "{slope}");
        let beta = MftsmcParams {
            mftsmc_beta: 7.0,
            ..p
        };
        assert!((mftsmc_slope(&beta, &ctx) * 2.0 * ctx.dt - 1.0).abs() < 1e-9);
        assert!(close(
            mftsmc_loop(&p, slope, &unit),
            (s * slope + p.mftsmc_k / p.mftsmc_phi) / (s * s)
        ));
        // adfoc without the fractional term: 1 + L = (s² + (c1 + c2)s + c1c2 + 1)/s², the
        // module docs' error polynomial; with it, + λ s^a (s + c1)/s².
        let p = AdfocParams::preset();
        let (c1, c2) = (p.adfoc_c1, p.adfoc_c2);
        let plain = AdfocParams {
            adfoc_lambda: 0.0,
            ..p
        };
        assert!(close(
            re(1.0) + adfoc_loop(&plain, &unit),
            (s * s + s * (c1 + c2) + (c1 * c2 + 1.0)) / (s * s)
        ));
        assert!(close(
            adfoc_loop(&p, &unit),
            (s * c1 + 1.0 + (s.powf(p.adfoc_order) * p.adfoc_lambda + c2) * (s + c1)) / (s * s)
        ));
        // The GL operators of adfoc.rs (5 s memory at 1 kHz) against (jω)^a at 5 rad/s.
        for order in [p.adfoc_order - 1.0, p.adfoc_order] {
            let gl = GlWeights::new(order, ctx.dt, p.adfoc_memory_length);
            let w = 5.0;
            let sum: C = gl
                .weights()
                .iter()
                .enumerate()
                .map(|(j, wj)| C::new(0.0, -w * ctx.dt * j as f64).exp() * *wj)
                .sum();
            let exact = C::new(0.0, w).powf(order);
            let rel = ((sum * gl.scale()) - exact).norm() / exact.norm();
            println!("GL order {order:.1} at {w} rad/s: relative difference to (jω)^a {rel:.4}");
            assert!(rel < 0.05, "order {order}: {rel}");
        }
        // pid: the closed-loop polynomial is s³ + Kd s² + Kp s + Ki (the module docs'),
        // (1 + L)(1 + 1/(T_t s)) = (s³ + Kd s² + Kp s + Ki)/s³, and without the
        // back-calculation (T_t → ∞) L is the textbook (Kd s² + Kp s + Ki)/s³.
        let p = PidParams::preset();
        let ki = p.pid_kp / p.pid_integral_time;
        let textbook = (s * s * p.pid_kd + s * p.pid_kp + ki) / (s * s * s);
        assert!(close(
            (re(1.0) + pid_loop(&p, &unit)) * (re(1.0) + re(1.0) / (s * p.pid_tracking_time)),
            re(1.0) + textbook
        ));
        let no_bc = PidParams {
            pid_tracking_time: 1e15,
            ..p
        };
        assert!((pid_loop(&no_bc, &unit) - textbook).norm() < 1e-9);
        // The observers are fed the applied force: their bandwidths drop out of L, also behind
        // a lagging P.
        let lagging = AxisLoop::new(w, re(1.0) / (s * 0.05 + 1.0).powi(3));
        let faster = |x: f64| x * 10.0;
        let pairs: [(C, C); 6] = [
            {
                let p = EsoRbfParams::preset();
                let q = EsoRbfParams {
                    omega_o: faster(p.omega_o),
                    ..p
                };
                (eso_rbf_loop(&p, &lagging), eso_rbf_loop(&q, &lagging))
            },
            {
                let p = LadrcParams::preset();
                let q = LadrcParams {
                    omega_o: faster(p.omega_o),
                    ..p
                };
                (ladrc_loop(&p, &lagging), ladrc_loop(&q, &lagging))
            },
            {
                let p = SmcParams::preset();
                let q = SmcParams {
                    smc_observer_omega: faster(p.smc_observer_omega),
                    ..p
                };
                (smc_loop(&p, &lagging), smc_loop(&q, &lagging))
            },
            {
                let p = MftsmcParams::preset();
                let q = MftsmcParams {
                    mftsmc_observer_omega: faster(p.mftsmc_observer_omega),
                    mftsmc_filter_omega: faster(p.mftsmc_filter_omega),
                    mftsmc_filter_order: 2,
                    ..p
                };
                (
                    mftsmc_loop(&p, slope, &lagging),
                    mftsmc_loop(&q, slope, &lagging),
                )
            },
            {
                let p = AdfocParams::preset();
                let q = AdfocParams {
                    adfoc_observer_omega: faster(p.adfoc_observer_omega),
                    ..p
                };
                (adfoc_loop(&p, &lagging), adfoc_loop(&q, &lagging))
            },
            {
                let p = PidParams::preset();
                let q = PidParams {
                    pid_observer_omega: faster(p.pid_observer_omega),
                    ..p
                };
                (pid_loop(&p, &lagging), pid_loop(&q, &lagging))
            },
        ];
        for (i, (a, b)) in pairs.iter().enumerate() {
            assert!(close(*a, *b), "law {i}: {a} vs {b}");
        }
    }

    /// The linearised crossover, phase and gain margin of the position loop of every law of
    /// the registry at its defaults (the functions above) behind each attitude loop: the
    /// cascaded loop with the 20 ms rotor lag, the paper_pd loop with the lag, and the
    /// paper_pd loop with ideal rotors (ZOH and one sample of delay kept); with the realistic
    /// parameter set and the tuned gains as well. One line per (law, attitude loop, gain set).
    #[test]
    fn position_loop_margin_behind_the_attitude_loops() {
        let cp = ControllerParams::preset();
        let ctx = axis_contexts(&cp)[0];
        let filter = |w: f64| command_filter(&cp, w);
        let lp = Loop {
            tau: 0.02,
            dt: 1e-3,
            extra: 1,
            p: CascadeParams::preset().derived(1e-3),
        };
        // The paper_pd loop (attitude.rs: kp = ω², kd = 2ζω, feed-forward rate and
        // acceleration), sampled alike.
        let att = AttitudeParams::default();
        let pd_old = |w: f64, lagged: bool| {
            let s = C::new(0.0, w);
            let g = if lagged {
                lp.actuator(w)
            } else {
                lp.actuator(w) * (s * lp.tau + 1.0)
            };
            let pd = s * att.kd() + att.kp();
            g * (s * s + pd) / (s * s + g * pd)
        };
        let attitude_loops: [(&str, &dyn Fn(f64) -> C); 3] = [
            ("cascaded, 20 ms lag", &|w: f64| lp.tracking(w)),
            ("paper_pd, 20 ms lag", &|w: f64| pd_old(w, true)),
            ("paper_pd, ideal rotors", &|w: f64| pd_old(w, false)),
        ];
        let mut short = Vec::new();
        for (law, sets) in position_laws(ctx) {
            for (att_name, att) in attitude_loops {
                for (set, l) in &sets {
                    let m = margins(|w| l(&AxisLoop::new(w, filter(w) * att(w))));
                    println!(
                        "position loop {law:<7} behind {att_name:<22}  {set:<9}  crossover {:6.2} rad/s  PM {:6.1} deg  GM {:5.1} dB",
                        m.0, m.1, m.2
                    );
                    assert!(m.0.is_finite() && m.1.is_finite(), "{law} {att_name} {set}");
                    if law == "mftsmc" {
                        // Published gains cannot have 30°: see docs/guide/inner-loop.md ("Margins"). The
                        // small-signal velocity gain is 1/(2h) = 500 1/s whatever the gains
                        // (mftsmc_slope), so no documented set has it either: measured
                        // −112° / −122° / −48° behind the three loops, every gain set.
                        assert!(m.1 < 0.0, "{law} {att_name} {set}: {m:?}");
                    } else if m.1 <= 30.0 {
                        short.push(format!("{law} {att_name} {set}"));
                    }
                }
            }
        }
        // (geometric's committed tuning, k_x/m 36.2 1/s², k_v/m 5.68 1/s, would have 29.7°
        // behind the cascaded loop: why its start values are its published gains, geometric.rs.)
        assert_eq!(short, SHORT_OF_30_DEGREES);
        // MFTSMC above v0: what velocity gain its loop takes, and at which amplitude of ε̇ the
        // equivalent term has that gain (describing function; the sliding surface's own
        // |ε̇|^r term and the layer are left linear as above).
        let p = MftsmcParams::preset();
        let k_max = mftsmc_slope(&p, &ctx);
        let v0 = Mftsmc::new(&p, &ctx).unwrap().linear_threshold();
        let a_max = mftsmc_amplitude_for_gain(&p, k_max);
        assert!(a_max > v0 && a_max < 2.0 * v0, "{a_max} vs v0 = {v0}");
        for (att_name, att) in attitude_loops {
            let pm_of = |k_v: f64| {
                margins_on(
                    |w| mftsmc_loop(&p, k_v, &AxisLoop::new(w, filter(w) * att(w))),
                    20_000,
                )
            };
            let k30 = largest_gain_with_margin(30.0, k_max, |k| pm_of(k).1);
            let k0 = largest_gain_with_margin(0.0, k_max, |k| pm_of(k).1);
            println!(
                "mftsmc  behind {att_name:<22}  defaults   describing function: PM 30° up to a velocity gain of {k30:.1} 1/s, i.e. for |ε̇| amplitudes above {:.1} mm/s; PM 0° (a limit cycle) at {k0:.1} 1/s, {:.1} mm/s, {:.1} rad/s",
                1e3 * mftsmc_amplitude_for_gain(&p, k30),
                1e3 * mftsmc_amplitude_for_gain(&p, k0),
                pm_of(k0).0
            );
            assert!(k30 < k0 && k0 < k_max, "{k30} {k0} {k_max}");
        }
    }

    /// A number field of a flat JSON object (the vehicle files), by key.
    fn json_number(text: &str, key: &str) -> f64 {
        let at = text
            .find(&format!("\"{key}\""))
            .unwrap_or_else(|| panic!("no {key}"));
        let rest = &text[at + key.len() + 2..];
        let rest = rest[rest.find(':').expect("a colon") + 1..].trim_start();
        let end = rest
            .find(|c: char| !(c.is_ascii_digit() || "+-.eE".contains(c)))
            .unwrap_or(rest.len());
        rest[..end].parse().unwrap_or_else(|e| panic!("{key}: {e}"))
    }

    /// The margins of the derived attitude loop and of every law's position loop at its
    /// defaults behind it, for each shipped vehicle (`vehicles/*.json`, the controller given the
    /// mean of the rise and fall time constants as the vehicle loader does) and for one vehicle
    /// of this test's own (a 0.5 kg racer with 30 ms rotors, not shipped), at the default 1 kHz.
    /// The attitude loops need 45°, the position loops 30°, except MFTSMC's small-signal loop
    /// (its documented limit, see `position_loop_margin_behind_the_attitude_loops`).
    #[test]
    fn margins_for_each_vehicle() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("vehicles");
        let mut vehicles: Vec<(String, f64, f64)> = std::fs::read_dir(&dir)
            .expect("vehicles/")
            .filter_map(|e| {
                let path = e.ok()?.path();
                (path.extension()? == "json").then_some(path)
            })
            .map(|path| {
                let text = std::fs::read_to_string(&path).unwrap();
                let tau = 0.5
                    * (json_number(&text, "motor_time_constant_up")
                        + json_number(&text, "motor_time_constant_down"));
                let name = path.file_stem().unwrap().to_string_lossy().into_owned();
                (name, json_number(&text, "mass"), tau)
            })
            .collect();
        vehicles.sort_by(|a, b| a.0.cmp(&b.0));
        assert!(vehicles.len() >= 3, "{vehicles:?}");
        vehicles.push(("test-only 0.5 kg, 30 ms".into(), 0.5, 0.03));
        let (mut bad, mut short) = (Vec::new(), Vec::new());
        for (name, mass, tau) in vehicles {
            let cp = ControllerParams {
                mass,
                cascade: CascadeParams {
                    motor_time_constant: tau,
                    ..CascadeParams::default()
                },
                ..ControllerParams::default()
            };
            let p = cp.cascade.derived(cp.dt);
            let lp = Loop {
                tau,
                dt: cp.dt,
                extra: 1,
                p,
            };
            let (r, a, g) = (
                margins(|w| lp.rate(w)),
                margins(|w| lp.attitude(w)),
                margins(|w| lp.angle(w)),
            );
            println!(
                "vehicle {name:<24} tau {tau:.4} s: rate crossover {:.1} rad/s PM {:.1} deg; attitude PM {:.1} deg; angle crossover {:.2} rad/s PM {:.1} deg",
                r.0, r.1, a.1, g.0, g.1
            );
            if !(r.1 >= 45.0 && a.1 >= 45.0 && g.1 >= 45.0) {
                bad.push(format!("{name}: attitude {r:?} {a:?} {g:?}"));
            }
            let filter = |w: f64| command_filter(&cp, w);
            // The laws at the FMU's default time scale (1) and at the derived one
            // (position_time_scale = 0, time_scale.rs): at ω a law flown at scale s sees its own
            // axis at ω/s — u' = u/s² and u'_applied = u_applied/s² keep their ratio, and x per
            // u' is that ratio over (jω/s)².
            let derived = ControllerParams {
                position_time_scale: 0.0,
                ..cp
            }
            .position_time_scale_in_use();
            for (label, scale, out) in [
                ("defaults", cp.position_time_scale_in_use(), &mut short),
                ("derived ", derived, &mut bad),
            ] {
                let ctx = scaled_context(&axis_contexts(&cp)[0], scale);
                for (law, sets) in position_laws(ctx) {
                    let (_, l) = &sets[0];
                    let m = margins(|w| l(&AxisLoop::new(w / scale, filter(w) * lp.tracking(w))));
                    println!(
                        "    position loop {law:<7} {label} time scale {scale:.3}: crossover {:6.2} rad/s  PM {:6.1} deg  GM {:5.1} dB",
                        m.0, m.1, m.2
                    );
                    if law != "mftsmc" && (m.1.is_nan() || m.1 < 30.0) {
                        out.push(format!("{name} {law}"));
                    }
                }
            }
        }
        // At the derived time scale every vehicle keeps the margins: behind a slow attitude
        // loop (72 ms rotors: angle crossover 2.2 rad/s) it slows every law with it.
        assert!(
            bad.is_empty(),
            "margins below 45° (attitude) or 30° (position): {bad:#?}"
        );
        // At the default scale 1 the tuned smc, adfoc and pid and geometric's published gains
        // (29.98°) keep less than 30° behind 72 ms rotors (the default stays 1: flown, that vehicle fares better unscaled;
        // docs/controller.md, "Position laws behind a slow attitude loop").
        assert_eq!(
            short,
            [
                "crazyflie2 smc",
                "crazyflie2 adfoc",
                "crazyflie2 pid",
                "crazyflie2 geometric"
            ]
        );
    }

    fn run(c: &mut CascadedAttitude, cmd: &AttitudeCommand, s: &mut [f64; 6], n: usize) -> f64 {
        // Rotational eq. (1) with the nominal inertias, rotor-lag-free, explicit Euler at 1 ms.
        let a = AttitudeParams::default();
        let mut max_f: f64 = 0.0;
        for _ in 0..n {
            let o = c.control(cmd, [s[0], s[1], s[2]], [s[3], s[4], s[5]], 11.76);
            max_f = o.mix.f.iter().fold(max_f, |m, f| m.max(*f));
            let u = o.mix.u;
            let acc = [
                s[4] * s[5] * (a.iy - a.iz) / a.ix + a.arm_length / a.ix * u[1],
                s[3] * s[5] * (a.iz - a.ix) / a.iy + a.arm_length / a.iy * u[2],
                s[3] * s[4] * (a.ix - a.iy) / a.iz + u[3] / a.iz,
            ];
            for i in 0..3 {
                s[i] += 1e-3 * s[i + 3];
                s[i + 3] += 1e-3 * acc[i];
            }
        }
        max_f
    }

    #[test]
    fn rate_integrator_recovers_after_a_long_saturation() {
        // A stuck vehicle: the rates stay 0 while the command asks for 0.5 rad of roll for 5 s,
        // with the rotors saturated (huge rate error). The integrator must not wind up: when the
        // vehicle is released at the commanded attitude the response has no big overshoot.
        let mut c = CascadedAttitude::new(
            AttitudeParams::default(),
            RotorParams::default(),
            CascadeParams::preset(),
            1e-3,
        );
        let cmd = AttitudeCommand {
            angle: [0.5, 0.0, 0.0],
            ..Default::default()
        };
        // Held at 0 rad with a yaw demand that also saturates: the mixer cuts, I stays bounded.
        for _ in 0..5000 {
            let o = c.control(&cmd, [0.0; 3], [0.0; 3], 31.0);
            assert!(o.mix.f.iter().all(|f| (0.0..=8.0).contains(f)));
        }
        let i_after = c.integrators();
        println!("rate integrators after 5 s held in saturation: {i_after:?} rad/s²");
        assert!(i_after[0].abs() <= CascadeParams::preset().rate_integral_max);
        // Released from 0 rad: settles at 0.5 rad without a wind-up overshoot.
        let mut s = [0.0; 6];
        let mut peak: f64 = 0.0;
        for _ in 0..2000 {
            run(&mut c, &cmd, &mut s, 1);
            peak = peak.max(s[0]);
        }
        println!(
            "after release: peak roll {peak:.4} rad, final {:.5} rad",
            s[0]
        );
        assert!(peak < 0.5 * 1.15, "overshoot: peak {peak}");
        assert!((s[0] - 0.5).abs() < 5e-3, "final {}", s[0]);

        // The same with the integrator unconditioned would wind to the bound; compare with a
        // fresh controller (no history): the responses must be close.
        let mut fresh = CascadedAttitude::new(
            AttitudeParams::default(),
            RotorParams::default(),
            CascadeParams::preset(),
            1e-3,
        );
        let mut s2 = [0.0; 6];
        let mut peak2: f64 = 0.0;
        for _ in 0..2000 {
            run(&mut fresh, &cmd, &mut s2, 1);
            peak2 = peak2.max(s2[0]);
        }
        println!("fresh controller: peak roll {peak2:.4} rad");
        assert!((peak - peak2).abs() < 0.05, "{peak} vs {peak2}");

        // Without the conditional integration the integrator would have run to its bound in
        // those 5 s: that state overshoots clearly, which is what the test guards against.
        let mut wound = fresh.clone();
        wound.reset();
        wound.integ[0] = CascadeParams::preset().rate_integral_max;
        let mut s3 = [0.0; 6];
        let mut peak3: f64 = 0.0;
        for _ in 0..2000 {
            run(&mut wound, &cmd, &mut s3, 1);
            peak3 = peak3.max(s3[0]);
        }
        println!("wound-up integrator (no anti-windup): peak roll {peak3:.4} rad");
        assert!(peak3 > peak + 0.02, "{peak3} vs {peak}");
    }

    #[test]
    fn tilt_rate_is_limited_and_the_step_settles() {
        let mut c = CascadedAttitude::new(
            AttitudeParams::default(),
            RotorParams::default(),
            CascadeParams::preset(),
            1e-3,
        );
        let cmd = AttitudeCommand {
            angle: [0.6, -0.3, 0.2],
            ..Default::default()
        };
        let mut s = [0.0; 6];
        let mut max_rate: f64 = 0.0;
        for _ in 0..3000 {
            run(&mut c, &cmd, &mut s, 1);
            max_rate = max_rate.max(s[3].abs()).max(s[4].abs());
        }
        println!("0.6 rad roll step: peak tilt rate {max_rate:.2} rad/s");
        assert!(max_rate < 4.0 * 1.1, "{max_rate}");
        assert!(
            (s[0] - 0.6).abs() < 1e-3 && (s[1] + 0.3).abs() < 1e-3,
            "{s:?}"
        );
        assert!((s[2] - 0.2).abs() < 2e-2, "{s:?}");
    }

    #[test]
    fn realised_collective_follows_the_first_order_rotor_lag() {
        let (tau, dt) = (0.02, 1e-3);
        let mut c = CascadedAttitude::new(
            AttitudeParams::default(),
            RotorParams::default(),
            CascadeParams::preset(),
            dt,
        );
        // The first command initialises the model: no step yet.
        assert_eq!(c.realised_collective(12.0), 12.0);
        // A step to 20 N: the mean over sample k (k = 0, 1, ...) is the integral of the lag's
        // response 12 + 8 (1 − e^(−t/τ)) over [k dt, (k+1) dt], divided by dt.
        for k in 0..200 {
            let got = c.realised_collective(20.0);
            let (t0, t1) = (k as f64 * dt, (k + 1) as f64 * dt);
            let exact =
                12.0 + 8.0 * (1.0 - tau * (libm::exp(-t0 / tau) - libm::exp(-t1 / tau)) / dt);
            assert!(
                (got - exact).abs() < 1e-12,
                "sample {k}: {got} against {exact}"
            );
        }
        // After 10 τ the rotors have arrived.
        assert!((c.realised_collective(20.0) - 20.0).abs() < 1e-3);
        // Reset forgets the rotors; τ = 0 passes the command through.
        c.reset();
        assert_eq!(c.realised_collective(5.0), 5.0);
        let p = CascadeParams {
            motor_time_constant: 0.0,
            ..CascadeParams::preset()
        };
        let mut c0 =
            CascadedAttitude::new(AttitudeParams::default(), RotorParams::default(), p, dt);
        assert_eq!(c0.realised_collective(5.0), 5.0);
        assert_eq!(c0.realised_collective(9.0), 9.0);
        // Non-finite commands do not poison the model.
        assert!(c.realised_collective(f64::NAN).is_nan());
        assert_eq!(c.realised_collective(5.0), 5.0);
    }

    /// `inner_loop = geometric`'s angle loop: the Euler loop's set-point for small errors, the
    /// geodesic for large ones, and W, W⁻¹ inverse to each other.
    #[test]
    fn the_so3_angle_loop_is_the_geodesic_and_the_euler_loop_for_small_errors() {
        let ka = 7.5;
        let angle = [0.05, -0.1, 0.7];
        let cmd = AttitudeCommand {
            angle: [0.05 + 1e-5, -0.1 - 2e-5, 0.7 + 3e-5],
            rate: [0.0; 3],
            acc: [0.0; 3],
        };
        let sp = so3_rate_setpoint(&cmd, angle, ka);
        for i in 0..3 {
            let euler = ka * (cmd.angle[i] - angle[i]);
            assert!(
                (sp[i] - euler).abs() < 1e-3 * ka * 3e-5,
                "{i}: {} vs {euler}",
                sp[i]
            );
        }
        // A roll error of a from level: e_R = −sin(a) e_x, so Ω_sp = K_a sin(a) on roll.
        for a in [0.3_f64, 1.0, 1.5] {
            let cmd = AttitudeCommand {
                angle: [a, 0.0, 0.0],
                rate: [0.0; 3],
                acc: [0.0; 3],
            };
            let sp = so3_rate_setpoint(&cmd, [0.0; 3], ka);
            assert!((sp[0] - ka * libm::sin(a)).abs() < 1e-12, "{a}: {sp:?}");
            assert!(sp[1].abs() < 1e-12 && sp[2].abs() < 1e-12, "{sp:?}");
        }
        // Tracking at the desired rates with no error: the set-point is the desired rates.
        let cmd = AttitudeCommand {
            angle,
            rate: [0.3, -0.2, 0.5],
            acc: [0.0; 3],
        };
        let sp = so3_rate_setpoint(&cmd, angle, ka);
        for i in 0..3 {
            assert!((sp[i] - cmd.rate[i]).abs() < 1e-12, "{sp:?}");
        }
        let back = euler_rates(angle, body_rates(angle, [0.3, -0.2, 0.5]));
        assert!(
            (back[0] - 0.3).abs() < 1e-12 && (back[2] - 0.5).abs() < 1e-12,
            "{back:?}"
        );
    }
}
