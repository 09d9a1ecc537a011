//! Linear ADRC in Gao's bandwidth parameterisation, one translational axis — the "LADRC"
//! comparison controller of Tables 2 and 3.
//!
//! Z. Gao, "Scaling and bandwidth-parameterization based controller tuning", Proceedings of the
//! 2003 American Control Conference, pp. 4989–4996. The observer is the same linear ESO as the
//! paper's method ([`super::eso`], observer bandwidth `ω_o`, gains `3ω_o, 3ω_o², ω_o³`, exact
//! ZOH, nominal input gain `b0 = 1/m`, gravity in the lumped disturbance), and the control law is
//!
//! ```text
//! u = [ω_c² (x_d − Z1) + 2ω_c (ẋ_d − Z2) + ẍ_d − Z3] / b0          (N)
//! ```
//!
//! — a PD on the *observer's* position and velocity (Gao's form; the paper's method uses the
//! measured position instead), closed-loop poles at `−ω_c` (double), and the disturbance
//! estimate cancelled with the *fixed* gain `b0`.
//!
//! **Gains.** The FMU's defaults are the committed tuning on real rotors
//! (`scripts/quadsim/tuned/ladrc.json`). The paper's reference 38 gives no LADRC gains (errata
//! item 11); the published configuration (the preset, parameter set `paper`) has
//! `ω_c = √5 ≈ 2.236 rad/s`: `ω_c² = kp = 5`, the same natural frequency `√kp` as the paper's
//! PD `s² + 8s + 5` (which is over-damped, ζ = 1.79), critically damped instead. With
//! `use_paper_gains = true` the law uses `kp = 5`, `kd = 8` in place of `ω_c²`, `2ω_c` — then the
//! only differences from the ESO-RBF law are the fixed gain and `Z1` in place of the measured
//! position.

use super::eso::Eso;
use super::eso_rbf::validate_context;
use super::law::{AxisContext, AxisEstimates, AxisLaw, AxisReference};
use fmi2::persist_fields;
use fmi2::variables::{Kind, Variable};

const P: Kind = Kind::FixedParameter;

fmi2::block! {
    /// Parameters of the LADRC law (the same on all three axes). Tuned (the boxes of
    /// `scripts/fly tune`): LADRC in its own bandwidth parametrisation (Gao 2003: kp = omega_c^2,
    /// kd = 2 omega_c) and the observer's omega_o.
    #[derive(Copy)]
    pub struct LadrcParams {
        /// Observer bandwidth ω_o, rad/s. Default: the committed tuning (preset 20, as the paper's ESO).
        pub omega_o: f64 = 27 as "ladrc_omega_o" => Variable::real(P, 16.9302685903736, "rad/s", "ladrc: ESO bandwidth.").min(0.0).max(10000.0).preset(20.0).tune_log(5.0, 80.0),
        /// Controller bandwidth ω_c, rad/s. Default: the committed tuning (preset √5 ≈ 2.236).
        pub omega_c: f64 = 28 as "ladrc_omega_c" => Variable::real(P, 2.9564064721206664, "rad/s", "ladrc: controller bandwidth (the paper's configuration: sqrt(5), the same kp = 5 as the paper's law).").min(0.0).max(10000.0).preset(2.236_067_977_499_79).tune_log(0.5, 10.0),
        /// Use `kp`, `kd` instead of `ω_c²`, `2ω_c`. Default false.
        pub use_paper_gains: bool = 1 as "ladrc_use_paper_gains" => Variable::boolean(P, false, "ladrc: use ladrc_kp, ladrc_kd instead of omega_c^2, 2 omega_c."),
        /// Position gain used with `use_paper_gains`, 1/s². Default 5.
        pub kp: f64 = 29 as "ladrc_kp" => Variable::real(P, 5.0, "1/s2", "ladrc: position gain with ladrc_use_paper_gains.").min(0.0).max(10000.0),
        /// Velocity gain used with `use_paper_gains`, 1/s. Default 8.
        pub kd: f64 = 30 as "ladrc_kd" => Variable::real(P, 8.0, "1/s", "ladrc: velocity gain with ladrc_use_paper_gains.").min(0.0).max(10000.0),
        /// Start the ESO's velocity at the reference velocity (true) or at zero (false, default).
        pub start_at_reference_velocity: bool = 2 as "ladrc_start_at_reference_velocity" => Variable::boolean(P, false, "ladrc: start the ESO velocity at the reference velocity."),
    }
}
impl LadrcParams {
    pub fn validate(&self) -> Result<(), String> {
        let checks = [
            (
                "ladrc_omega_o",
                self.omega_o,
                "the observer bandwidth must be positive",
            ),
            (
                "ladrc_omega_c",
                self.omega_c,
                "the controller bandwidth must be positive",
            ),
            ("ladrc_kp", self.kp, "the position gain must be positive"),
            ("ladrc_kd", self.kd, "the velocity gain must be positive"),
        ];
        for (n, v, why) in checks {
            if !v.is_finite() {
                return Err(format!(
                    "Parameter {n} = {v} is invalid: it must be a finite number."
                ));
            }
            if v <= 0.0 {
                return Err(format!("Parameter {n} = {v} is invalid: {why}."));
            }
        }
        Ok(())
    }

    /// The `(kp, kd)` the law uses: `(ω_c², 2ω_c)` or the paper's gains.
    pub fn gains(&self) -> (f64, f64) {
        if self.use_paper_gains {
            (self.kp, self.kd)
        } else {
            (self.omega_c * self.omega_c, 2.0 * self.omega_c)
        }
    }
}

/// The LADRC law on one axis.
#[derive(Debug, Clone)]
pub struct Ladrc {
    p: LadrcParams,
    ctx: AxisContext,
    kp: f64,
    kd: f64,
    eso: Eso,
    last_y: f64,
    u_cmd: f64,
    z_used: [f64; 3],
    pending: bool,
}

persist_fields!(Ladrc {
    eso,
    last_y,
    u_cmd,
    z_used,
    pending
});

impl Ladrc {
    pub fn new(params: &LadrcParams, ctx: &AxisContext) -> Result<Ladrc, String> {
        params.validate()?;
        validate_context(ctx)?;
        let (kp, kd) = params.gains();
        let mut law = Ladrc {
            p: *params,
            ctx: *ctx,
            kp,
            kd,
            eso: Eso::new(params.omega_o, ctx.nominal_gain, ctx.dt),
            last_y: 0.0,
            u_cmd: 0.0,
            z_used: [0.0; 3],
            pending: false,
        };
        law.reset(0.0, &AxisReference::default());
        Ok(law)
    }

    pub fn params(&self) -> &LadrcParams {
        &self.p
    }
}

impl AxisLaw for Ladrc {
    fn reset(&mut self, pos: f64, reference: &AxisReference) {
        let v0 = if self.p.start_at_reference_velocity {
            reference.vel
        } else {
            0.0
        };
        self.eso.reset([pos, v0, -self.ctx.gravity]);
        self.last_y = pos;
        self.u_cmd = self.ctx.gravity / self.ctx.nominal_gain;
        self.z_used = self.eso.z();
        self.pending = false;
    }

    fn update(&mut self, pos: f64, r: &AxisReference) -> f64 {
        if self.pending {
            self.eso.update(self.last_y, self.u_cmd);
        }
        let z = self.eso.z();
        let u0 = self.kp * (r.pos - z[0]) + self.kd * (r.vel - z[1]) + r.acc;
        let u = (u0 - z[2]) / self.ctx.nominal_gain;
        self.z_used = z;
        self.last_y = pos;
        self.u_cmd = u;
        self.pending = true;
        u
    }

    fn applied(&mut self, u_applied: f64) {
        self.eso.update(self.last_y, u_applied);
        self.pending = false;
    }

    fn estimates(&self) -> AxisEstimates {
        AxisEstimates {
            pos: self.z_used[0],
            vel: self.z_used[1],
            disturbance: self.z_used[2] + self.ctx.gravity,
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
    use crate::control::law::Axis;

    fn ctx() -> AxisContext {
        AxisContext {
            axis: Axis::Z,
            dt: 1e-3,
            nominal_gain: 1.0 / 1.2,
            gravity: 9.8,
        }
    }

    fn run(law: &mut Ladrc, n: usize, d: f64) -> (Vec<f64>, f64) {
        let (mut x, mut v, dt) = (0.0f64, 0.0f64, 1e-3);
        let mut us = Vec::new();
        let mut last_err = 0.0;
        for k in 0..n {
            let t = k as f64 * dt;
            let r = AxisReference {
                pos: 1.0,
                vel: 0.0,
                acc: 0.0,
            };
            let u = law.update(x, &r).clamp(0.0, 30.0);
            law.applied(u);
            us.push(u);
            let a = u / 1.2 - 9.8 + if t > 5.0 { d } else { 0.0 };
            x += v * dt + 0.5 * a * dt * dt;
            v += a * dt;
            last_err = 1.0 - x;
        }
        (us, last_err)
    }

    /// The ESO removes a constant disturbance (hover trim, persistence and validation are the
    /// conformance suite's); the paper's gains give a different law than the bandwidth form.
    #[test]
    fn eso_removes_a_constant_disturbance_and_paper_gains_differ() {
        // From the ground to 1 m, then a constant 2 m/s² disturbance from t = 5 s: the ESO
        // removes it, so the final error is ~0.
        let mut law = Ladrc::new(&LadrcParams::preset(), &ctx()).unwrap();
        law.reset(0.0, &AxisReference::default());
        let (_, e) = run(&mut law, 15_000, 2.0);
        assert!(e.abs() < 1e-3, "final error {e}");
        assert!((law.estimates().disturbance - 2.0).abs() < 1e-3);
        // Paper gains give a different response.
        let mut lp = Ladrc::new(
            &LadrcParams {
                use_paper_gains: true,
                ..LadrcParams::preset()
            },
            &ctx(),
        )
        .unwrap();
        lp.reset(0.0, &AxisReference::default());
        let (u_paper, _) = run(&mut lp, 2000, 0.0);
        let mut ld = Ladrc::new(&LadrcParams::preset(), &ctx()).unwrap();
        ld.reset(0.0, &AxisReference::default());
        let (u_def, _) = run(&mut ld, 2000, 0.0);
        assert!(u_paper.iter().zip(&u_def).any(|(a, b)| (a - b).abs() > 0.1));
    }
}
