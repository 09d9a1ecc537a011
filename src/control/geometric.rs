//! Geometric tracking control on SE(3): the position part, as quadrotor labs fly it today.
//!
//! # Published form
//!
//! Lee, Leok & McClamroch, "Geometric tracking control of a quadrotor UAV on SE(3)", IEEE CDC
//! 2010, eqs. (15)–(16): with the position error `e_x = x − x_d` and the velocity error
//! `e_v = v − ẋ_d` (world frame), the desired thrust vector is
//!
//! ```text
//!   A = −k_x e_x − k_v e_v + m g e_3 + m ẍ_d          (N, world frame; z up here, e_3 = e_z)
//!   f = A · R e_3,   b_3d = A/|A|                       (thrust along the body axis, desired axis)
//! ```
//!
//! It is the nominal controller of RotorPy (`SE3Control`) and the baseline that L1Quad augments
//! ([`super::l1`]). Its attitude part, the error on SO(3), acts behind every position law in the
//! inner loop; here the position part is written per axis, as every law of the registry is:
//! `A` is separable, `A_i = m (ẍ_d,i + (k_x/m)(x_d,i − x_i) + (k_v/m)(ẋ_d,i − v̂_i)) + m g δ_iz`,
//! and the allocation ([`allocate`](super::allocation::allocate)) turns `(A_x, A_y, A_z)` into
//! the total thrust and the desired attitude — `b_3d = A/|A|` at the tilt limit's clamp.
//!
//! The gains are per unit of nominal mass (`geometric_kx = k_x/m`, 1/s²; `geometric_kv =
//! k_v/m`, 1/s), so a vehicle's mass changes no gain. There is no disturbance estimate and no
//! integral: a constant disturbance acceleration `d` leaves the error `d (1 + 2 k_v/ω)/k_x`
//! (the observer's velocity bias `2d/ω` enters through `k_v`), the textbook PD response the
//! test `a_constant_disturbance_leaves_the_pd_error` checks.
//!
//! **Velocity**: `v̂` is the shared state observer ([`Differentiator`], bandwidth
//! `geometric_observer_omega`), as for PID, SMC, MFTSMC and ADFOC: the controller's inputs hold
//! positions only.
//!
//! # Parameters ([`GeometricParams`])
//!
//! Published gains (the preset, parameter set `paper`) by the project's rule for the baselines
//! (docs/guide/campaigns.md): the linear error dynamics of the paper's PD, `s² + 8 s + 5`, so
//! `k_x/m = 5`, `k_v/m = 8`.
//!
//! **The start values are the published gains, not the committed tuning.** The tuning on real
//! rotors by the common rule (`scripts/quadsim/tuned/geometric.json`: `k_x/m` 36.2 1/s², `k_v/m`
//! 5.68 1/s, observer 54.9 rad/s; `scripts/fly tune geometric --params realistic --budget 200
//! --seeds 2`) leaves the position loop 29.7° of phase margin behind the cascaded attitude loop,
//! short of the 30° every default must keep (the margin test), and, flown on the realistic test
//! scenarios at 30 seeds, it is lost in 19 (case1_realistic), 29 (case2), 28 (case3) and 12
//! (rotor fault) of 30 flights: the paper's white-noise wind drives the tilt into its limit and
//! the underdamped (ζ = 0.47), undisturbed-optimal PD cannot ride it out. A PD without a
//! disturbance estimate buys its training score with stiffness; the comparisons fly the tuned
//! set as `tuned` all the same.
//!
//! | name | unit | published | meaning |
//! |---|---|---|---|
//! | `geometric_kx` | 1/s² | 5 | position gain k_x/m |
//! | `geometric_kv` | 1/s | 8 | velocity gain k_v/m |
//! | `geometric_observer_omega` | rad/s | 40 | bandwidth of the velocity observer |

use super::differentiator::{check_omega, Differentiator};
use super::law::{require_positive, AxisContext, AxisEstimates, AxisLaw, AxisReference};
use super::smc::check_context;
use fmi2::variables::{Kind, Variable};

const P: Kind = Kind::FixedParameter;

fmi2::block! {
    /// Parameters of the geometric controller's position part (units and rule in the module docs).
    #[derive(Copy)]
    pub struct GeometricParams {
        /// Position gain k_x/m, 1/s².
        pub geometric_kx: f64 = 204 => Variable::real(P, 5.0, "1/s2", "geometric: position gain k_x/m of Lee et al. 2010 (per unit of nominal mass).").min(0.0).max(10000.0).preset(5.0).tune_log(0.5, 40.0),
        /// Velocity gain k_v/m, 1/s.
        pub geometric_kv: f64 = 205 => Variable::real(P, 8.0, "1/s", "geometric: velocity gain k_v/m (per unit of nominal mass; on the observer's velocity).").min(0.0).max(10000.0).preset(8.0).tune_log(1.0, 20.0),
        /// Velocity-observer bandwidth, rad/s.
        pub geometric_observer_omega: f64 = 206 => Variable::real(P, 40.0, "rad/s", "geometric: bandwidth of the velocity observer.").min(0.0).max(10000.0).preset(40.0).tune_log(5.0, 100.0),
    }
}

impl GeometricParams {
    /// Checks every parameter; the message names the first bad one and its value.
    pub fn validate(&self) -> Result<(), String> {
        require_positive(
            "geometric_kx",
            self.geometric_kx,
            "the position gain must be positive (a double integrator needs it).",
        )?;
        require_positive(
            "geometric_kv",
            self.geometric_kv,
            "the velocity gain must be positive (a double integrator needs damping).",
        )?;
        check_omega(
            "geometric_observer_omega",
            self.geometric_observer_omega,
            1.0,
        )
    }
}

/// Lee's thrust vector along one axis, N: `(ẍ_d + k_x e + k_v ė + g)/b0` with `e = x_d − x`
/// (m), `ė = ẋ_d − v̂` (m/s), the gains per unit mass and `g` the axis's gravity term. Shared
/// with the L1 augmentation, whose nominal controller it is.
pub fn thrust_vector(
    kx: f64,
    kv: f64,
    ctx: &AxisContext,
    r: &AxisReference,
    e: f64,
    de: f64,
) -> f64 {
    (r.acc + kx * e + kv * de + ctx.gravity) / ctx.nominal_gain
}

/// The geometric controller's position part on one axis.
#[derive(Debug, Clone)]
pub struct Geometric {
    params: GeometricParams,
    ctx: AxisContext,
    observer: Differentiator,
    /// Last commanded control, N.
    u: f64,
}

fmi2::persist_fields!(Geometric { observer, u });

impl Geometric {
    pub fn new(params: &GeometricParams, ctx: &AxisContext) -> Result<Self, String> {
        let (params, ctx) = (*params, *ctx);
        params.validate()?;
        check_context(&ctx)?;
        let mut law = Self {
            params,
            ctx,
            observer: Differentiator::new(
                params.geometric_observer_omega,
                ctx.nominal_gain,
                ctx.gravity,
                ctx.dt,
            ),
            u: 0.0,
        };
        law.reset(0.0, &AxisReference::default());
        Ok(law)
    }
}

impl AxisLaw for Geometric {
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
        let u = thrust_vector(p.geometric_kx, p.geometric_kv, &self.ctx, reference, e, de);
        self.u = if u.is_finite() { u } else { self.u };
        self.observer.applied(self.u);
        self.u
    }

    fn applied(&mut self, u_applied: f64) {
        self.observer.applied(u_applied);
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

    /// A constant 3 m/s² disturbance on the linear test plant: the error settles at the PD's
    /// `d (1 + 2 k_v/ω)/k_x` (no integral, the observer's velocity bias through k_v).
    #[test]
    fn a_constant_disturbance_leaves_the_pd_error() {
        let c = ctx(Axis::X);
        let p = GeometricParams::preset();
        let mut l = Geometric::new(&p, &c).unwrap();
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
        let want = d * (1.0 + 2.0 * p.geometric_kv / p.geometric_observer_omega) / p.geometric_kx;
        eprintln!("geometric, constant {d} m/s²: x − x_d = {e:.5} m, textbook {want:.5} m");
        assert!((e - want).abs() < 1e-3 * want, "{e} vs {want}");
    }

    /// Undisturbed, the error obeys s² + k_v s + k_x: from a 1 m offset the response is the
    /// closed-form one of that polynomial (roots −7.317 and −0.683 at the published gains).
    #[test]
    fn the_step_response_is_the_pd_polynomials() {
        let c = ctx(Axis::X);
        let p = GeometricParams::preset();
        let mut l = Geometric::new(&p, &c).unwrap();
        let out = simulate(
            &mut l,
            &c,
            1.0,
            0.0,
            &constant(0.0),
            &no_disturbance,
            6.0,
            |_, _| {},
        );
        let disc = (p.geometric_kv * p.geometric_kv - 4.0 * p.geometric_kx).sqrt();
        let (r1, r2) = (
            (-p.geometric_kv + disc) / 2.0,
            (-p.geometric_kv - disc) / 2.0,
        );
        // e(0) = 1, ė(0) = 0: e = (r2 e^{r1 t} − r1 e^{r2 t})/(r2 − r1).
        for s in out.iter().step_by(500).skip(1) {
            let want = (r2 * libm::exp(r1 * s.t) - r1 * libm::exp(r2 * s.t)) / (r2 - r1);
            assert!(
                (s.pos - want).abs() < 0.01,
                "t = {}: {} vs {want}",
                s.t,
                s.pos
            );
        }
    }
}
