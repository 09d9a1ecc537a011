//! The inner loop that respects the actuators: a cascaded angle → rate attitude controller
//! whose torques go through the prioritised rotor mixer ([`mixer`](super::mixer)), selected
//! with `inner_loop = cascaded`. (`inner_loop = paper_pd`, the default, is the
//! feedback-linearising PD of [`attitude`](super::attitude) with its unlimited allocation,
//! bit-identical to the earlier releases.)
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
//! Behind it, the position loop of the paper's class (ESO ω_o = 20 + PD kp = 5, kd = 8, linear
//! as in ladrc / eso_rbf with Ĝ at its nominal value; small-angle x channel, the command filter
//! and the attitude tracking response with its feed-forward): crossover 7.9 rad/s, PM 65°, GM
//! 11.6 dB (behind `paper_pd` with the lag: 7.9 rad/s, 64°, 10.9 dB) — test
//! `position_loop_margin_behind_the_attitude_loops`.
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

const P: Kind = Kind::FixedParameter;

/// The ratio between the lead's pole and its zero (which sits at the rotor pole 1/τ).
pub const LEAD_RATIO: f64 = 3.0;

fmi2::enumeration! {
    /// Which attitude loop and mixer run behind the position law.
    #[derive(Default)]
    InnerLoop, "inner_loop", "InnerLoop", "The attitude loop and rotor allocation behind the position law." {
        /// The feedback-linearising PD of attitude.rs with the unlimited allocation (as before).
        #[default]
        PaperPd = 1, "paper_pd", "Feedback-linearising PD on the angles (att_omega, att_zeta), u2..u4 unlimited by the rotors (the earlier releases).";
        /// The cascaded angle -> rate loop with the prioritised rotor mixer.
        Cascaded = 2, "cascaded", "Cascaded angle -> rate loop (PX4, Brescianini 2013) designed for the rotor lag, prioritised desaturating mixer into the rotor envelope.";
    }
}

fmi2::block! {
    /// Gains and limits of the cascaded loop.
    #[derive(Copy)]
    pub struct CascadeParams {
        /// Rotor (motor) time constant τ the rate loop is designed for, s. Default 0.02 (the plant's).
        pub motor_time_constant: f64 = 123 => Variable::real(P, 0.02, "s", "Rotor time constant the rate loop compensates (inner_loop = cascaded; the plant's default).").min(0.0).max(1.0),
        /// Rate-loop crossover ω_c, rad/s (K_r = ω_c). Default 30.
        pub rate_crossover: f64 = 124 => Variable::real(P, 30.0, "rad/s", "Rate-loop crossover frequency (inner_loop = cascaded).").min(0.0).max(1000.0),
        /// Integral corner ω_i of the rate PI, rad/s (K_i = K_r ω_i). Default 3.
        pub rate_integral_omega: f64 = 125 => Variable::real(P, 3.0, "rad/s", "Rate-loop integral corner: K_i = K_r omega_i (inner_loop = cascaded).").min(0.0).max(1000.0),
        /// Angle-loop gain K_a, 1/s. Default 7.5 (ω_c/4).
        pub angle_gain: f64 = 126 => Variable::real(P, 7.5, "1/s", "Angle-loop gain: rate set-point per angle error (inner_loop = cascaded).").min(0.0).max(1000.0),
        /// Limit of the roll and pitch rate set-points, rad/s. Default 4 (≈ 230°/s).
        pub max_tilt_rate: f64 = 127 => Variable::real(P, 4.0, "rad/s", "Limit of the roll and pitch rate set-points (inner_loop = cascaded).").min(0.0).max(100.0),
        /// Bound of the rate integrator's output, rad/s². Default 20.
        pub rate_integral_max: f64 = 128 => Variable::real(P, 20.0, "rad/s2", "Bound of the rate integrator's angular-acceleration output (inner_loop = cascaded).").min(0.0),
    }
}

impl CascadeParams {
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
    let c_end = -(-r).exp_m1();
    [1.0 - c_end / r, c_end]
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
        }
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
        if !self.u1_realised.is_finite() {
            self.u1_realised = u1_cmd;
        }
        let [c_mean, c_end] = self.lag;
        let step = u1_cmd - self.u1_realised;
        let mean = self.u1_realised + c_mean * step;
        self.u1_realised += c_end * step;
        mean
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
        let mut rate_sp = [0.0; 3];
        let mut rate_limited = [false; 2];
        let mut alpha = [0.0; 3];
        let mut e_rate = [0.0; 3];
        for i in 0..3 {
            let e = if i == 2 {
                wrap_pi(cmd.angle[i] - angle[i])
            } else {
                cmd.angle[i] - angle[i]
            };
            let mut sp = cmd.rate[i] + p.angle_gain * e;
            let mut ff = cmd.acc[i];
            if i < 2 && sp.abs() > p.max_tilt_rate {
                sp = sp.clamp(-p.max_tilt_rate, p.max_tilt_rate);
                rate_limited[i] = true;
                ff = 0.0;
            }
            rate_sp[i] = sp;
            e_rate[i] = sp - rate[i];
            let x = kr * e_rate[i] + self.integ[i];
            let [c0, c1, d1] = self.lead;
            let y = c0 * x + c1 * self.lead_x[i] - d1 * self.lead_y[i];
            self.lead_x[i] = x;
            self.lead_y[i] = y;
            alpha[i] = ff + y;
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

    /// (crossover rad/s, phase margin deg, gain margin dB) of an open-loop response.
    fn margins(l: impl Fn(f64) -> C) -> (f64, f64, f64) {
        let n = 200_000;
        let w = |k: usize| 10f64.powf(-2.0 + 5.4 * k as f64 / n as f64);
        let mut phase_prev = l(w(0)).arg();
        let mut unwrapped = phase_prev;
        let (mut wc, mut pm, mut gm) = (f64::NAN, f64::NAN, f64::INFINITY);
        let mut mag_prev = l(w(0)).norm();
        let mut gm_found = false;
        for k in 1..=n {
            let v = l(w(k));
            let mut d = v.arg() - phase_prev;
            while d > std::f64::consts::PI {
                d -= 2.0 * std::f64::consts::PI;
            }
            while d < -std::f64::consts::PI {
                d += 2.0 * std::f64::consts::PI;
            }
            let before = unwrapped;
            unwrapped += d;
            phase_prev = v.arg();
            if mag_prev >= 1.0 && v.norm() < 1.0 {
                wc = w(k);
                let mut ph = unwrapped.to_degrees();
                while ph > 0.0 {
                    ph -= 360.0;
                }
                pm = 180.0 + ph;
            }
            let pi = -std::f64::consts::PI;
            if !gm_found && (before - pi) * (unwrapped - pi) <= 0.0 && k > 1 {
                gm = -20.0 * v.norm().log10();
                gm_found = true;
            }
            mag_prev = v.norm();
        }
        (wc, pm, gm)
    }

    #[test]
    fn margins_of_the_cascaded_attitude_loop() {
        let p = CascadeParams::default();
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

    /// The paper's position PD (kp = 5, kd = 8) with the linear ESO (ω_o = 20) of eso_rbf and
    /// ladrc behind each attitude loop: small-angle x channel ẍ = g θ, θ_d = u_x/(m g), the
    /// command filter (40 rad/s, ζ = 1) and the attitude tracking response. The ESO is fed the
    /// applied force, so its error dynamics cancel; the loop is checked through the ESO anyway.
    #[test]
    fn position_loop_margin_behind_the_attitude_loops() {
        let (kp, kd, wo) = (5.0, 8.0, 20.0);
        let (b1, b2, b3) = (3.0 * wo, 3.0 * wo * wo, wo * wo * wo);
        let filter = |w: f64| {
            let s = C::new(0.0, w);
            let wn = 40.0;
            C::new(wn * wn, 0.0) / (s * s + s * (2.0 * wn) + wn * wn)
        };
        // ESO + PD, loop broken at the force demand: K M(s) (L/s² + B) P(s).
        let eso_pd = |w: f64, p: C| {
            let s = C::new(0.0, w);
            let one = C::new(1.0, 0.0);
            let zero = C::new(0.0, 0.0);
            let m = Matrix3::new(
                s + b1,
                -one,
                zero,
                C::new(b2, 0.0),
                s,
                -one,
                C::new(b3, 0.0),
                zero,
                s,
            )
            .try_inverse()
            .unwrap();
            let l = Vector3::new(C::new(b1, 0.0), C::new(b2, 0.0), C::new(b3, 0.0));
            let b = Vector3::new(zero, one, zero);
            let z = m * (l / (s * s) + b) * p;
            -(z[0] * kp + z[1] * kd + z[2])
        };
        let lp = Loop {
            tau: 0.02,
            dt: 1e-3,
            extra: 1,
            p: CascadeParams::default(),
        };
        // Today's PD (kp = 400, kd = 40, feed-forward rate and acceleration), sampled alike.
        let pd_old = |w: f64, lagged: bool| {
            let s = C::new(0.0, w);
            let g = if lagged {
                lp.actuator(w)
            } else {
                lp.actuator(w) * (s * lp.tau + 1.0)
            };
            let pd = s * 40.0 + 400.0;
            g * (s * s + pd) / (s * s + g * pd)
        };
        // Sanity: with P = 1 the ESO drops out and the loop is (kd s + kp)/s².
        let s = C::new(0.0, 3.0);
        let pure = (s * kd + kp) / (s * s);
        assert!((-eso_pd(3.0, C::new(1.0, 0.0)) - pure).norm() < 1e-9);
        for (name, att) in [
            (
                "cascaded, 20 ms lag",
                &(|w: f64| lp.tracking(w)) as &dyn Fn(f64) -> C,
            ),
            ("paper_pd, 20 ms lag", &|w: f64| pd_old(w, true)),
            ("paper_pd, ideal rotors", &|w: f64| pd_old(w, false)),
        ] {
            let m = margins(|w| -eso_pd(w, filter(w) * att(w)));
            println!(
                "position loop (ESO ω_o = 20 + PD kp = 5, kd = 8) behind {name}: crossover {:.2} rad/s, PM {:.1} deg, GM {:.1} dB",
                m.0, m.1, m.2
            );
            assert!(m.1 > 30.0, "{name}: {m:?}");
        }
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
            CascadeParams::default(),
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
        assert!(i_after[0].abs() <= CascadeParams::default().rate_integral_max);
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
            CascadeParams::default(),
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
        wound.integ[0] = CascadeParams::default().rate_integral_max;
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
            CascadeParams::default(),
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
            CascadeParams::default(),
            dt,
        );
        // The first command initialises the model: no step yet.
        assert_eq!(c.realised_collective(12.0), 12.0);
        // A step to 20 N: the mean over sample k (k = 0, 1, ...) is the integral of the lag's
        // response 12 + 8 (1 − e^(−t/τ)) over [k dt, (k+1) dt], divided by dt.
        for k in 0..200 {
            let got = c.realised_collective(20.0);
            let (t0, t1) = (k as f64 * dt, (k + 1) as f64 * dt);
            let exact = 12.0 + 8.0 * (1.0 - tau * ((-t0 / tau).exp() - (-t1 / tau).exp()) / dt);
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
            ..CascadeParams::default()
        };
        let mut c0 =
            CascadedAttitude::new(AttitudeParams::default(), RotorParams::default(), p, dt);
        assert_eq!(c0.realised_collective(5.0), 5.0);
        assert_eq!(c0.realised_collective(9.0), 9.0);
        // Non-finite commands do not poison the model.
        assert!(c.realised_collective(f64::NAN).is_nan());
        assert_eq!(c.realised_collective(5.0), 5.0);
    }
}
