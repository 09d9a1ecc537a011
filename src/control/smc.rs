//! Classical sliding-mode position control (the paper's "SMC" baseline, Tables 2 and 3).
//!
//! # Published form
//!
//! The paper cites no source for its SMC; this is the textbook first-order sliding-mode
//! tracking controller of Slotine & Li, *Applied Nonlinear Control*, Prentice Hall 1991,
//! ch. 7 (§7.1 sliding surface and reaching condition, §7.2 boundary layer), for the axis model `ẍ = b0·u − g + d`:
//!
//! ```text
//!   e = x_d − x,   ė = ẋ_d − v̂,   s = ė + λ e
//!   u = (ẍ_d + λ ė + k s + η sat(s/Φ) + g) / b0
//! ```
//!
//! x is the measured position, v̂ the velocity of the shared state observer
//! ([`Differentiator`]: no disturbance state), g = `ctx.gravity` compensated explicitly. There
//! is **no disturbance estimate**: the law rejects d by robustness only. With this u the
//! surface obeys `ṡ = −k s − η sat(s/Φ) − d`, so for |d| ≤ D < η, outside the boundary layer
//! `s ṡ ≤ −k s² − (η − D)|s|` and |s| reaches Φ within
//! `t_r ≤ (1/k) ln((k|s(0)| + η − D)/(kΦ + η − D)) ≤ (|s(0)| − Φ)/(η − D)`; the layer is then
//! invariant, and inside it `ṡ = −(k + η/Φ) s − d` gives the ultimate bound
//! `|s| ≤ Φ D/(η + kΦ)` and, on a steady |s|, `|e| ≤ |s|/λ`.
//!
//! # Parameters ([`SmcParams`])
//!
//! **Defaults.** The FMU's start values of this law's gains are the committed tuning on real
//! rotors (`scripts/quadsim/tuned/smc.json`: `scripts/fly tune all --params realistic`); the
//! values in this table are the published ones, each parameter's preset (the parameter set
//! `paper`).
//!
//! | name | unit | published | meaning |
//! |---|---|---|---|
//! | `smc_lambda` | 1/s | 2.5 | surface slope λ: the error decays as e^{−λt} on the surface |
//! | `smc_k` | 1/s | 3 | linear reaching gain k |
//! | `smc_eta` | m/s² | 8 | switching gain η, above the disturbance bound |
//! | `smc_phi` | m/s | 1 | boundary-layer thickness Φ (sat instead of sgn) |
//! | `smc_observer_omega` | rad/s | 40 | bandwidth of the velocity observer |
//!
//! # Tuning procedure (how the published values were chosen)
//!
//! 1. λ: the sliding dynamics ė = −λe set the tracking bandwidth. The paper's PD law
//!    (kp = 5, kd = 8) has closed-loop poles −0.7 and −7.3; λ = 2.5 rad/s sits between them.
//! 2. k: the linear part alone, (s + λ)(s + k) = s² + 5.5 s + 7.5, is then of the same size as
//!    the paper's s² + 8 s + 5.
//! 3. η ≥ the largest expected disturbance per axis: the paper's wind peaks at 5 m/s² and the
//!    payload at ≈ 3 m/s² (Case 1: 1.6 + 0.8, 1.5 + 1.5; Case 2: 2.2, 2, 2), so η = 8 m/s².
//!    With the force reading of the payload (errata 2) the bound is 0.83× that; 8 covers both.
//! 4. Φ trades chattering against accuracy: inside the layer the law is linear with gain
//!    k + η/Φ on s. Keeping η/Φ ≈ 8 1/s (the paper's kd, and well below what the attitude loop
//!    between this law and the vehicle can follow) gives Φ = η/8 = 1 m/s: no chattering, and
//!    a constant 3 m/s² payload leaves |s| ≈ 0.27 m/s, |e| ≈ 0.11 m. Halving Φ halves that
//!    error and doubles the in-layer gain.
//! 5. The observer bandwidth (40 rad/s) is ≈ 4× the fastest loop pole (k + η/Φ = 11 rad/s).
//!
//! The lead's closed-loop grid search refines λ, k, Φ around these values.

use super::differentiator::{check_omega, Differentiator};
use super::law::{require, AxisContext, AxisEstimates, AxisLaw, AxisReference};
use fmi2::variables::{Kind, Variable};

const P: Kind = Kind::FixedParameter;

fmi2::block! {
    /// Parameters of the classical SMC (see the module docs for units and the tuning procedure).
    #[derive(Copy)]
    pub struct SmcParams {
        /// Sliding-surface slope λ, 1/s.
        pub smc_lambda: f64 = 31 => Variable::real(P, 5.837529441429814, "1/s", "smc: sliding-surface slope.").min(0.0).max(10000.0).preset(2.5).tune_log(0.3, 10.0),
        /// Linear reaching gain k, 1/s.
        pub smc_k: f64 = 32 => Variable::real(P, 2.95281555822558, "1/s", "smc: linear reaching gain.").min(0.0).max(10000.0).preset(3.0).tune_log(0.3, 20.0),
        /// Switching gain η, m/s².
        pub smc_eta: f64 = 33 => Variable::real(P, 8.313316083448946, "m/s2", "smc: switching gain (above the largest expected disturbance).").min(0.0).max(10000.0).preset(8.0).tune_log(0.1, 20.0),
        /// Boundary-layer thickness Φ, m/s.
        pub smc_phi: f64 = 34 => Variable::real(P, 3.6992609415226525, "m/s", "smc: boundary-layer thickness.").min(0.0).max(10000.0).preset(1.0).tune_log(0.01, 5.0),
        /// Velocity-observer bandwidth, rad/s.
        pub smc_observer_omega: f64 = 35 => Variable::real(P, 39.586006775063865, "rad/s", "smc: bandwidth of the velocity observer.").min(0.0).max(10000.0).preset(40.0).tune_log(5.0, 100.0),
    }
}
impl SmcParams {
    /// Checks every parameter; the message names the first bad one and its value.
    pub fn validate(&self) -> Result<(), String> {
        require(
            self.smc_lambda.is_finite() && self.smc_lambda > 0.0,
            "smc_lambda",
            self.smc_lambda,
            "the sliding-surface slope must be positive.",
        )?;
        require(
            self.smc_k.is_finite() && self.smc_k >= 0.0,
            "smc_k",
            self.smc_k,
            "the linear reaching gain must be zero or positive.",
        )?;
        require(
            self.smc_eta.is_finite() && self.smc_eta >= 0.0,
            "smc_eta",
            self.smc_eta,
            "the switching gain must be zero or positive.",
        )?;
        require(
            self.smc_phi.is_finite() && self.smc_phi > 0.0,
            "smc_phi",
            self.smc_phi,
            "the boundary-layer thickness must be positive.",
        )?;
        check_omega("smc_observer_omega", self.smc_observer_omega, 1.0)
    }
}

/// Checks the facts every law needs from its context.
pub(crate) fn check_context(ctx: &AxisContext) -> Result<(), String> {
    if !(ctx.dt.is_finite() && ctx.dt > 0.0) {
        return Err(format!(
            "The sample period dt = {} s is invalid: it must be a positive number of seconds.",
            ctx.dt
        ));
    }
    if !(ctx.nominal_gain.is_finite() && ctx.nominal_gain > 0.0) {
        return Err(format!(
            "The nominal input gain {} 1/kg is invalid: it must be positive (1/mass).",
            ctx.nominal_gain
        ));
    }
    if !ctx.gravity.is_finite() {
        return Err(format!(
            "The gravity term {} m/s² is not a finite number.",
            ctx.gravity
        ));
    }
    Ok(())
}

/// `sat(x) = x` clamped to [−1, 1]; 0 for NaN so a bad value cannot spread.
pub(crate) fn sat(x: f64) -> f64 {
    if x.is_nan() {
        0.0
    } else {
        x.clamp(-1.0, 1.0)
    }
}

/// Classical boundary-layer SMC on one axis.
#[derive(Debug, Clone)]
pub struct Smc {
    params: SmcParams,
    ctx: AxisContext,
    observer: Differentiator,
    s: f64,
    u: f64,
}

fmi2::persist_fields!(Smc { observer, s, u });

impl Smc {
    pub fn new(params: &SmcParams, ctx: &AxisContext) -> Result<Self, String> {
        let (params, ctx) = (*params, *ctx);
        params.validate()?;
        check_context(&ctx)?;
        let mut law = Self {
            params,
            ctx,
            observer: Differentiator::new(
                params.smc_observer_omega,
                ctx.nominal_gain,
                ctx.gravity,
                ctx.dt,
            ),
            s: 0.0,
            u: 0.0,
        };
        law.reset(0.0, &AxisReference::default());
        Ok(law)
    }

    pub fn params(&self) -> &SmcParams {
        &self.params
    }

    /// The sliding variable s = ė + λe of the last sample, m/s.
    pub fn sliding_variable(&self) -> f64 {
        self.s
    }
}

impl AxisLaw for Smc {
    fn reset(&mut self, pos: f64, reference: &AxisReference) {
        self.observer.reset(pos, reference.vel);
        self.s = 0.0;
        self.u = self.ctx.gravity / self.ctx.nominal_gain;
        self.observer.applied(self.u);
    }

    fn update(&mut self, pos: f64, reference: &AxisReference) -> f64 {
        let p = &self.params;
        self.observer.update(pos);
        let e = reference.pos - pos;
        let de = reference.vel - self.observer.vel();
        let s = de + p.smc_lambda * e;
        let a_cmd = reference.acc
            + p.smc_lambda * de
            + p.smc_k * s
            + p.smc_eta * sat(s / p.smc_phi)
            + self.ctx.gravity;
        let u = a_cmd / self.ctx.nominal_gain;
        self.s = s;
        self.u = if u.is_finite() { u } else { self.u };
        // Held by the observer unless `applied` reports something else.
        self.observer.applied(self.u);
        self.u
    }

    fn applied(&mut self, u_applied: f64) {
        if u_applied.is_finite() {
            self.observer.applied(u_applied);
        }
    }

    fn estimates(&self) -> AxisEstimates {
        AxisEstimates {
            pos: self.observer.pos(),
            vel: self.observer.vel(),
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

    fn law(axis: Axis) -> Smc {
        Smc::new(&SmcParams::preset(), &ctx(axis)).unwrap()
    }

    /// From a 5 m step the sliding variable enters |s| ≤ Φ in finite time and stays within
    /// it; the time is checked against the Slotine–Li bound.
    #[test]
    fn reaches_the_boundary_layer_in_finite_time_and_stays() {
        let c = ctx(Axis::Z);
        let p = SmcParams::preset();
        let mut l = law(Axis::Z);
        let reference = constant(5.0);
        let mut reached: Option<f64> = None;
        let mut worst_after = 0.0_f64;
        let mut s0 = None;
        let mut toy = Toy::new(&c, 0.0, 0.0);
        l.reset(0.0, &reference(0.0));
        for k in 0..20_000 {
            let t = k as f64 * c.dt;
            let u = l.update(toy.pos, &reference(t));
            l.applied(u);
            let s = l.sliding_variable();
            s0.get_or_insert(s);
            match reached {
                None if s.abs() <= p.smc_phi => reached = Some(t),
                Some(_) => worst_after = worst_after.max(s.abs()),
                None => {}
            }
            toy.step(u, t, c.dt, &disturbance);
        }
        let s0 = s0.unwrap().abs();
        let t_r = reached.expect("never reached the boundary layer");
        let (k, eta, phi, dmax) = (p.smc_k, p.smc_eta, p.smc_phi, DISTURBANCE_BOUND);
        let bound_k = (1.0 / k) * libm::log((k * s0 + eta - dmax) / (k * phi + eta - dmax));
        let bound_eta = (s0 - phi) / (eta - dmax);
        eprintln!(
            "SMC reaching: |s(0)| = {s0}, t_r = {t_r:.3} s, bound {bound_k:.3} s (k-bound), {bound_eta:.3} s (|s0|/η-type); max |s| afterwards {worst_after:.3} (Φ = {phi})"
        );
        assert!(t_r > 0.1, "reached too early to be meaningful: {t_r}");
        assert!(t_r <= bound_k, "t_r = {t_r} above the bound {bound_k}");
        assert!(worst_after <= phi, "left the layer: {worst_after}");
    }
}
