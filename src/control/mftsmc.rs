//! Model-free terminal sliding-mode position control (the paper's "MFTSMC" baseline, ref. 39).
//!
//! # Published form
//!
//! Wang, Ye, Tian, Zheng & Christov, "Model-free-based terminal SMC of quadrotor attitude and
//! position", IEEE Trans. Aerosp. Electron. Syst. 52(5), 2519–2528 (2016) (ref. 39) is not
//! available here; as its title and the paper describe it, it combines three published
//! ingredients, each implemented in its standard form:
//!
//! * the **ultra-local model** of model-free control (Fliess & Join, "Model-free control",
//!   Int. J. Control 86(12), 2013): `ẍ = F + α u`, α a fixed, user-chosen constant (here
//!   `mftsmc_alpha_ratio · b0`), F everything else (gravity, disturbance, gain mismatch);
//! * a **time-delay estimate** of F (Youcef-Toumi & Ito 1990; "intelligent PID" estimate of
//!   Fliess & Join): `F̂_k = ÿ_k − α u_{k−1}` with ÿ the measured position's second
//!   difference `(y_k − 2y_{k−1} + y_{k−2})/h²`, passed through a first-order low-pass filter
//!   (`mftsmc_filter_omega`, exact discretisation `F̂_k = a F̂_{k−1} + (1 − a) F_raw`,
//!   `a = e^{−ω_f h}`);
//! * the **nonsingular terminal sliding surface** and reaching law of Feng, Yu & Man,
//!   "Non-singular terminal sliding mode control of rigid manipulators", Automatica 38(12),
//!   2159–2167 (2002), with `sgn` replaced by `sat(·/Φ)`:
//!
//! ```text
//!   ε = x − x_d,   ε̇ = v̂ − ẋ_d,   r = p/q ∈ (1, 2)
//!   s = ε + (1/β)|ε̇|^r sgn ε̇
//!   u = (1/α) (ẍ_d − F̂ − β (q/p)|ε̇|^{2−r} sgn ε̇ − k sat(s/Φ))
//! ```
//!
//! Then `ṡ = (1/β) r |ε̇|^{r−1} (−k sat(s/Φ) + F − F̂)`; with |F − F̂| ≤ D̃ < k,
//! `s ṡ ≤ −(1/β) r |ε̇|^{r−1}(k − D̃)|s|` outside the layer — finite-time reaching, and on
//! s = 0 the error reaches zero in finite time `t = β^{−q/p} (p/(p−q)) |ε(t_r)|^{1−q/p}`
//! (Feng et al. 2002). Since 2 − r > 0 and r − 1 > 0, every power is of |ε̇| with a positive
//! exponent: no singularity at ε̇ = 0 (the point of the "nonsingular" form), and ε̇ is clamped to
//! ±1e6 m/s before the powers so that nothing overflows.
//!
//! One discrete-time detail: the term `β(q/p)|ε̇|^{2−r}` (a cube root for r = 5/3) has an
//! infinite slope at ε̇ = 0, and sampled at h it drives a period-2 limit cycle (measured at
//! hover: ±0.022 N in u, ±9e-6 m/s in v̂). Below `v0 = (2 β (q/p) h)^{1/(r−1)}` (7.6e-5 m/s at
//! the defaults and 1 kHz) the term is therefore continued linearly (secant through v0), which
//! caps its per-sample loop gain at 0.5; above v0 it is the published term unchanged.
//!
//! Unlike SMC, the reaching gain k only has to exceed the *estimation error* D̃ of F, not the
//! disturbance: this law does estimate F (its model-free part) — that is the published
//! method. The velocity ε̇ comes from the shared state observer ([`Differentiator`], no
//! disturbance state).
//!
//! **Measurement noise.** The second difference divides the position noise by h²: with the
//! plant's optional 2 mm position noise at 1 kHz the first-order filter leaves F̂ with a
//! standard deviation of ≈ √2·σ·ω_f/h ≈ 85 m/s² (measured in
//! `f_hat_noise_with_noisy_positions`) — the law is then unusable. A second-order filter
//! (`mftsmc_filter_order = 2`, two cascaded exact first-order stages) reduces it to ≈ σ·ω_f²
//! ≈ 2 m/s². The default is the published first-order filter (the plant's noise is off by
//! default); use order 2, or a lower ω_f, with noise.
//!
//! F on z contains −g, so the reported disturbance is `F̂ + g` (plus `(b0 − α)u` when
//! α ≠ b0).
//!
//! # Parameters ([`MftsmcParams`])
//!
//! **Defaults.** The FMU's start values of this law's gains are the committed tuning on real
//! rotors (`scripts/quadsim/tuned/mftsmc.json`: `scripts/fly tune all --params realistic`); the
//! values in this table are the published ones, each parameter's preset (the parameter set
//! `paper`).
//!
//! | name | unit | published | meaning |
//! |---|---|---|---|
//! | `mftsmc_alpha_ratio` | – | 1 | α / b0: the ultra-local model's input gain relative to the nominal 1/m |
//! | `mftsmc_filter_omega` | rad/s | 30 | cut-off of the low-pass filter on F̂ |
//! | `mftsmc_filter_order` | – | 1 | 1: the published first-order filter; 2: two identical first-order stages (for noisy positions) |
//! | `mftsmc_beta` | (m/s)^{p/q}/m | 1.5 | terminal-surface gain β |
//! | `mftsmc_p`, `mftsmc_q` | – | 5, 3 | exponent r = p/q ∈ (1, 2) (Feng et al. use odd p, q; with \|·\|sgn any ratio works) |
//! | `mftsmc_k` | m/s² | 5 | reaching gain k (above the estimation error of F) |
//! | `mftsmc_phi` | m | 0.1 | boundary layer Φ on s |
//! | `mftsmc_observer_omega` | rad/s | 40 | bandwidth of the velocity observer |
//!
//! # Tuning procedure (how the published values were chosen)
//!
//! 1. α = b0 (ratio 1): the TDE is stable for 0 < b_true/α < 2; the nominal value is the
//!    natural choice (tested with the vehicle 20 % heavier than the model: max error 0.066 m
//!    under the test disturbance).
//! 2. ω_f = 30 rad/s: ≈ 10× the loop bandwidth so the estimate lags the payload terms
//!    (≤ 1 rad/s) by < 0.1 m/s², but the second difference's noise (∝ 1/h²) is attenuated.
//! 3. p/q = 5/3, a common choice in the NTSMC literature (r − 1 = 2/3 keeps the reaching gain
//!    from vanishing too fast near ε̇ = 0; 2 − r = 1/3 keeps the equivalent term bounded).
//! 4. β: on the surface ε̇ = −(β|ε|)^{q/p} sgn ε, an error-dependent rate
//!    `β^{q/p}|ε|^{−2/5}` per second. β = 1.5 gives 1.3 rad/s at 1 m, 3.2 rad/s at 0.1 m and
//!    8 rad/s at 1 cm — "a few rad/s" like the paper's PD law in the working range.
//! 5. k: must exceed the TDE error, dominated by the filter lag on step-like wind changes
//!    (≤ 4 m/s² for the test wind's held jumps), hence 5 m/s²; it is also the acceleration
//!    with which a large error starts to close.
//! 6. Φ = 0.1 m: inside the layer the law acts like a stiffness k/Φ = 50 1/s² (≈ 7 rad/s) on
//!    s; the residual |s| ≤ Φ D̃/k.
//!
//! The lead's closed-loop grid search refines β, k, Φ and ω_f around these values.

use super::differentiator::{check_omega, Differentiator};
use super::law::{require, require_positive, AxisContext, AxisEstimates, AxisLaw, AxisReference};
use super::smc::{check_context, sat};
use fmi2::variables::{Kind, Variable, DIMENSIONLESS};

const P: Kind = Kind::FixedParameter;

/// |ε̇| is clamped to this before the fractional powers (m/s).
const MAX_RATE: f64 = 1e6;

fmi2::block! {
    /// Parameters of the MFTSMC (see the module docs for units and the tuning procedure).
    #[derive(Copy)]
    pub struct MftsmcParams {
        /// α / b0, dimensionless.
        pub mftsmc_alpha_ratio: f64 = 36 => Variable::real(P, 1.0, DIMENSIONLESS, "mftsmc: alpha of the ultra-local model as a multiple of 1/m.").min(0.0).max(1000.0),
        /// Low-pass cut-off on F̂, rad/s.
        pub mftsmc_filter_omega: f64 = 37 => Variable::real(P, 2.533521828841754, "rad/s", "mftsmc: low-pass cut-off of the time-delay estimate of F.").min(0.0).max(10000.0).preset(30.0).tune_log(2.0, 60.0),
        /// Order of the low-pass filter on F̂: 1 (the published first-order filter) or 2 (two
        /// identical first-order stages, for noisy position measurements).
        pub mftsmc_filter_order: u32 = 4 => Variable::integer(P, 2, "mftsmc: order of the low-pass filter on the estimate of F (1 or 2).").min(1.0).max(2.0).preset(1.0),
        /// Terminal-surface gain β, (m/s)^{p/q}/m.
        pub mftsmc_beta: f64 = 38 => Variable::real(P, 1.137270679756365, DIMENSIONLESS, "mftsmc: terminal-surface gain beta of s = e + |e-dot|^r sgn(e-dot)/beta. Its SI unit, (m/s)^r/m with r = mftsmc_p/mftsmc_q, depends on those parameters and has no fixed FMI unit: declared dimensionless, applied to SI values.").min(0.0).max(10000.0).preset(1.5).tune_log(0.2, 10.0),
        /// Exponent numerator p.
        pub mftsmc_p: f64 = 39 => Variable::real(P, 5.0, DIMENSIONLESS, "mftsmc: exponent numerator p (1 < p/q < 2).").min(0.0).max(1000.0),
        /// Exponent denominator q.
        pub mftsmc_q: f64 = 40 => Variable::real(P, 3.0, DIMENSIONLESS, "mftsmc: exponent denominator q.").min(0.0).max(1000.0),
        /// Reaching gain k, m/s².
        pub mftsmc_k: f64 = 41 => Variable::real(P, 4.528631161711829, "m/s2", "mftsmc: reaching gain.").min(0.0).max(10000.0).preset(5.0).tune_log(0.3, 30.0),
        /// Boundary layer Φ on s, m.
        pub mftsmc_phi: f64 = 42 => Variable::real(P, 0.23354112720943654, "m", "mftsmc: boundary layer on s.").min(0.0).max(10000.0).preset(0.1).tune_log(0.01, 5.0),
        /// Velocity-observer bandwidth, rad/s.
        pub mftsmc_observer_omega: f64 = 43 => Variable::real(P, 45.357124370423755, "rad/s", "mftsmc: bandwidth of the velocity observer.").min(0.0).max(10000.0).preset(40.0).tune_log(5.0, 100.0),
    }
}
impl MftsmcParams {
    /// Checks every parameter; the message names the first bad one and its value.
    pub fn validate(&self) -> Result<(), String> {
        require_positive(
            "mftsmc_alpha_ratio",
            self.mftsmc_alpha_ratio,
            "the ratio of the ultra-local model's input gain to the nominal gain must be positive.",
        )?;
        require_positive(
            "mftsmc_filter_omega",
            self.mftsmc_filter_omega,
            "the cut-off of the filter on the estimate of F must be a positive number of rad/s.",
        )?;
        if !(1..=2).contains(&self.mftsmc_filter_order) {
            return Err(format!(
                "Parameter mftsmc_filter_order = {} is invalid: the filter on the estimate of F must be of order 1 or 2.",
                self.mftsmc_filter_order
            ));
        }
        require_positive(
            "mftsmc_beta",
            self.mftsmc_beta,
            "the terminal-surface gain must be positive.",
        )?;
        require_positive(
            "mftsmc_p",
            self.mftsmc_p,
            "the exponent numerator must be positive.",
        )?;
        require_positive(
            "mftsmc_q",
            self.mftsmc_q,
            "the exponent denominator must be positive.",
        )?;
        let r = self.mftsmc_p / self.mftsmc_q;
        if !(r > 1.0 && r < 2.0) {
            return Err(format!(
                "Parameters mftsmc_p = {} and mftsmc_q = {} are invalid: the nonsingular terminal surface needs 1 < p/q < 2, but p/q = {r}.",
                self.mftsmc_p, self.mftsmc_q
            ));
        }
        require(
            self.mftsmc_k.is_finite() && self.mftsmc_k >= 0.0,
            "mftsmc_k",
            self.mftsmc_k,
            "the reaching gain must be zero or positive.",
        )?;
        require_positive(
            "mftsmc_phi",
            self.mftsmc_phi,
            "the boundary-layer thickness must be positive.",
        )?;
        check_omega("mftsmc_observer_omega", self.mftsmc_observer_omega, 1.0)
    }
}

/// Model-free nonsingular terminal SMC on one axis.
#[derive(Debug, Clone)]
pub struct Mftsmc {
    params: MftsmcParams,
    ctx: AxisContext,
    alpha: f64,
    filter_a: f64,
    /// The velocity below which the equivalent term is linear, m/s.
    v0: f64,
    /// v0^{1−r}: the linear continuation's slope over β (q/p), (m/s)^{1−r}.
    linear_slope: f64,
    observer: Differentiator,
    /// y_{k−1}, y_{k−2}, m.
    y1: f64,
    y2: f64,
    /// The control applied over the last sample, N.
    u_prev: f64,
    /// First filter stage (order 2 only), m/s².
    f_stage: f64,
    /// Filtered estimate of F (with gravity), m/s².
    f_hat: f64,
    s: f64,
    u: f64,
}

fmi2::persist_fields!(Mftsmc {
    observer,
    y1,
    y2,
    u_prev,
    f_stage,
    f_hat,
    s,
    u
});

impl Mftsmc {
    pub fn new(params: &MftsmcParams, ctx: &AxisContext) -> Result<Self, String> {
        let (params, ctx) = (*params, *ctx);
        params.validate()?;
        check_context(&ctx)?;
        let v0 = libm::pow(
            2.0 * params.mftsmc_beta / (params.mftsmc_p / params.mftsmc_q) * ctx.dt,
            1.0 / (params.mftsmc_p / params.mftsmc_q - 1.0),
        );
        let mut law = Self {
            params,
            ctx,
            alpha: params.mftsmc_alpha_ratio * ctx.nominal_gain,
            filter_a: libm::exp(-params.mftsmc_filter_omega * ctx.dt),
            v0,
            linear_slope: libm::pow(v0, 1.0 - params.mftsmc_p / params.mftsmc_q),
            observer: Differentiator::new(
                params.mftsmc_observer_omega,
                ctx.nominal_gain,
                ctx.gravity,
                ctx.dt,
            ),
            y1: 0.0,
            y2: 0.0,
            u_prev: 0.0,
            f_stage: 0.0,
            f_hat: 0.0,
            s: 0.0,
            u: 0.0,
        };
        law.reset(0.0, &AxisReference::default());
        Ok(law)
    }

    pub fn params(&self) -> &MftsmcParams {
        &self.params
    }

    /// The sliding variable s of the last sample, m.
    pub fn sliding_variable(&self) -> f64 {
        self.s
    }

    /// The filtered estimate F̂ of the ultra-local model (gravity included), m/s².
    pub fn f_hat(&self) -> f64 {
        self.f_hat
    }

    /// `β (q/p)|ε̇|^{2−r} sgn ε̇`, continued linearly below `|ε̇| = v0` (see the module docs),
    /// given `pr` = |ε̇|^r: |ε̇|^{2−r} = ε̇²/|ε̇|^r, so one power serves the surface and this term.
    fn equivalent_term(&self, deps: f64, pr: f64) -> f64 {
        let p = &self.params;
        let r = p.mftsmc_p / p.mftsmc_q;
        let c = p.mftsmc_beta / r;
        if deps.abs() >= self.v0 {
            // |ε̇| ≤ MAX_RATE keeps ε̇² finite; where |ε̇|^r or ε̇² would lose precision to
            // underflow (a tiny v0 from extreme gains), the power itself.
            let m = if pr >= f64::MIN_POSITIVE && deps.abs() > 1e-100 {
                deps * deps / pr
            } else {
                libm::pow(deps.abs(), 2.0 - r)
            };
            c * m.copysign(deps)
        } else {
            c * self.linear_slope * deps
        }
    }

    /// The velocity below which the `|ε̇|^{2−r}` term is continued linearly, m/s.
    pub fn linear_threshold(&self) -> f64 {
        self.v0
    }
}

impl AxisLaw for Mftsmc {
    /// The position history is a straight line through `pos` with the reference velocity and
    /// the last control the hover value, so the first F̂ is exactly −g (no disturbance).
    fn reset(&mut self, pos: f64, reference: &AxisReference) {
        let vel = if reference.vel.is_finite() {
            reference.vel
        } else {
            0.0
        };
        self.observer.reset(pos, vel);
        self.y1 = pos - vel * self.ctx.dt;
        self.y2 = pos - 2.0 * vel * self.ctx.dt;
        self.u_prev = self.ctx.gravity / self.alpha;
        self.f_hat = -self.ctx.gravity;
        self.f_stage = self.f_hat;
        self.s = 0.0;
        self.u = self.u_prev;
        self.observer.applied(self.u);
    }

    fn update(&mut self, pos: f64, reference: &AxisReference) -> f64 {
        let p = &self.params;
        let h = self.ctx.dt;
        self.observer.update(pos);
        // Time-delay estimate of F, low-pass filtered.
        let ydd = (pos - 2.0 * self.y1 + self.y2) / (h * h);
        let f_raw = ydd - self.alpha * self.u_prev;
        let a = self.filter_a;
        let (stage, f_new) = if p.mftsmc_filter_order == 2 {
            let stage = a * self.f_stage + (1.0 - a) * f_raw;
            (stage, a * self.f_hat + (1.0 - a) * stage)
        } else {
            (f_raw, a * self.f_hat + (1.0 - a) * f_raw)
        };
        if stage.is_finite() && f_new.is_finite() {
            self.f_stage = stage;
            self.f_hat = f_new;
        }
        if pos.is_finite() {
            self.y2 = self.y1;
            self.y1 = pos;
        }
        // Nonsingular terminal surface and reaching law (Feng, Yu & Man 2002).
        let r = p.mftsmc_p / p.mftsmc_q;
        let eps = pos - reference.pos;
        let deps = (self.observer.vel() - reference.vel).clamp(-MAX_RATE, MAX_RATE);
        let deps = if deps.is_nan() { 0.0 } else { deps };
        let pr = libm::pow(deps.abs(), r);
        let s = eps + pr.copysign(deps) / p.mftsmc_beta;
        let a_cmd = reference.acc
            - self.f_hat
            - self.equivalent_term(deps, pr)
            - p.mftsmc_k * sat(s / p.mftsmc_phi);
        let u = a_cmd / self.alpha;
        if s.is_finite() {
            self.s = s;
        }
        if u.is_finite() {
            self.u = u;
        }
        // Held unless `applied` reports something else.
        self.u_prev = self.u;
        self.observer.applied(self.u);
        self.u
    }

    fn applied(&mut self, u_applied: f64) {
        if u_applied.is_finite() {
            self.u_prev = u_applied;
            self.observer.applied(u_applied);
        }
    }

    fn estimates(&self) -> AxisEstimates {
        AxisEstimates {
            pos: self.observer.pos(),
            vel: self.observer.vel(),
            disturbance: self.f_hat + self.ctx.gravity,
            gain: self.alpha,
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

    fn law(axis: Axis) -> Mftsmc {
        Mftsmc::new(&MftsmcParams::preset(), &ctx(axis)).unwrap()
    }

    /// Holds hover on the toy for 5 s; returns the largest |u − hover| after 1 s.
    fn hover_ripple(l: &mut Mftsmc) -> f64 {
        let c = ctx(Axis::Z);
        let r = constant(-3.0)(0.0);
        let mut toy = Toy::new(&c, -3.0, 0.0);
        l.reset(-3.0, &r);
        let mut worst = 0.0_f64;
        for k in 0..5000 {
            let u = l.update(toy.pos, &r);
            l.applied(u);
            if k > 1000 {
                worst = worst.max((u - c.gravity / c.nominal_gain).abs());
            }
            toy.step(u, k as f64 * c.dt, c.dt, &no_disturbance);
        }
        worst
    }

    /// The literal |ε̇|^{1/3} term has an infinite slope at ε̇ = 0 and, sampled, drives a
    /// period-2 limit cycle (measured ±0.022 N at hover); the linear continuation below v0
    /// removes it (measured ≈ 1e-10 N).
    #[test]
    fn no_sampling_limit_cycle_at_hover() {
        let mut l = law(Axis::Z);
        let v0 = l.linear_threshold();
        assert!(v0 > 1e-5 && v0 < 1e-4, "v0 = {v0}");
        let regularised = hover_ripple(&mut l);
        let mut literal = law(Axis::Z);
        literal.v0 = 0.0;
        let literal = hover_ripple(&mut literal);
        eprintln!("MFTSMC hover ripple: literal power law {literal:.4} N, continued below v0 = {v0:.2e} m/s {regularised:.1e} N");
        assert!(literal > 0.01, "{literal}");
        assert!(regularised < 1e-6, "{regularised}");
    }

    /// A 20 % heavier vehicle than the model (b_true = 0.8·α): still tracks.
    #[test]
    fn tolerates_a_gain_mismatch() {
        let c = ctx(Axis::Z);
        let reference = sine(2.0, 0.5, 1.0);
        let mut l = law(Axis::Z);
        let mut toy = Toy::new(&c, 1.0, 1.0);
        toy.gain *= 0.8;
        l.reset(1.0, &reference(0.0));
        let mut worst = 0.0_f64;
        for k in 0..20_000 {
            let t = k as f64 * c.dt;
            let r = reference(t);
            let u = l.update(toy.pos, &r);
            l.applied(u);
            if t > 5.0 {
                worst = worst.max((toy.pos - r.pos).abs());
            }
            toy.step(u, t, c.dt, &disturbance);
        }
        eprintln!("MFTSMC with 20 % gain mismatch: max error after 5 s {worst:.4} m");
        assert!(worst < 0.1);
    }

    /// From a 5 m step the sliding variable enters |s| ≤ Φ in finite time and stays there.
    /// Bound: while s > 0 and ε̇ ≤ 0, |ε̇| < (β ε0)^{q/p}, so ε̈ ≤ −(k − β(q/p)(β ε0)^{(2−r)q/p}
    /// − D̃) =: −a_min and s ≤ ε gives t_r ≤ sqrt(2(ε0 − Φ)/a_min), D̃ the measured max |F − F̂|.
    #[test]
    fn reaches_the_boundary_layer_in_finite_time_and_stays() {
        let c = ctx(Axis::Z);
        let p = MftsmcParams::preset();
        let mut l = law(Axis::Z);
        let reference = constant(-5.0);
        let mut toy = Toy::new(&c, 0.0, 0.0);
        l.reset(0.0, &reference(0.0));
        let (mut reached, mut worst_after, mut d_tilde) = (None, 0.0_f64, 0.0_f64);
        for k in 0..20_000 {
            let t = k as f64 * c.dt;
            let u = l.update(toy.pos, &reference(t));
            l.applied(u);
            let s = l.sliding_variable();
            match reached {
                None if s.abs() <= p.mftsmc_phi => reached = Some(t),
                Some(_) => worst_after = worst_after.max(s.abs()),
                None => d_tilde = d_tilde.max((l.f_hat() + c.gravity - disturbance(t)).abs()),
            }
            toy.step(u, t, c.dt, &disturbance);
        }
        let t_r = reached.expect("never reached the boundary layer");
        let r = p.mftsmc_p / p.mftsmc_q;
        let eps0 = 5.0;
        let vmax = libm::pow(p.mftsmc_beta * eps0, 1.0 / r);
        let a_min = p.mftsmc_k - p.mftsmc_beta / r * libm::pow(vmax, 2.0 - r) - d_tilde;
        let bound = (2.0 * (eps0 - p.mftsmc_phi) / a_min).sqrt();
        eprintln!(
            "MFTSMC reaching: s(0) = {eps0}, t_r = {t_r:.3} s, bound {bound:.3} s (D̃ = {d_tilde:.2} m/s², a_min = {a_min:.2}); max |s| afterwards {worst_after:.4} m (Φ = {})",
            p.mftsmc_phi
        );
        assert!(a_min > 0.0);
        assert!(t_r > 0.3 && t_r <= bound, "t_r = {t_r}, bound {bound}");
        assert!(worst_after <= p.mftsmc_phi, "left the layer: {worst_after}");
    }

    /// Standard deviation of F̂ at hover with uniform position noise of std 2 mm (the plant's
    /// optional sensor model) for filter orders 1 and 2 (module docs quote the figures).
    #[test]
    fn f_hat_noise_with_noisy_positions() {
        let c = ctx(Axis::X);
        let sigma = 0.002;
        let mut stds = Vec::new();
        for order in [1, 2] {
            let p = MftsmcParams {
                mftsmc_filter_order: order,
                ..MftsmcParams::preset()
            };
            let mut l = Mftsmc::new(&p, &c).unwrap();
            let r = constant(0.0)(0.0);
            l.reset(0.0, &r);
            let (mut sum, mut sum2, mut n) = (0.0, 0.0, 0.0);
            for k in 0..6000 {
                // Uniform noise of std sigma, independent of the loop (open loop, u = 0).
                let y = sigma * 3f64.sqrt() * noise_sample(k);
                l.update(y, &r);
                l.applied(0.0);
                if k > 1000 {
                    let f = l.f_hat();
                    sum += f;
                    sum2 += f * f;
                    n += 1.0;
                }
            }
            stds.push((sum2 / n - (sum / n) * (sum / n)).sqrt());
        }
        let predicted = [2f64.sqrt() * sigma * 30.0 / c.dt, sigma * 30.0 * 30.0];
        eprintln!(
            "MFTSMC F̂ std with 2 mm position noise: order 1 {:.1} m/s² (≈ {:.1} predicted), order 2 {:.2} m/s² (≈ {:.2})",
            stds[0], predicted[0], stds[1], predicted[1]
        );
        assert!((stds[0] / predicted[0] - 1.0).abs() < 0.2);
        assert!((stds[1] / predicted[1] - 1.0).abs() < 0.3);
    }

    /// Uniform in [−1, 1], deterministic.
    fn noise_sample(k: u64) -> f64 {
        let mut z = k.wrapping_mul(0x9E37_79B9_7F4A_7C15).wrapping_add(12345);
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }

    /// The law-specific checks (the conformance suite covers 0, negative and NaN gains): the
    /// exponent pair must be odd integers with 1 < p/q < 2.
    #[test]
    fn validate_checks_the_exponent_pair() {
        type Case = (fn(&mut MftsmcParams), &'static str);
        let cases: [Case; 2] = [
            (|p| p.mftsmc_p = 3.0, "mftsmc_p = 3 and mftsmc_q = 3"),
            (|p| p.mftsmc_q = 1.0, "p/q = 5"),
        ];
        for (modify, needle) in cases {
            let mut p = MftsmcParams::preset();
            modify(&mut p);
            let e = p.validate().unwrap_err();
            assert!(e.contains(needle), "{e}");
            assert!(Mftsmc::new(&p, &ctx(Axis::X)).is_err());
        }
        assert!(MftsmcParams::preset().validate().is_ok());
    }
}
