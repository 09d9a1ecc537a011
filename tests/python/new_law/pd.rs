//! PD position control with the reference's acceleration as feed-forward: the law that
//! `tests/python/test_new_law.py` adds to a copy of the tree (this file, its `pub mod` line and
//! its registry row) to show that a new law reaches every tool with no other file edited.
//!
//! ```text
//!   e = x_d − x,   ė = ẋ_d − v̂,   a = ẍ_d + Kp e + Kd ė + g,   u = a / b0
//! ```
//!
//! v̂ is the shared velocity observer ([`Differentiator`]). Kp = 5, Kd = 8: the paper's PD
//! polynomial s² + 8s + 5 (roots −7.3166 and −0.6834). The value references `@REAL_KP@`,
//! `@REAL_KD@` and `@REAL_OMEGA@` are filled in by the test from `fmutool next-vr`.

use super::differentiator::{check_omega, Differentiator};
use super::law::{require_positive, AxisContext, AxisEstimates, AxisLaw, AxisReference};
use super::smc::check_context;
use fmi2::variables::{Kind, Variable};

const P: Kind = Kind::FixedParameter;

fmi2::block! {
    /// Parameters of the PD law; each gain with its tuning box.
    #[derive(Copy)]
    pub struct PdParams {
        /// Proportional gain Kp, 1/s².
        pub pd_kp: f64 = @REAL_KP@ => Variable::real(P, 5.0, "1/s2", "pd: proportional gain Kp (s^2 + Kd s + Kp).").min(0.0).max(10000.0).tune_log(0.5, 40.0),
        /// Derivative gain Kd, 1/s.
        pub pd_kd: f64 = @REAL_KD@ => Variable::real(P, 8.0, "1/s", "pd: derivative gain Kd (on the measured velocity).").min(0.0).max(10000.0).tune_log(1.0, 20.0),
        /// Velocity-observer bandwidth, rad/s.
        pub pd_observer_omega: f64 = @REAL_OMEGA@ => Variable::real(P, 40.0, "rad/s", "pd: bandwidth of the velocity observer.").min(0.0).max(10000.0).tune_linear(5.0, 100.0),
    }
}

impl PdParams {
    /// Checks every parameter; the message names the first bad one and its value.
    pub fn validate(&self) -> Result<(), String> {
        require_positive("pd_kp", self.pd_kp, "the proportional gain must be positive.")?;
        require_positive("pd_kd", self.pd_kd, "the derivative gain must be positive.")?;
        check_omega("pd_observer_omega", self.pd_observer_omega, 1.0)
    }
}

/// PD on one axis.
#[derive(Debug, Clone)]
pub struct Pd {
    params: PdParams,
    ctx: AxisContext,
    observer: Differentiator,
    /// Last commanded control, N.
    u: f64,
}

fmi2::persist_fields!(Pd { observer, u });

impl Pd {
    pub fn new(params: &PdParams, ctx: &AxisContext) -> Result<Self, String> {
        let (params, ctx) = (*params, *ctx);
        params.validate()?;
        check_context(&ctx)?;
        let observer = Differentiator::new(
            params.pd_observer_omega,
            ctx.nominal_gain,
            ctx.gravity,
            ctx.dt,
        );
        let mut law = Self {
            params,
            ctx,
            observer,
            u: 0.0,
        };
        law.reset(0.0, &AxisReference::default());
        Ok(law)
    }
}

impl AxisLaw for Pd {
    fn reset(&mut self, pos: f64, reference: &AxisReference) {
        self.observer.reset(pos, reference.vel);
        self.u = self.ctx.gravity / self.ctx.nominal_gain;
        self.observer.applied(self.u);
    }

    fn update(&mut self, pos: f64, reference: &AxisReference) -> f64 {
        let p = self.params;
        self.observer.update(pos);
        let e = reference.pos - pos;
        let de = reference.vel - self.observer.vel();
        let a = reference.acc + p.pd_kp * e + p.pd_kd * de + self.ctx.gravity;
        let u = a / self.ctx.nominal_gain;
        self.u = if u.is_finite() { u } else { self.u };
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
