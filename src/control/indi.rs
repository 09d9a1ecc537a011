//! Incremental nonlinear dynamic inversion (INDI) of the translational dynamics: the law that
//! rejects disturbances by measuring their effect instead of modelling or estimating them.
//!
//! # Published form
//!
//! Smeur, de Croon & Chu, "Cascaded incremental nonlinear dynamic inversion for MAV disturbance
//! rejection", Control Engineering Practice 73, 2018, §3 (the outer loop), and Tal & Karaman,
//! "Accurate tracking of aggressive quadrotor trajectories using incremental nonlinear dynamic
//! inversion and differential flatness", IEEE T-CST 29(3), 2021, eq. (13): the thrust vector
//! is the one that produced the acceleration measured now, plus the increment that turns the
//! measured acceleration into the wanted one,
//!
//! ```text
//!   ν   = ẍ_d + k_p (x_d − x) + k_d (ẋ_d − v̂)                  (m/s², wanted acceleration)
//!   u   = u_f + (ν − a_f)/b0                                   (N, b0 = 1/m)
//!   a_f = H(s)[a_meas],  u_f = H(s)[u_meas],  H(s) = ω_f²/(s² + 2ζ ω_f s + ω_f²), ζ = 1/√2
//! ```
//!
//! per axis, world frame, z up. `a_meas` is the accelerometer's specific force turned into the
//! world frame by the measured attitude, gravity removed ([`AxisSensing::acc`]); `u_meas` the
//! thrust force the rotors give now along the measured body axis ([`AxisSensing::force`]: the
//! controller's first-order rotor model or the rotors' telemetry, `actuator_feedback`). Both go
//! through the *same* filter `H`, so the increment compares signals of the same age (Smeur et
//! al.'s synchronisation); the filter removes the accelerometer's noise and the rotors'
//! vibration. Everything the thrust does not explain — wind, drag, the cable's pull, a weak
//! rotor — is in `a_f − (b0 u_f − g)`, so it is cancelled with the filter's lag and no model of
//! it; that difference is this law's disturbance estimate.
//!
//! **No windup.** The law has no integrator: its memory is the measured actuator state `u_f`. A
//! saturated actuator keeps `u_f` at the limit, and the command stays one increment beyond it
//! instead of growing (test `a_saturated_actuator_does_not_wind_the_command_up`).
//!
//! **Velocity**: the shared state observer ([`Differentiator`], `indi_observer_omega`) fed with
//! the *measured* acceleration instead of the model's, so its velocity has no bias under a
//! disturbance (a complementary filter of position and accelerometer).
//!
//! **Inputs.** It reads `acc_x`, `acc_y`, `acc_z` (an accelerometer: connect the plant's outputs
//! of those names) and, with `actuator_feedback = telemetry`, `rotor_thrust_1..4`. Inputs
//! reading exactly (0, 0, 0) — unconnected; a real accelerometer never reads an exact zero
//! vector, except at the first sample, when a plant still holding u = 0 is in free fall — are
//! replaced by the acceleration the thrust model gives, so the law flies as its PD instead of
//! taking a reading of free fall for real; from the second sample on that is said once.
//!
//! # Parameters ([`IndiParams`])
//!
//! Published gains (the preset, parameter set `paper`) by the project's rule for the baselines
//! (docs/guide/campaigns.md): the paper's PD error dynamics `s² + 8 s + 5`, and the filter at
//! 20 rad/s, below the attitude loop's 30 rad/s crossover whose tilt realises the increments and
//! above the position loop's 7.3 rad/s fast root. The start values are the committed tuning on
//! real rotors (`scripts/quadsim/tuned/indi.json`).
//!
//! | name | unit | published | meaning |
//! |---|---|---|---|
//! | `indi_kp` | 1/s² | 5 | position gain k_p |
//! | `indi_kd` | 1/s | 8 | velocity gain k_d |
//! | `indi_filter_omega` | rad/s | 20 | ω_f of the synchronised filter H |
//! | `indi_observer_omega` | rad/s | 40 | bandwidth of the velocity observer |

use super::command_filter::CommandFilter;
use super::differentiator::{check_omega, Differentiator};
use super::law::{
    require_positive, AxisContext, AxisEstimates, AxisLaw, AxisReference, AxisSensing,
};
use super::smc::check_context;
use fmi2::variables::{Kind, Variable};

const P: Kind = Kind::FixedParameter;

/// The damping of the synchronised filter H: second-order Butterworth.
pub const FILTER_ZETA: f64 = std::f64::consts::FRAC_1_SQRT_2;

fmi2::block! {
    /// Parameters of the INDI law (units and rule in the module docs).
    #[derive(Copy)]
    pub struct IndiParams {
        /// Position gain k_p, 1/s².
        pub indi_kp: f64 = 213 => Variable::real(P, 3.990127255340326, "1/s2", "indi: position gain k_p of the wanted acceleration.").min(0.0).max(10000.0).preset(5.0).tune_log(0.5, 40.0),
        /// Velocity gain k_d, 1/s.
        pub indi_kd: f64 = 214 => Variable::real(P, 7.4084635562288845, "1/s", "indi: velocity gain k_d of the wanted acceleration.").min(0.0).max(10000.0).preset(8.0).tune_log(1.0, 20.0),
        /// ω_f of the synchronised second-order filter on the measured acceleration and thrust, rad/s.
        pub indi_filter_omega: f64 = 215 => Variable::real(P, 7.176841071898584, "rad/s", "indi: natural frequency of the second-order Butterworth filter applied alike to the measured acceleration and the measured thrust.").min(0.0).max(10000.0).preset(20.0).tune_log(2.0, 100.0),
        /// Velocity-observer bandwidth, rad/s.
        pub indi_observer_omega: f64 = 216 => Variable::real(P, 19.432765705595667, "rad/s", "indi: bandwidth of the velocity observer (fed with the measured acceleration).").min(0.0).max(10000.0).preset(40.0).tune_log(5.0, 100.0),
    }
}

impl IndiParams {
    /// Checks every parameter; the message names the first bad one and its value.
    pub fn validate(&self) -> Result<(), String> {
        require_positive(
            "indi_kp",
            self.indi_kp,
            "the position gain must be positive.",
        )?;
        require_positive(
            "indi_kd",
            self.indi_kd,
            "the velocity gain must be positive.",
        )?;
        check_omega("indi_filter_omega", self.indi_filter_omega, 1.0)?;
        check_omega("indi_observer_omega", self.indi_observer_omega, 1.0)
    }
}

/// INDI on one axis.
#[derive(Debug, Clone)]
pub struct Indi {
    params: IndiParams,
    ctx: AxisContext,
    observer: Differentiator,
    /// H on the measured acceleration and on the measured force.
    filter_acc: CommandFilter,
    filter_force: CommandFilter,
    /// The sensors of the coming sample.
    sensed: AxisSensing,
    /// The filters' outputs at the last sample: m/s², N.
    acc_f: f64,
    force_f: f64,
    /// Last commanded control, N.
    u: f64,
    /// Whether a sensing came yet, and whether the unconnected accelerometer was said.
    sensed_once: bool,
    noticed: bool,
    notice: Option<String>,
}

fmi2::persist_fields!(Indi {
    observer,
    filter_acc,
    filter_force,
    sensed,
    acc_f,
    force_f,
    u,
    sensed_once,
    noticed
});

impl Indi {
    pub fn new(params: &IndiParams, ctx: &AxisContext) -> Result<Self, String> {
        let (params, ctx) = (*params, *ctx);
        params.validate()?;
        check_context(&ctx)?;
        let filter = || CommandFilter::new(params.indi_filter_omega, FILTER_ZETA, ctx.dt);
        let mut law = Self {
            params,
            ctx,
            observer: Differentiator::new(
                params.indi_observer_omega,
                ctx.nominal_gain,
                ctx.gravity,
                ctx.dt,
            ),
            filter_acc: filter(),
            filter_force: filter(),
            sensed: AxisSensing::default(),
            acc_f: 0.0,
            force_f: 0.0,
            u: 0.0,
            sensed_once: false,
            noticed: false,
            notice: None,
        };
        law.reset(0.0, &AxisReference::default());
        Ok(law)
    }

    /// The hover force of this axis, N (the weight on z, 0 on x and y).
    fn hover(&self) -> f64 {
        self.ctx.gravity / self.ctx.nominal_gain
    }
}

impl AxisLaw for Indi {
    fn reset(&mut self, pos: f64, reference: &AxisReference) {
        let hover = self.hover();
        self.observer.reset(pos, reference.vel);
        self.observer.applied(hover);
        self.filter_acc.reset(0.0, 0.0);
        self.filter_force.reset(hover, 0.0);
        self.sensed = AxisSensing {
            acc: 0.0,
            force: hover,
            accelerometer: true,
        };
        self.acc_f = 0.0;
        self.force_f = hover;
        self.u = hover;
        self.sensed_once = false;
        self.noticed = false;
    }

    fn senses(&self) -> bool {
        true
    }

    fn sense(&mut self, s: &AxisSensing) {
        let mut s = *s;
        if !s.accelerometer {
            // No accelerometer: the acceleration the thrust alone gives, so the increment is
            // the PD's and nothing flies away on a reading of free fall.
            s.acc = self.ctx.nominal_gain * s.force - self.ctx.gravity;
            // Not on the first sample: a plant integrated on the input held before the
            // controller's first command (the paper's ideal rotors at u = 0) is in free fall
            // there and reads exactly 0 with its accelerometer connected.
            if self.sensed_once && !self.noticed && self.ctx.gravity != 0.0 {
                self.noticed = true;
                self.notice = Some(
                    "The accelerometer inputs acc_x, acc_y, acc_z read exactly 0 (unconnected): algorithm = indi takes the acceleration its thrust model gives instead, so it flies as its PD without measuring the disturbances; connect them to an accelerometer (the plant's outputs of those names). (Said once.)"
                        .to_string(),
                );
            }
        }
        self.sensed_once = true;
        if s.acc.is_finite() && s.force.is_finite() {
            self.sensed = s;
        }
    }

    fn update(&mut self, pos: f64, reference: &AxisReference) -> f64 {
        let p = self.params;
        let b0 = self.ctx.nominal_gain;
        self.observer.update(pos);
        let acc_f = self.filter_acc.step(self.sensed.acc).value;
        let force_f = self.filter_force.step(self.sensed.force).value;
        if acc_f.is_finite() && force_f.is_finite() {
            self.acc_f = acc_f;
            self.force_f = force_f;
        }
        let e = reference.pos - pos;
        let de = reference.vel - self.observer.vel();
        let nu = reference.acc + p.indi_kp * e + p.indi_kd * de;
        let u = self.force_f + (nu - self.acc_f) / b0;
        self.u = if u.is_finite() { u } else { self.u };
        // The observer integrates the measured acceleration over the coming sample.
        self.observer
            .applied((self.sensed.acc + self.ctx.gravity) / b0);
        self.u
    }

    /// The applied force is not used: the measured actuator state comes through
    /// [`AxisLaw::sense`].
    fn applied(&mut self, _u_applied: f64) {}

    fn estimates(&self) -> AxisEstimates {
        let b0 = self.ctx.nominal_gain;
        AxisEstimates {
            pos: self.observer.pos(),
            vel: self.observer.vel(),
            disturbance: self.acc_f - (b0 * self.force_f - self.ctx.gravity),
            gain: b0,
            weight_norm: 0.0,
            switching_gain: 0.0,
        }
    }

    fn clone_box(&self) -> Box<dyn AxisLaw> {
        Box::new(self.clone())
    }

    fn take_notice(&mut self) -> Option<String> {
        self.notice.take()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::differentiator::testkit::*;
    use crate::control::law::Axis;

    /// A constant 3 m/s² disturbance on the linear test plant with an ideal accelerometer: it
    /// is measured and cancelled, so the error goes to 0 (the PD baseline keeps 0.84 m), and the
    /// disturbance estimate `a_f − (b0 u_f − g)` is the disturbance.
    #[test]
    fn a_constant_disturbance_is_measured_and_cancelled() {
        let c = ctx(Axis::Z);
        let p = IndiParams::preset();
        let mut l = Indi::new(&p, &c).unwrap();
        let d = 3.0;
        let out = simulate(
            &mut l,
            &c,
            0.0,
            0.0,
            &constant(0.0),
            &|_| d,
            20.0,
            |_, _| {},
        );
        let e = out.last().unwrap().error();
        let est = l.estimates().disturbance;
        eprintln!("indi, constant {d} m/s² on z: x − x_d = {e:.2e} m, estimate {est:.4} m/s²");
        assert!(e.abs() < 1e-4, "{e}");
        assert!((est - d).abs() < 1e-6, "{est}");
    }

    /// The textbook response: with the increment closing through the same filter on both
    /// signals, a disturbance reaches the vehicle as `(1 − H(s)) d`. For a step of d that
    /// residual has the area `2ζ d/ω_f` — a velocity kick the PD then removes — so the peak
    /// position error scales with `1/ω_f`: doubling ω_f halves it.
    #[test]
    fn the_filter_sets_the_rejection() {
        let c = ctx(Axis::X);
        let peak = |w: f64| {
            let p = IndiParams {
                indi_filter_omega: w,
                ..IndiParams::preset()
            };
            let mut l = Indi::new(&p, &c).unwrap();
            let out = simulate(
                &mut l,
                &c,
                0.0,
                0.0,
                &constant(0.0),
                &|t| if t >= 1.0 { 3.0 } else { 0.0 },
                6.0,
                |_, _| {},
            );
            out.iter().map(|s| s.error().abs()).fold(0.0, f64::max)
        };
        let (slow, fast) = (peak(10.0), peak(20.0));
        eprintln!("indi, 3 m/s² step: peak error {slow:.4} m at w_f 10, {fast:.4} m at 20 rad/s");
        assert!(slow / fast > 1.8 && slow / fast < 2.2, "{slow} / {fast}");
    }

    /// The actuator saturates: the rotors give 0 N along x whatever is asked, against a 1 m
    /// error, for 20 s. The command stays one increment beyond the measured force (the PD
    /// demand k_p e/b0 = 6 N), at 1 s as at 20 s: no windup.
    #[test]
    fn a_saturated_actuator_does_not_wind_the_command_up() {
        let c = ctx(Axis::X);
        let p = IndiParams::preset();
        let mut l = Indi::new(&p, &c).unwrap();
        let r = constant(1.0)(0.0);
        l.reset(0.0, &r);
        let mut at_1s = 0.0;
        let mut u = 0.0;
        for k in 0..20_000 {
            l.sense(&AxisSensing {
                acc: 0.0,
                force: 0.0,
                accelerometer: true,
            });
            u = l.update(0.0, &r);
            l.applied(0.0);
            if k == 1000 {
                at_1s = u;
            }
        }
        let want = p.indi_kp * 1.0 / c.nominal_gain;
        eprintln!("indi, saturated at 0 N for 20 s: command {at_1s:.4} N at 1 s, {u:.4} N at 20 s (k_p e / b0 = {want:.4} N)");
        assert!((u - want).abs() < 1e-6 * want, "{u} vs {want}");
        assert!((at_1s - u).abs() < 1e-6 * want);
    }

    /// No accelerometer (inputs at exactly 0): at hover on the reference the command is the
    /// weight, as with one, instead of the full thrust a reading of free fall would ask for;
    /// the law says so once, from the second sample on (at the first, a plant still holding
    /// the input from before the controller's first command reads exactly 0 legitimately).
    #[test]
    fn an_unconnected_accelerometer_flies_the_pd_and_is_said_once() {
        let c = ctx(Axis::Z);
        let mut l = Indi::new(&IndiParams::default(), &c).unwrap();
        let r = constant(1.0)(0.0);
        l.reset(1.0, &r);
        let hover = c.gravity / c.nominal_gain;
        for k in 0..2000 {
            l.sense(&AxisSensing {
                acc: -c.gravity,
                force: hover,
                accelerometer: false,
            });
            let u = l.update(1.0, &r);
            assert!((u - hover).abs() < 1e-9 * hover, "{u}");
            l.applied(u);
            let notice = l.take_notice();
            assert_eq!(notice.is_some(), k == 1, "{notice:?}");
        }
    }
}
