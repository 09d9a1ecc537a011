//! Cascaded PID position control: the classic baseline the paper's introduction names.
//!
//! # Published form
//!
//! The textbook PID of Åström & Hägglund, *Advanced PID Control*, ISA 2006, ch. 3 (derivative
//! acting on the measurement, integrator windup and back-calculation with the tracking time
//! constant T_t; also Åström & Murray, *Feedback Systems*, 2008, §10.4, for the rule
//! T_t = √(T_i T_d)), written per axis for the model `ẍ = b0·u − g + d` with the reference's
//! acceleration as feed-forward, exactly like the other position laws:
//!
//! ```text
//!   e = x_d − x,   ė = ẋ_d − v̂
//!   a = ẍ_d + Kp e + Kd ė + I + g,          u = a / b0        (b0 = 1/m, g = ctx.gravity)
//!   dI/dt = Ki e + b0 (u_applied − u) / T_t,   |I| ≤ pid_integral_limit,   Ki = Kp / T_i
//! ```
//!
//! The integral action is given by Åström's integral time T_i (`pid_integral_time`, s) rather
//! than by Ki (1/s³, a unit the model description's unit table does not have); Kp and Kd are
//! the gains of the paper's PD form.
//!
//! *Derivative on the measurement*: the measured position is the only signal that is
//! differentiated; the reference enters through its own (analytic) velocity ẋ_d, so a jump of
//! x_d gives no derivative kick (set-point weight 0 on the *numerically differentiated*
//! reference, 1 on its rate; the proportional set-point weight is 1). *Anti-windup* is
//! back-calculation: the control actually applied after the tilt and thrust limits, projected
//! through the measured attitude ([`AxisLaw::applied`]), is compared with the law's command,
//! and the difference bleeds the integrator with the time constant T_t. A clamp on |I|
//! (conditional integration's bound) keeps the state finite under absurd inputs as well.
//!
//! **Velocity**: v̂ is the shared state observer ([`Differentiator`], bandwidth
//! `pid_observer_omega`), as for SMC, MFTSMC and ADFOC, instead of Åström's first-order
//! filtered derivative `Kd s/(1 + s Td/N)`. Two reasons: (1) the comparison stays about the
//! law — every baseline without an observer of its own gets the same velocity; (2) noise: a
//! first-order filtered derivative passes white position noise up to the Nyquist frequency
//! with the gain N/Td (for 2 mm motion-capture noise at 1 kHz and N/Td = 40 rad/s,
//! std(v) ≈ σ/√(h·Tf) ≈ 0.4 m/s, i.e. ≈ 3 N of thrust noise through Kd), whereas the observer's
//! velocity rolls off as ω²/s above ω. In Åström's terms the observer *is* the derivative
//! filter, with N = ω·Td = 40 · 1.18 ≈ 47 (second order, and fed with the applied control so it
//! has no lag with respect to it).
//!
//! # Parameters ([`PidParams`]) and how the published values were chosen
//!
//! The project's rule (docs/guide/campaigns.md, "The baselines' published gains"): *match the linear
//! error dynamics to the paper's kp = 5, kd = 8 class*, never tune on the test scenarios. With
//! the undisturbed error dynamics `e⃛ + Kd ë + Kp ė + Ki e = 0`, the closed-loop polynomial is
//! chosen as the paper's PD polynomial times one integral root c:
//!
//! ```text
//!   s³ + Kd s² + Kp s + Ki = (s² + 8 s + 5)(s + c),   Kd = 8 + c,  Kp = 5 + 8c,  Ki = 5c
//! ```
//!
//! so the paper's two roots stay exactly where they are. c = 0.25 rad/s, a factor 2.7 below the
//! slowest of them, keeps the integral mode from speeding up the loop (Kp = 7 and Kd = 8.25 sit
//! in the class of the other baselines: ADFOC 7, SMC 7.5), while a constant disturbance is
//! removed with a time constant of 4 s. **Closed-loop roots: −7.3166, −0.6834 (the paper's
//! kp = 5, kd = 8) and −0.25 (integral).** T_i = Kp/Ki = 5.6 s, T_d = Kd/Kp = 1.179 s, so
//! Åström's T_t = √(T_i T_d) = 2.57 s (between T_d and T_i, as the rule requires).
//!
//! **Defaults.** The FMU's start values of this law's gains are the committed tuning on real
//! rotors (`scripts/quadsim/tuned/pid.json`: `scripts/fly tune all --params realistic`); the
//! values in this table are the published ones, each parameter's preset (the parameter set
//! `paper`).
//!
//! | name | unit | published | meaning |
//! |---|---|---|---|
//! | `pid_kp` | 1/s² | 7 | proportional gain Kp |
//! | `pid_integral_time` | s | 5.6 | integral time T_i, Ki = Kp/T_i = 1.25 1/s³ (10000: practically PD) |
//! | `pid_kd` | 1/s | 8.25 | derivative gain Kd |
//! | `pid_tracking_time` | s | 2.57 | back-calculation time constant T_t (start value 0: √(T_i T_d) of the gains in use) |
//! | `pid_integral_limit` | m/s² | 8 | bound on |I|: the disturbance bound SMC's η is sized to (wind 5 + payload 3) |
//! | `pid_observer_omega` | rad/s | 40 | bandwidth of the velocity observer (≈ 5× the fastest root) |
//!
//! # Measured in the conformance suite (`control/conformance.rs`)
//!
//! Sine tracking on the toy double integrator: RMSE after 5 s 2.5e-4 m undisturbed; under the
//! bounded test disturbance (|d| ≤ 5.1 m/s²) RMSE 0.33 m, max 0.62 m — the weakest of the
//! laws (SMC 0.10 / 0.20 m): matched to the paper's linear error dynamics, the PID has neither
//! a disturbance estimate nor a switching term, and its slow integral root (0.25 rad/s) cannot
//! follow the 0.5–0.7 rad/s payload sinusoids. After 5 s of saturation it is back to 1.9e-3 m
//! within 20 s (the integral root again).

use super::differentiator::{check_omega, Differentiator};
use super::law::{require, require_positive, AxisContext, AxisEstimates, AxisLaw, AxisReference};
use super::smc::check_context;
use fmi2::variables::{Kind, Variable};

const P: Kind = Kind::FixedParameter;

fmi2::block! {
    /// Parameters of the PID law (see the module docs for units and the tuning rule).
    #[derive(Copy)]
    pub struct PidParams {
        /// Proportional gain Kp, 1/s².
        pub pid_kp: f64 = 98 => Variable::real(P, 30.78511912374429, "1/s2", "pid: proportional gain Kp ((s^2 + 8 s + 5)(s + 0.25) = s^3 + Kd s^2 + Kp s + Ki).").min(0.0).max(10000.0).preset(7.0).tune_log(0.5, 40.0),
        /// Integral time T_i (Ki = Kp/T_i), s.
        pub pid_integral_time: f64 = 99 => Variable::real(P, 1.5592690587465015, "s", "pid: integral time Ti; the integral gain is Ki = pid_kp/Ti.").min(0.0).max(10000.0).preset(5.6).tune_log(0.3, 30.0),
        /// Derivative gain Kd, 1/s.
        pub pid_kd: f64 = 100 => Variable::real(P, 8.163395076679185, "1/s", "pid: derivative gain Kd (on the measured velocity; the reference enters through its own velocity).").min(0.0).max(10000.0).preset(8.25).tune_log(1.0, 20.0),
        /// Back-calculation tracking time constant T_t, s; 0 = derived, √(T_i T_d)
        /// ([`PidParams::tracking_time`]).
        pub pid_tracking_time: f64 = 101 => Variable::real(P, 0.0, "s", "pid: anti-windup back-calculation time constant T_t. 0 (default): derived, sqrt(Ti Td) with Td = pid_kd/pid_kp (Astrom's rule).").min(0.0).max(10000.0).preset(2.57),
        /// Bound on the integral term, m/s².
        pub pid_integral_limit: f64 = 102 => Variable::real(P, 8.0, "m/s2", "pid: bound on the magnitude of the integral term.").min(0.0).max(10000.0),
        /// Velocity-observer bandwidth, rad/s.
        pub pid_observer_omega: f64 = 103 => Variable::real(P, 42.21731382133863, "rad/s", "pid: bandwidth of the velocity observer (the derivative filter).").min(0.0).max(10000.0).preset(40.0).tune_log(5.0, 100.0),
    }
}

impl PidParams {
    /// The back-calculation time constant in use, s: `pid_tracking_time`, or where it is 0
    /// Åström's `T_t = √(T_i T_d)`, `T_d = Kd/Kp` — between the derivative and the integral
    /// time, so the integrator is bled as fast as the loop can follow and no faster.
    pub fn tracking_time(&self) -> f64 {
        if self.pid_tracking_time == 0.0 {
            libm::sqrt(self.pid_integral_time * self.pid_kd / self.pid_kp)
        } else {
            self.pid_tracking_time
        }
    }

    /// Checks every parameter; the message names the first bad one and its value.
    pub fn validate(&self) -> Result<(), String> {
        require_positive(
            "pid_kp",
            self.pid_kp,
            "the proportional gain must be positive (a double integrator needs it).",
        )?;
        require_positive(
            "pid_integral_time",
            self.pid_integral_time,
            "the integral time must be a positive number of seconds.",
        )?;
        require_positive(
            "pid_kd",
            self.pid_kd,
            "the derivative gain must be positive (a double integrator needs damping).",
        )?;
        // Hurwitz: s³ + Kd s² + Kp s + Ki is stable iff Kd, Kp > 0 and Ki < Kd·Kp, i.e.
        // T_i > 1/Kd.
        require(
            self.pid_integral_time * self.pid_kd > 1.0,
            "pid_integral_time",
            self.pid_integral_time,
            &format!(
                "the closed loop s^3 + Kd s^2 + Kp s + Kp/Ti is unstable unless Ti > 1/Kd = {} s (pid_kd = {}).",
                1.0 / self.pid_kd,
                self.pid_kd
            ),
        )?;
        require(
            self.pid_tracking_time.is_finite() && self.pid_tracking_time >= 0.0,
            "pid_tracking_time",
            self.pid_tracking_time,
            "the anti-windup tracking time constant must be a positive number of seconds, or 0 to derive it as sqrt(Ti Td).",
        )?;
        require_positive(
            "pid_integral_limit",
            self.pid_integral_limit,
            "the bound on the integral term must be positive.",
        )?;
        check_omega("pid_observer_omega", self.pid_observer_omega, 1.0)
    }
}

/// PID with back-calculation anti-windup on one axis.
#[derive(Debug, Clone)]
pub struct Pid {
    params: PidParams,
    ctx: AxisContext,
    observer: Differentiator,
    /// Integral term I, m/s².
    integral: f64,
    /// Last commanded control, N.
    u: f64,
    /// Back-calculation time constant in use, s ([`PidParams::tracking_time`]).
    tracking_time: f64,
}

fmi2::persist_fields!(Pid {
    observer,
    integral,
    u
});

impl Pid {
    pub fn new(params: &PidParams, ctx: &AxisContext) -> Result<Self, String> {
        let (params, ctx) = (*params, *ctx);
        params.validate()?;
        check_context(&ctx)?;
        let mut law = Self {
            params,
            ctx,
            observer: Differentiator::new(
                params.pid_observer_omega,
                ctx.nominal_gain,
                ctx.gravity,
                ctx.dt,
            ),
            integral: 0.0,
            u: 0.0,
            tracking_time: params.tracking_time(),
        };
        law.reset(0.0, &AxisReference::default());
        Ok(law)
    }

    pub fn params(&self) -> &PidParams {
        &self.params
    }

    /// The integral gain Ki = Kp/T_i, 1/s³.
    pub fn ki(&self) -> f64 {
        self.params.pid_kp / self.params.pid_integral_time
    }

    /// The integral term I, m/s².
    pub fn integral(&self) -> f64 {
        self.integral
    }

    /// Adds `delta` to the integral, clamped to ±`pid_integral_limit`; a non-finite result is
    /// dropped.
    fn integrate(&mut self, delta: f64) {
        let lim = self.params.pid_integral_limit;
        let i = (self.integral + delta).clamp(-lim, lim);
        if i.is_finite() {
            self.integral = i;
        }
    }
}

impl AxisLaw for Pid {
    fn reset(&mut self, pos: f64, reference: &AxisReference) {
        self.observer.reset(pos, reference.vel);
        self.integral = 0.0;
        self.u = self.ctx.gravity / self.ctx.nominal_gain;
        self.observer.applied(self.u);
    }

    fn update(&mut self, pos: f64, reference: &AxisReference) -> f64 {
        let p = self.params;
        self.observer.update(pos);
        let e = reference.pos - pos;
        let de = reference.vel - self.observer.vel();
        let a_cmd = reference.acc + p.pid_kp * e + p.pid_kd * de + self.integral + self.ctx.gravity;
        let u = a_cmd / self.ctx.nominal_gain;
        self.u = if u.is_finite() { u } else { self.u };
        // Held by the observer unless `applied` reports something else.
        self.observer.applied(self.u);
        // Forward Euler on Ki·e; the back-calculation part follows in `applied`.
        self.integrate(self.ctx.dt * self.ki() * e);
        self.u
    }

    fn applied(&mut self, u_applied: f64) {
        if u_applied.is_finite() {
            self.observer.applied(u_applied);
            let deficit = self.ctx.nominal_gain * (u_applied - self.u);
            self.integrate(self.ctx.dt * deficit / self.tracking_time);
        }
    }

    fn estimates(&self) -> AxisEstimates {
        AxisEstimates {
            pos: self.observer.pos(),
            vel: self.observer.vel(),
            // The integral rejects d but is not an estimate of it (it also holds the
            // back-calculation and the initial transient): reported as no estimate.
            disturbance: 0.0,
            gain: self.ctx.nominal_gain,
            weight_norm: 0.0,
            switching_gain: 0.0,
        }
    }

    fn clone_box(&self) -> Box<dyn AxisLaw> {
        Box::new(self.clone())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::differentiator::testkit::*;
    use crate::control::law::Axis;

    /// The start value 0 derives T_t = √(T_i T_d) from the gains in use; a set value is kept.
    #[test]
    fn the_tracking_time_is_derived_from_the_gains() {
        let d = PidParams::default();
        assert_eq!(d.pid_tracking_time, 0.0);
        let want = libm::sqrt(d.pid_integral_time * d.pid_kd / d.pid_kp);
        assert_eq!(d.tracking_time(), want);
        assert!((want - 0.643).abs() < 1e-3, "{want}");
        assert_eq!(PidParams::preset().tracking_time(), 2.57);
        let law = Pid::new(&d, &ctx(Axis::X)).unwrap();
        assert_eq!(law.tracking_time, want);
    }

    /// The documented closed-loop roots: the defaults factor as (s² + 8s + 5)(s + 0.25).
    #[test]
    fn defaults_are_the_papers_pd_roots_times_an_integral_root() {
        let p = PidParams::preset();
        let ki = p.pid_kp / p.pid_integral_time;
        let c = 0.25;
        assert!((p.pid_kd - (8.0 + c)).abs() < 1e-12);
        assert!((p.pid_kp - (5.0 + 8.0 * c)).abs() < 1e-12);
        assert!((ki - 5.0 * c).abs() < 1e-12);
        let poly = |s: f64| s * s * s + p.pid_kd * s * s + p.pid_kp * s + ki;
        for root in [-7.316_624_790_355_4, -0.683_375_209_644_6, -0.25] {
            assert!(poly(root).abs() < 1e-9, "{root}: {}", poly(root));
        }
        let (ti, td) = (p.pid_integral_time, p.pid_kd / p.pid_kp);
        assert!((p.pid_tracking_time - (ti * td).sqrt()).abs() < 0.01);
        assert!(td < p.pid_tracking_time && p.pid_tracking_time < ti);
    }

    /// A constant 3 m/s² disturbance: the integral removes it (a PD law keeps d/Kp). The
    /// integral settles at −d(1 + 2Kd/ω): the observer's velocity bias 2d/ω (no disturbance
    /// state) enters through Kd and is integrated away as well.
    #[test]
    fn integral_action_removes_a_constant_disturbance() {
        let c = ctx(Axis::X);
        let mut l = Pid::new(&PidParams::preset(), &c).unwrap();
        let out = simulate(
            &mut l,
            &c,
            0.0,
            0.0,
            &constant(0.0),
            &|_| 3.0,
            40.0,
            |_, _| {},
        );
        let e = out.last().unwrap().error().abs();
        eprintln!(
            "PID constant 3 m/s²: |e| at 40 s {e:.2e} m, I = {:.4} m/s²",
            l.integral()
        );
        assert!(e < 1e-3, "{e}");
        let p = PidParams::preset();
        let want = -3.0 * (1.0 + 2.0 * p.pid_kd / p.pid_observer_omega);
        assert!(
            (l.integral() - want).abs() < 1e-2,
            "{} vs {want}",
            l.integral()
        );
    }

    /// Saturation: with the applied control held at 0 N against a 1 m error, a plain
    /// integrator ramps without bound (Ki·t); back-calculation settles the integral where the
    /// command exceeds the applied control by only Ki·e·T_t (I → Ki·T_t − Kp).
    #[test]
    fn back_calculation_limits_windup() {
        let c = ctx(Axis::X);
        let run = |tt: f64| {
            let p = PidParams {
                pid_tracking_time: tt,
                pid_integral_limit: 1e6,
                ..PidParams::preset()
            };
            let mut l = Pid::new(&p, &c).unwrap();
            let r = constant(1.0)(0.0);
            l.reset(0.0, &r);
            let mut u = 0.0;
            for _ in 0..20_000 {
                u = l.update(0.0, &r);
                l.applied(0.0);
            }
            (l.integral(), u * c.nominal_gain)
        };
        let p = PidParams::preset();
        let ((tracked, excess), (untracked, _)) = (run(p.pid_tracking_time), run(1e4));
        eprintln!("PID 20 s held at 0 N with a 1 m error: I = {tracked:.3} m/s² (command {excess:.3} m/s² above the limit) with T_t = {} s, I = {untracked:.3} m/s² without tracking", p.pid_tracking_time);
        let ki = p.pid_kp / p.pid_integral_time;
        let want = ki * p.pid_tracking_time - p.pid_kp;
        assert!((tracked - want).abs() < 0.01, "{tracked} vs {want}");
        assert!((excess - ki * p.pid_tracking_time).abs() < 0.01);
        assert!(untracked > 20.0);
    }

    #[test]
    fn validate_checks_the_hurwitz_condition() {
        let p = PidParams {
            pid_integral_time: 0.1,
            ..PidParams::preset()
        };
        let e = p.validate().unwrap_err();
        assert!(
            e.starts_with("Parameter pid_integral_time = 0.1 is invalid: the closed loop"),
            "{e}"
        );
        // Practically PD.
        assert!(PidParams {
            pid_integral_time: 10000.0,
            ..PidParams::preset()
        }
        .validate()
        .is_ok());
    }
}
