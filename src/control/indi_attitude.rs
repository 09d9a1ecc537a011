//! The attitude loop by incremental nonlinear dynamic inversion (INDI), selected with
//! `inner_loop = indi` behind any position law: the rotors' moments are commanded as an
//! increment on the moments they give now, sized by the difference between the angular
//! acceleration wanted and the one measured.
//!
//! # Published form
//!
//! Smeur, Chu & de Croon, "Adaptive incremental nonlinear dynamic inversion for attitude control
//! of micro air vehicles", JGCD 39(3), 2016, eqs. (6)–(11), and Sieberling, Chu & Mulder,
//! "Robust flight control using incremental nonlinear dynamic inversion and angular acceleration
//! prediction", JGCD 33(6), 2010. Per axis of eq. (1) (roll, pitch: the force u2, u3 in N;
//! yaw: the torque u4 in N·m; Euler angles and their rates, as eq. (1) writes them):
//!
//! ```text
//!   ω_sp  = ṙ + K_a (r − angle)                |ω_sp| ≤ max_tilt_rate on roll and pitch
//!   ν     = r̈ + K_r (ω_sp − ω)                 (rad/s², wanted angular acceleration)
//!   u     = u_f + G⁻¹ (ν − α_f)                 G⁻¹ = (I_x/l, I_y/l, I_z)
//!   α_f   = H[(ω_k − ω_{k−1})/T],  u_f = H[u_rotors],  H(s) = ω_f²/(s² + 2ζ ω_f s + ω_f²)
//! ```
//!
//! `u_rotors` is what the rotors give now: the controller's first-order model of the moments it
//! commanded after the mixer (τ = `motor_time_constant`, INDI's standard actuator model;
//! `actuator_feedback = model`), or the moments of the measured rotor thrusts
//! (`actuator_feedback = telemetry`). The same filter on both keeps them synchronised; with
//! them, everything the model of eq. (1) leaves out — the gyroscopic terms, a weak rotor's lost
//! moment, the cable's pull on the attitude, an inertia error — is in `α_f − G u_f` and is
//! cancelled without being modelled. `K_a`, `K_r` and `max_tilt_rate` are the cascaded loop's
//! (`angle_gain`, `rate_crossover`: [`CascadeParams::derived`]): with a synchronised INDI the
//! rate loop sees the rotor lag alone, `ν → α` ≈ `1/(1 + τ s)`, so `K_r = 0.6/τ` leaves it the
//! lag's `atan(0.6) = 31°` less than 90° (test `margins_of_the_indi_attitude_loop`).
//!
//! **No windup**: there is no integrator. A saturated mixer holds the rotors' model (or their
//! telemetry) at the envelope, so the next command is one increment beyond what they give and
//! no more (test `a_saturated_mixer_does_not_wind_the_indi_loop_up`).
//!
//! The collective thrust goes through unchanged (the position law's), as with `cascaded`; the
//! position laws are told the collective the rotor model gives over the coming sample.

use super::attitude::{AttitudeCommand, AttitudeParams};
use super::cascade::{angle_loop, lag_shares, lag_step, CascadeOutput, CascadeParams};
use super::command_filter::CommandFilter;
use super::law::require_positive;
use super::mixer::{desaturate, mix, RotorParams};
use fmi2::persist_fields;
use fmi2::variables::{Kind, Variable};

const P: Kind = Kind::FixedParameter;

/// The damping of the synchronised filter H: second-order Butterworth.
pub const FILTER_ZETA: f64 = std::f64::consts::FRAC_1_SQRT_2;

fmi2::block! {
    /// The INDI attitude loop's own parameter (its gains are the cascaded loop's).
    #[derive(Copy)]
    pub struct IndiAttitudeParams {
        /// ω_f of the synchronised filter on the measured angular acceleration and the rotors'
        /// moments, rad/s. Default 50.
        pub indi_attitude_filter_omega: f64 = 217 => Variable::real(P, 50.0, "rad/s", "inner_loop = indi: natural frequency of the second-order Butterworth filter applied alike to the differentiated measured rates and to the rotors' moments (Smeur et al. 2016).").min(0.0).max(10000.0),
    }
}

impl IndiAttitudeParams {
    pub fn validate(&self) -> Result<(), String> {
        require_positive(
            "indi_attitude_filter_omega",
            self.indi_attitude_filter_omega,
            "the filter's natural frequency must be positive.",
        )
    }
}

/// The INDI attitude loop with its mixer and actuator model.
#[derive(Debug, Clone, PartialEq)]
pub struct IndiAttitude {
    att: AttitudeParams,
    rotor: RotorParams,
    p: CascadeParams,
    dt: f64,
    /// H on the angular accelerations (roll, pitch, yaw) and on the moments u2, u3, u4.
    filter_alpha: [CommandFilter; 3],
    filter_u: [CommandFilter; 3],
    /// The measured rates of the last sample, rad/s (NaN before the first).
    rate_prev: [f64; 3],
    /// The rotor model: u1..u4 the rotors give now, N, N, N, N·m (NaN before the first).
    realised: [f64; 4],
    /// Their mean over the last sample.
    realised_mean: [f64; 4],
    lag: [f64; 2],
}

persist_fields!(IndiAttitude {
    filter_alpha,
    filter_u,
    rate_prev,
    realised,
    realised_mean
});

impl IndiAttitude {
    pub fn new(
        att: AttitudeParams,
        rotor: RotorParams,
        p: CascadeParams,
        own: IndiAttitudeParams,
        dt: f64,
    ) -> Self {
        let f = || CommandFilter::new(own.indi_attitude_filter_omega, FILTER_ZETA, dt);
        IndiAttitude {
            att,
            rotor,
            p,
            dt,
            filter_alpha: [f(), f(), f()],
            filter_u: [f(), f(), f()],
            rate_prev: [f64::NAN; 3],
            realised: [f64::NAN; 4],
            realised_mean: [f64::NAN; 4],
            lag: lag_shares(p.motor_time_constant, dt),
        }
    }

    pub fn reset(&mut self) {
        for f in self.filter_alpha.iter_mut().chain(&mut self.filter_u) {
            f.reset(0.0, 0.0);
        }
        self.rate_prev = [f64::NAN; 3];
        self.realised = [f64::NAN; 4];
        self.realised_mean = [f64::NAN; 4];
    }

    /// The collective thrust the rotor model gives on average over the coming sample, N (the
    /// command before the first sample).
    pub fn realised_collective(&self) -> f64 {
        self.realised_mean[0]
    }

    /// The collective thrust the rotor model gives now, at the end of the last sample, N.
    pub fn collective_now(&self) -> f64 {
        self.realised[0]
    }

    /// One sample: the command, the measured angles and rates, the collective thrust demand
    /// `u1` (N) and, with `actuator_feedback = telemetry`, the measured rotor thrusts (N) →
    /// the desaturated rotor commands.
    pub fn control(
        &mut self,
        cmd: &AttitudeCommand,
        angle: [f64; 3],
        rate: [f64; 3],
        u1: f64,
        telemetry: Option<[f64; 4]>,
    ) -> CascadeOutput {
        let (p, a) = (&self.p, &self.att);
        let gain = [a.ix / a.arm_length, a.iy / a.arm_length, a.iz];
        // What the rotors give now: the model's mean over the last sample (the interval the
        // rate difference below spans), or the telemetry.
        let u_meas = match telemetry {
            Some(f) => mix(&f, self.rotor.frame, self.rotor.rotor_yaw_coefficient),
            None if self.realised_mean[0].is_finite() => self.realised_mean,
            None => [u1, 0.0, 0.0, 0.0],
        };
        let (rate_sp, ff, rate_limited) = angle_loop(cmd, angle, p, false);
        let mut demand = [u1, 0.0, 0.0, 0.0];
        for i in 0..3 {
            let nu = ff[i] + p.rate_crossover * (rate_sp[i] - rate[i]);
            let measured = if self.rate_prev[i].is_finite() {
                (rate[i] - self.rate_prev[i]) / self.dt
            } else {
                0.0
            };
            let alpha_f = self.filter_alpha[i].step(measured).value;
            let u_f = self.filter_u[i].step(u_meas[i + 1]).value;
            demand[i + 1] = u_f + gain[i] * (nu - alpha_f);
        }
        for (prev, &r) in self.rate_prev.iter_mut().zip(&rate) {
            if r.is_finite() {
                *prev = r;
            }
        }
        let mix = desaturate(demand, &self.rotor);
        // The rotor model over the coming sample: each of u1..u4 is a linear combination of
        // the rotor thrusts, so it lags like them.
        for i in 0..4 {
            if mix.u[i].is_finite() {
                self.realised_mean[i] = lag_step(&mut self.realised[i], mix.u[i], self.lag);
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
    use crate::control::cascade::InnerLoop;
    use crate::control::params::ControllerParams;
    use nalgebra::Complex;

    type C = Complex<f64>;

    fn loop_of() -> IndiAttitude {
        let cp = ControllerParams {
            inner_loop: InnerLoop::Indi,
            ..ControllerParams::default()
        }
        .resolved()
        .unwrap();
        IndiAttitude::new(cp.attitude, cp.rotor, cp.cascade, cp.indi_attitude, cp.dt)
    }

    /// The roll axis of eq. (1) behind first-order rotors (τ = motor_time_constant), explicit
    /// Euler at the sample period with `substeps`; an extra angular acceleration `d` (rad/s²:
    /// what the model misses) acts on it. Returns the roll angle after `t` s and the largest
    /// roll command seen.
    fn fly_roll(l: &mut IndiAttitude, target: f64, d: f64, t: f64) -> (f64, f64) {
        let cp = ControllerParams::default().resolved().unwrap();
        let (a, tau, dt) = (cp.attitude, cp.cascade.motor_time_constant, cp.dt);
        let u1 = 1.2 * 9.8;
        let (mut phi, mut p, mut u2) = (0.0, 0.0, 0.0);
        let mut peak = 0.0_f64;
        let cmd = AttitudeCommand {
            angle: [target, 0.0, 0.0],
            rate: [0.0; 3],
            acc: [0.0; 3],
        };
        for _ in 0..libm::round(t / dt) as usize {
            let o = l.control(&cmd, [phi, 0.0, 0.0], [p, 0.0, 0.0], u1, None);
            peak = peak.max(o.mix.u[1].abs());
            let n = 10;
            let h = dt / n as f64;
            for _ in 0..n {
                u2 += h * (o.mix.u[1] - u2) / tau;
                let acc = a.arm_length / a.ix * u2 + d;
                phi += h * p;
                p += h * acc;
            }
        }
        (phi, peak)
    }

    /// A constant unmodelled angular acceleration of 20 rad/s² (a rotor giving 10 % less than
    /// asked at hover, say) is cancelled: the roll settles on its target with no integrator;
    /// the cascaded loop needs its integrator for that.
    #[test]
    fn an_unmodelled_moment_is_cancelled_without_an_integrator() {
        let mut l = loop_of();
        let (phi, _) = fly_roll(&mut l, 0.1, 20.0, 3.0);
        eprintln!("indi attitude, 20 rad/s² unmodelled: roll {phi:.6} rad against 0.1");
        assert!((phi - 0.1).abs() < 1e-4, "{phi}");
    }

    /// Saturation: a roll target the rotors cannot reach in time keeps the mixer at its limit;
    /// the command never exceeds the envelope's roll force by more than one increment, and the
    /// command after 2 s of saturation equals the one after 0.2 s (no state grows).
    #[test]
    fn a_saturated_mixer_does_not_wind_the_indi_loop_up() {
        let mut l = loop_of();
        // Hold the vehicle (rate 0, angle 0) against a 0.5 rad target: the rate set-point
        // clamps and the rate error stays, as when the rotors cannot deliver.
        let cmd = AttitudeCommand {
            angle: [0.5, 0.0, 0.0],
            rate: [0.0; 3],
            acc: [0.0; 3],
        };
        let u1 = 1.2 * 9.8;
        let mut demands = Vec::new();
        for k in 0..2000 {
            let o = l.control(&cmd, [0.0; 3], [0.0; 3], u1, None);
            if k == 200 || k == 1999 {
                demands.push(o.mix.u[1]);
            }
        }
        eprintln!(
            "indi attitude, held at 0 against 0.5 rad: roll force {:.4} N at 0.2 s, {:.4} N at 2 s",
            demands[0], demands[1]
        );
        assert!((demands[0] - demands[1]).abs() < 1e-9, "{demands:?}");
    }

    /// The margins of the INDI attitude loop behind the rotor lag (ZOH, one sample of delay,
    /// first-order rotors, the synchronised filter on both feedback paths), the rate loop
    /// broken at the measured rate. The increment loop: `u = H A u + G⁻¹ν − H D α/G`, `α = G A
    /// u`, so `α/ν = A/(1 − H A + H D A)` (D the rate difference per sample over s T), which is
    /// the rotors' `A` wherever `D ≈ 1`: the rate loop sees the rotor lag alone.
    #[test]
    fn margins_of_the_indi_attitude_loop() {
        let cp = ControllerParams::default().resolved().unwrap();
        let (tau, dt, own) = (cp.cascade.motor_time_constant, cp.dt, cp.indi_attitude);
        let kr = cp.cascade.rate_crossover;
        let wf = own.indi_attitude_filter_omega;
        // α/ν of the increment loop: the rotor command u = u_f + G⁻¹(ν − α_f), the rotors
        // A(s) = e^{−sT}·ZOH/(1 + τ s) from command to moment, α = G·(moment), α_f = H·D·α
        // (D the backward difference at T), u_f = H·(model of A on the command).
        let alpha_per_nu = |w: f64| {
            let s = C::new(0.0, w);
            let z = C::new(0.0, w * dt).exp();
            let zoh = (C::new(1.0, 0.0) - (-s * dt).exp()) / (s * dt);
            let act = zoh / z / (s * tau + 1.0);
            let h = C::new(wf * wf, 0.0) / (s * s + s * (2.0 * FILTER_ZETA * wf) + wf * wf);
            let diff = (C::new(1.0, 0.0) - C::new(1.0, 0.0) / z) / (s * dt);
            // u = H·A_model·u + ν − H·D·α, α = A·u (per unit G): u (1 − H A) = ν − H D A u.
            let u = C::new(1.0, 0.0) / (C::new(1.0, 0.0) - h * act + h * diff * act);
            act * u
        };
        // The rate loop ν = K_r (ω_sp − ω), ω = α/s: broken at ω.
        let rate = |w: f64| alpha_per_nu(w) * kr / C::new(0.0, w);
        // Crossover and phase margin by a scan.
        let (mut wc, mut pm) = (f64::NAN, f64::NAN);
        let mut prev = rate(0.1).norm();
        for k in 1..200_000 {
            let w = 0.1 * libm::pow(10.0, 4.0 * k as f64 / 200_000.0);
            let v = rate(w);
            if prev >= 1.0 && v.norm() < 1.0 {
                wc = w;
                pm = 180.0 + v.arg().to_degrees();
            }
            prev = v.norm();
        }
        println!("indi attitude loop (rate loop broken at the measured rate, {tau} s rotors, filter {wf} rad/s): crossover {wc:.1} rad/s, PM {pm:.1} deg");
        assert!(pm >= 45.0, "{pm}");
        assert!((20.0..40.0).contains(&wc), "{wc}");
    }
}
