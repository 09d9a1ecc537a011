//! L1 adaptive augmentation of the geometric controller, translational part.
//!
//! # Published form
//!
//! Wu, Cheng, Zhao, Gahlawat, Ackerman, Lakshmanan, Yang, Yu & Hovakimyan, "L1Quad: L1 adaptive
//! augmentation of geometric control for agile quadrotors with performance guarantees",
//! arXiv:2302.07208, 2023, §III, after Hovakimyan & Cao, *L1 Adaptive Control Theory*, SIAM 2010,
//! §2.2 (the piecewise-constant adaptation law). Per axis (world frame, z up; `v` the velocity,
//! m/s; `b0 = 1/m`; `g` the axis's gravity term, m/s²), with the geometric controller's thrust
//! vector `u_b` ([`super::geometric::thrust_vector`]) as the baseline:
//!
//! ```text
//!   state predictor     dv̂/dt = b0 u_applied − g + σ̂ + A_s (v̂ − v)        A_s = −l1_predictor_pole < 0
//!   adaptation (T = dt) σ̂ = −Φ(T)⁻¹ e^{A_s T} (v̂ − v),   Φ(T) = (e^{A_s T} − 1)/A_s,   |σ̂| ≤ l1_sigma_max
//!   filter              u_ad = −C(s) σ̂ / b0,   C(s) = ω_f/(s + ω_f)          ω_f = l1_filter_omega
//!   control             u = u_b + u_ad
//! ```
//!
//! `σ̂` (m/s²) is the estimate of the matched uncertainty — wind, payload, a weak rotor's lost
//! thrust — that makes the predicted velocity leave the measured one; the adaptation cancels the
//! prediction error in one sample (the piecewise-constant law), and only `C(s)` decides how much
//! of it reaches the control: the uncertainty below `ω_f` is rejected, above it left to the
//! baseline. That decoupling of estimation (fast) from control (band-limited) is what gives L1
//! its guaranteed robustness margin. The bound `l1_sigma_max` is the projection of Hovakimyan &
//! Cao's law onto a box: no input, however hostile, drives σ̂ beyond it.
//!
//! **What differs from L1Quad.** The controller's inputs hold positions only, so `v` is the
//! shared state observer's velocity ([`Differentiator`], `l1_observer_omega`), as for the other
//! laws without an observer of their own. Its model is told the band-limited estimate as well
//! (`b0 u_applied − g + C(s)σ̂`): otherwise a constant uncertainty `d` would leave its
//! velocity biased by `2d/ω`, which the baseline's `k_v` turns into a position error of
//! `2 k_v d/(ω k_x)` that no σ̂ can remove (0.24 m for 3 m/s² at the published gains). The predictor is advanced by forward Euler at the sample period (its pole
//! is far below `1/dt`). L1Quad also adapts the moments; here the attitude is left to the inner
//! loop, as for every law of the registry.
//!
//! # Parameters ([`L1Params`])
//!
//! Published gains (the preset, parameter set `paper`): the baseline at the paper's PD class
//! (`k_x/m = 5`, `k_v/m = 8`, as [`super::geometric`]); the predictor pole and the filter as the
//! L1 design rule asks — the filter a little above the closed loop's bandwidth (5 rad/s, above
//! the PD's dominant pole 0.68 rad/s and the payload's 0.5–0.7 rad/s sinusoids), the predictor
//! faster than the filter (20 rad/s). The start values are the committed tuning on real rotors
//! (`scripts/quadsim/tuned/l1.json`).
//!
//! | name | unit | published | meaning |
//! |---|---|---|---|
//! | `l1_kx` | 1/s² | 5 | baseline position gain k_x/m |
//! | `l1_kv` | 1/s | 8 | baseline velocity gain k_v/m |
//! | `l1_observer_omega` | rad/s | 40 | velocity observer bandwidth |
//! | `l1_predictor_pole` | rad/s | 20 | −A_s, the state predictor's pole |
//! | `l1_filter_omega` | rad/s | 5 | ω_f, the low-pass filter's bandwidth |
//! | `l1_sigma_max` | m/s² | 20 | bound on the uncertainty estimate |σ̂| |

use super::differentiator::{check_omega, Differentiator};
use super::geometric::thrust_vector;
use super::law::{require_positive, AxisContext, AxisEstimates, AxisLaw, AxisReference};
use super::smc::check_context;
use fmi2::variables::{Kind, Variable};

const P: Kind = Kind::FixedParameter;

fmi2::block! {
    /// Parameters of the L1 augmentation (units and rule in the module docs).
    #[derive(Copy)]
    pub struct L1Params {
        /// Baseline position gain k_x/m, 1/s².
        pub l1_kx: f64 = 207 => Variable::real(P, 5.886371809180597, "1/s2", "l1: baseline (geometric) position gain k_x/m.").min(0.0).max(10000.0).preset(5.0).tune_log(0.5, 40.0),
        /// Baseline velocity gain k_v/m, 1/s.
        pub l1_kv: f64 = 208 => Variable::real(P, 5.822601874391448, "1/s", "l1: baseline (geometric) velocity gain k_v/m.").min(0.0).max(10000.0).preset(8.0).tune_log(1.0, 20.0),
        /// Velocity-observer bandwidth, rad/s.
        pub l1_observer_omega: f64 = 209 => Variable::real(P, 33.77279755310483, "rad/s", "l1: bandwidth of the velocity observer whose velocity the state predictor follows.").min(0.0).max(10000.0).preset(40.0).tune_log(5.0, 100.0),
        /// −A_s, the state predictor's pole, rad/s.
        pub l1_predictor_pole: f64 = 210 => Variable::real(P, 8.648161646017284, "rad/s", "l1: -A_s, the pole of the state predictor dv_hat/dt = b0 u - g + sigma_hat + A_s (v_hat - v); below 0.5/sample_period.").min(0.0).max(10000.0).preset(20.0).tune_log(1.0, 200.0),
        /// ω_f, the bandwidth of the low-pass filter C(s) on the adaptive input, rad/s.
        pub l1_filter_omega: f64 = 211 => Variable::real(P, 5.309109715650979, "rad/s", "l1: bandwidth of the low-pass filter C(s) = w/(s + w) on the adaptive input: the uncertainty below it is cancelled.").min(0.0).max(10000.0).preset(5.0).tune_log(0.5, 60.0),
        /// Bound on the uncertainty estimate |σ̂|, m/s².
        pub l1_sigma_max: f64 = 212 => Variable::real(P, 20.0, "m/s2", "l1: bound on the magnitude of the uncertainty estimate sigma_hat (the projection of the adaptation law).").min(0.0).max(10000.0),
    }
}

impl L1Params {
    /// Checks every parameter; the message names the first bad one and its value.
    pub fn validate(&self, dt: f64) -> Result<(), String> {
        require_positive(
            "l1_kx",
            self.l1_kx,
            "the baseline position gain must be positive.",
        )?;
        require_positive(
            "l1_kv",
            self.l1_kv,
            "the baseline velocity gain must be positive.",
        )?;
        check_omega("l1_observer_omega", self.l1_observer_omega, 1.0)?;
        require_positive(
            "l1_predictor_pole",
            self.l1_predictor_pole,
            "the state predictor's pole -A_s must be positive (a stable predictor).",
        )?;
        if self.l1_predictor_pole * dt > 0.5 {
            return Err(format!(
                "Parameter l1_predictor_pole = {} is invalid: the predictor advanced by forward Euler at the sample period {dt} s needs it below 0.5/sample_period = {} rad/s.",
                self.l1_predictor_pole,
                0.5 / dt
            ));
        }
        require_positive(
            "l1_filter_omega",
            self.l1_filter_omega,
            "the filter bandwidth must be positive.",
        )?;
        require_positive(
            "l1_sigma_max",
            self.l1_sigma_max,
            "the bound on the uncertainty estimate must be positive.",
        )
    }
}

/// The L1-augmented geometric controller on one axis.
#[derive(Debug, Clone)]
pub struct L1 {
    params: L1Params,
    ctx: AxisContext,
    observer: Differentiator,
    /// Predicted velocity v̂ of the state predictor, m/s.
    v_pred: f64,
    /// The velocity the predictor follows (the observer's), at the last sample, m/s.
    v_meas: f64,
    /// Uncertainty estimate σ̂, m/s².
    sigma: f64,
    /// C(s) σ̂, m/s².
    filtered: f64,
    /// The force applied over the coming sample, N.
    u_applied: f64,
    /// Last commanded control, N.
    u: f64,
    /// `−Φ(T)⁻¹ e^{A_s T}`, 1/s: σ̂ per m/s of prediction error.
    adapt_gain: f64,
    /// `1 − e^{−ω_f T}`: the filter's exact-ZOH step share.
    filter_share: f64,
}

fmi2::persist_fields!(L1 {
    observer,
    v_pred,
    v_meas,
    sigma,
    filtered,
    u_applied,
    u
});

/// `−Φ(T)⁻¹ e^{A_s T}` of the piecewise-constant adaptation law for the scalar `A_s = −pole`
/// (1/s) and the sample period `dt` (s): `Φ = (e^{A_s T} − 1)/A_s`, so the gain is
/// `A_s e^{A_s T}/(1 − e^{A_s T})`, negative.
pub fn adaptation_gain(pole: f64, dt: f64) -> f64 {
    let a = -pole;
    let e = libm::exp(a * dt);
    a * e / (1.0 - e)
}

impl L1 {
    pub fn new(params: &L1Params, ctx: &AxisContext) -> Result<Self, String> {
        let (params, ctx) = (*params, *ctx);
        check_context(&ctx)?;
        params.validate(ctx.dt)?;
        let mut law = Self {
            params,
            ctx,
            observer: Differentiator::new(
                params.l1_observer_omega,
                ctx.nominal_gain,
                ctx.gravity,
                ctx.dt,
            ),
            v_pred: 0.0,
            v_meas: 0.0,
            sigma: 0.0,
            filtered: 0.0,
            u_applied: 0.0,
            u: 0.0,
            adapt_gain: adaptation_gain(params.l1_predictor_pole, ctx.dt),
            filter_share: -libm::expm1(-params.l1_filter_omega * ctx.dt),
        };
        law.reset(0.0, &AxisReference::default());
        Ok(law)
    }

    /// The uncertainty estimate σ̂, m/s².
    pub fn sigma(&self) -> f64 {
        self.sigma
    }

    /// The filtered estimate C(s) σ̂ the control cancels, m/s².
    pub fn filtered(&self) -> f64 {
        self.filtered
    }
}

impl AxisLaw for L1 {
    fn reset(&mut self, pos: f64, reference: &AxisReference) {
        self.observer.reset(pos, reference.vel);
        self.v_pred = reference.vel;
        self.v_meas = reference.vel;
        self.sigma = 0.0;
        self.filtered = 0.0;
        self.u = self.ctx.gravity / self.ctx.nominal_gain;
        self.u_applied = self.u;
        self.observer.applied(self.u);
    }

    fn update(&mut self, pos: f64, reference: &AxisReference) -> f64 {
        let p = self.params;
        let (b0, g, dt) = (self.ctx.nominal_gain, self.ctx.gravity, self.ctx.dt);
        // The predictor over the last sample, with what was held over it.
        let a_s = -p.l1_predictor_pole;
        let dv = b0 * self.u_applied - g + self.sigma + a_s * (self.v_pred - self.v_meas);
        let v_pred = self.v_pred + dt * dv;
        self.observer.update(pos);
        let v = self.observer.vel();
        // The piecewise-constant adaptation and the filter.
        let sigma = (self.adapt_gain * (v_pred - v)).clamp(-p.l1_sigma_max, p.l1_sigma_max);
        let filtered = self.filtered + self.filter_share * (sigma - self.filtered);
        if v_pred.is_finite() && v.is_finite() && sigma.is_finite() && filtered.is_finite() {
            self.v_pred = v_pred;
            self.v_meas = v;
            self.sigma = sigma;
            self.filtered = filtered;
        }
        let e = reference.pos - pos;
        let de = reference.vel - v;
        let u = thrust_vector(p.l1_kx, p.l1_kv, &self.ctx, reference, e, de) - self.filtered / b0;
        self.u = if u.is_finite() { u } else { self.u };
        self.u_applied = self.u;
        self.observer.applied(self.u + self.filtered / b0);
        self.u
    }

    fn applied(&mut self, u_applied: f64) {
        if u_applied.is_finite() {
            self.u_applied = u_applied;
            self.observer
                .applied(u_applied + self.filtered / self.ctx.nominal_gain);
        }
    }

    fn estimates(&self) -> AxisEstimates {
        AxisEstimates {
            pos: self.observer.pos(),
            vel: self.observer.vel(),
            disturbance: self.filtered,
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

    /// On the linear test plant a constant 3 m/s² disturbance is cancelled up to the
    /// piecewise-constant law's textbook residual: σ̂ settles at `e^{A_s T} d` (the prediction
    /// error it cancels is one sample old), so `(1 − e^{A_s T}) d` = 0.059 m/s² is left to the
    /// baseline, which holds it with the PD error `r (1 + 2 k_v/ω)/k_x` = 0.0166 m (the baseline
    /// alone: 0.84 m).
    #[test]
    fn a_constant_disturbance_is_cancelled() {
        let c = ctx(Axis::X);
        let p = L1Params::preset();
        let mut l = L1::new(&p, &c).unwrap();
        let d = 3.0;
        let out = simulate(
            &mut l,
            &c,
            0.0,
            0.0,
            &constant(0.0),
            &|_| d,
            30.0,
            |_, _| {},
        );
        let e = out.last().unwrap().error();
        let share = libm::exp(-p.l1_predictor_pole * c.dt);
        let residual = (1.0 - share) * d;
        let want = residual * (1.0 + 2.0 * p.l1_kv / p.l1_observer_omega) / p.l1_kx;
        eprintln!(
            "l1, constant {d} m/s²: x − x_d = {e:.5} m (textbook {want:.5}), C(s)σ̂ = {:.4} m/s² (textbook {:.4})",
            l.filtered(),
            share * d
        );
        assert!((l.filtered() - share * d).abs() < 1e-4, "{}", l.filtered());
        assert!((e - want).abs() < 1e-3 * want, "{e} vs {want}");
    }

    /// The filter sets the cancelled band: a sinusoidal uncertainty of frequency w reaches the
    /// control as `ω_f O/(s + ω_f O)` at s = jw, i.e. C(s) = ω_f/(s + ω_f) closed through the
    /// velocity observer `O(s) = ω²/(s + ω)²` that the adaptation sees it by (times the
    /// law's `e^{A_s T}`): 0.79 at w = ω_f (C alone: 0.71), 0.04 a decade above.
    #[test]
    fn the_filter_sets_the_cancelled_band() {
        let c = ctx(Axis::X);
        let p = L1Params::preset();
        let amplitude_ratio = |w: f64| {
            let mut l = L1::new(&p, &c).unwrap();
            let mut peak = 0.0_f64;
            let t_settle = 20.0;
            simulate(
                &mut l,
                &c,
                0.0,
                0.0,
                &constant(0.0),
                &|t| libm::sin(w * t),
                t_settle + 4.0 * std::f64::consts::PI / w,
                |s, law| {
                    if s.t > t_settle {
                        peak = peak.max(law.estimates().disturbance.abs());
                    }
                },
            );
            peak
        };
        let textbook = |w: f64| {
            type C = nalgebra::Complex<f64>;
            let s = C::new(0.0, w);
            let om = p.l1_observer_omega;
            let o = C::new(om * om, 0.0) / ((s + om) * (s + om));
            let wf = p.l1_filter_omega;
            (o * wf / (s + o * wf)).norm() * libm::exp(-p.l1_predictor_pole * c.dt)
        };
        for w in [p.l1_filter_omega, 10.0 * p.l1_filter_omega] {
            let (got, want) = (amplitude_ratio(w), textbook(w));
            eprintln!(
                "l1 filter at {w} rad/s: |C(s)σ̂| per unit of sin(w t) {got:.4}, textbook {want:.4}"
            );
            assert!((got - want).abs() < 0.05 * want, "{got} vs {want}");
        }
    }

    /// Hostile inputs — positions jumping by kilometres, NaN, an applied force of 1e12 N — never
    /// drive σ̂ beyond `l1_sigma_max` nor the control to a non-finite value.
    #[test]
    fn the_adaptation_stays_bounded_under_hostile_inputs() {
        let c = ctx(Axis::Z);
        let p = L1Params::preset();
        let mut l = L1::new(&p, &c).unwrap();
        let mut rng = Rng(7);
        let r = constant(1.0)(0.0);
        l.reset(1.0, &r);
        for k in 0..20_000 {
            let pos = match k % 97 {
                0 => f64::NAN,
                1 => 1e6,
                _ => rng.range(-1000.0, 1000.0),
            };
            let u = l.update(pos, &r);
            assert!(u.is_finite(), "k = {k}: {u}");
            assert!(l.sigma().abs() <= p.l1_sigma_max, "k = {k}: {}", l.sigma());
            assert!(l.filtered().abs() <= p.l1_sigma_max);
            l.applied(if k % 13 == 0 {
                1e12
            } else {
                rng.range(-100.0, 100.0)
            });
        }
    }
}
