//! Caps a position law's bandwidth below a slow attitude loop by flying the law in scaled time.
//!
//! Every law's committed gains were tuned behind one attitude loop: the cascaded angle → rate
//! loop of the paper's vehicle, whose rate crossover is [`TUNED_RATE_CROSSOVER`] (20 ms rotors,
//! 1 ms sample: `ω_c = 0.6/τ = 30 rad/s`, [`super::cascade::CascadeParams::derived`]). The
//! position loop's crossover and margins are what that tuning found against that loop. Behind
//! a slower attitude loop (slow motors, a slow sample rate) the same gains ask the tilt to move
//! faster than it can, and the position loop loses its margin (72 ms rotors: 5–25° left).
//!
//! The cap is a change of time variable, identical for every law. With `τ = s t`, `0 < s ≤ 1`,
//! the axis `ẍ = G u − g + d` reads `x'' = G (u/s²) − g/s² + d/s²` in τ (a prime is d/dτ). The
//! law is built for that system — sample period `s T`, gravity `g/s²` — and fed `x`, `ẋ_d/s`,
//! `ẍ_d/s²`; its output `u'` is applied as `u = s² u'`, and the applied control goes back as
//! `u_applied/s²`. For a linear law the closed loop in τ is then exactly the law's own closed
//! loop, so in t every pole, crossover and filter of the law is `s` times slower and its margins
//! are the tuned ones (nonlinear terms with absolute units: below).
//! With `s = ω_c/TUNED_RATE_CROSSOVER` the attitude loop is slowed in the same ratio (its
//! derived gains are proportional to `ω_c`), so the ratio of the position loop's bandwidth to the
//! attitude loop's stays the tuned one. `s` is never above 1: a faster attitude loop does not
//! speed the position laws up.
//!
//! `s = 1` builds the laws unwrapped (bit for bit the unscaled law), and 1 is the default. The
//! change of time is exact for a linear law; the nonlinear terms that carry absolute units —
//! MFTSMC's clamp on the velocity error (m/s), eso_rbf's RBF centres (m, m/s) and its
//! normalisation force (N) — keep their values in τ, so a scaled law is a different law there.
//! Flown on the Crazyflie (72 ms rotors, `scripts/fly compare --vehicle crazyflie2`): at the
//! derived `s = 0.278` (10 seeds) eso_rbf loses 18 and MFTSMC all 30 of their case1/2/3_realistic
//! flights, and at `s = 0.5` (5 seeds of case1/2_realistic) MFTSMC loses all 10, where `s = 1`
//! loses none of either, although `s = 1` leaves smc, adfoc and pid less
//! than 30° of linear phase margin there. So the cap is the user's choice (0: derived).

use super::law::{AxisContext, AxisEstimates, AxisLaw, AxisReference, AxisSensing};
use fmi2::persist::{Persist, StateError, StateReader, StateWriter};

/// The rate-loop crossover of the attitude loop behind which every law's committed gains were
/// tuned, rad/s: the paper vehicle's derived `0.6/τ` for τ = 20 ms.
pub const TUNED_RATE_CROSSOVER: f64 = 30.0;

/// The derived time scale for a rate-loop crossover `rate_crossover` (rad/s):
/// `min(1, rate_crossover/TUNED_RATE_CROSSOVER)`.
pub fn derived_scale(rate_crossover: f64) -> f64 {
    (rate_crossover / TUNED_RATE_CROSSOVER).min(1.0)
}

/// The context a law is built with to be flown at time scale `s`: sample period `s T` (the law's
/// time τ = s t advances `s T` per sample) and gravity `g/s²`; the nominal input gain is
/// unchanged (`u' = u/s²` carries the factor).
pub fn scaled_context(ctx: &AxisContext, s: f64) -> AxisContext {
    AxisContext {
        dt: s * ctx.dt,
        gravity: ctx.gravity / (s * s),
        ..*ctx
    }
}

/// A law built for [`scaled_context`]`(ctx, scale)`, flown in real time.
#[derive(Debug)]
pub struct TimeScaled {
    inner: Box<dyn AxisLaw>,
    /// The time scale s (dimensionless, 0 < s < 1).
    scale: f64,
}

impl TimeScaled {
    pub fn new(inner: Box<dyn AxisLaw>, scale: f64) -> Self {
        TimeScaled { inner, scale }
    }

    /// The reference in the law's time: `ẋ_d/s`, `ẍ_d/s²`.
    fn scaled(&self, r: &AxisReference) -> AxisReference {
        AxisReference {
            pos: r.pos,
            vel: r.vel / self.scale,
            acc: r.acc / (self.scale * self.scale),
        }
    }
}

impl Persist for TimeScaled {
    fn save(&self, w: &mut StateWriter) {
        self.inner.save(w)
    }
    fn load(&mut self, r: &mut StateReader<'_>) -> Result<(), StateError> {
        self.inner.load(r)
    }
}

impl AxisLaw for TimeScaled {
    fn reset(&mut self, pos: f64, reference: &AxisReference) {
        let r = self.scaled(reference);
        self.inner.reset(pos, &r)
    }

    fn update(&mut self, pos: f64, reference: &AxisReference) -> f64 {
        let r = self.scaled(reference);
        self.scale * self.scale * self.inner.update(pos, &r)
    }

    fn applied(&mut self, u_applied: f64) {
        self.inner.applied(u_applied / (self.scale * self.scale))
    }

    fn senses(&self) -> bool {
        self.inner.senses()
    }

    /// The sensing in the law's time: acceleration and force `/s²`, like the control.
    fn sense(&mut self, sensing: &AxisSensing) {
        let s2 = self.scale * self.scale;
        self.inner.sense(&AxisSensing {
            acc: sensing.acc / s2,
            force: sensing.force / s2,
            accelerometer: sensing.accelerometer,
        })
    }

    /// The law's estimates in real time: velocity `s v'`, disturbance `s² d'`.
    fn estimates(&self) -> AxisEstimates {
        let e = self.inner.estimates();
        let s2 = self.scale * self.scale;
        AxisEstimates {
            vel: self.scale * e.vel,
            disturbance: s2 * e.disturbance,
            switching_gain: s2 * e.switching_gain,
            ..e
        }
    }

    fn clone_box(&self) -> Box<dyn AxisLaw> {
        Box::new(TimeScaled {
            inner: self.inner.clone_box(),
            scale: self.scale,
        })
    }

    fn take_notice(&mut self) -> Option<String> {
        self.inner.take_notice()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::differentiator::testkit::{ctx, Toy};
    use crate::control::ladrc::{Ladrc, LadrcParams};
    use crate::control::law::Axis;

    /// The wrapped law on the real axis and the plain law on the axis written in τ = s t
    /// (gravity g/s², sample s T) are the same flight: equal positions sample for sample, the
    /// control scaled by s², the velocity estimate by s.
    #[test]
    fn a_scaled_law_flies_its_own_closed_loop_in_slow_motion() {
        let s = 0.5;
        let c = ctx(Axis::Z);
        let slow_ctx = scaled_context(&c, s);
        let p = LadrcParams::default();
        let mut wrapped = TimeScaled::new(Box::new(Ladrc::new(&p, &slow_ctx).unwrap()), s);
        let mut plain = Ladrc::new(&p, &slow_ctx).unwrap();
        let reference = |t: f64| AxisReference {
            pos: 1.0 + libm::sin(0.5 * t),
            vel: 0.5 * libm::cos(0.5 * t),
            acc: -0.25 * libm::sin(0.5 * t),
        };
        let in_tau = |r: AxisReference| AxisReference {
            vel: r.vel / s,
            acc: r.acc / (s * s),
            ..r
        };
        let mut real = Toy::new(&c, 0.0, 0.0);
        let mut slow = Toy::new(&slow_ctx, 0.0, 0.0);
        wrapped.reset(real.pos, &reference(0.0));
        plain.reset(slow.pos, &in_tau(reference(0.0)));
        let none = |_: f64| 0.0;
        let mut worst = 0.0f64;
        for k in 0..4000 {
            let t = k as f64 * c.dt;
            let u = wrapped.update(real.pos, &reference(t));
            wrapped.applied(u);
            real.step(u, t, c.dt, &none);
            let us = plain.update(slow.pos, &in_tau(reference(t)));
            plain.applied(us);
            slow.step(us, s * t, s * c.dt, &none);
            assert!(
                (u - s * s * us).abs() <= 1e-9 * (1.0 + u.abs()),
                "{k}: {u} {us}"
            );
            worst = worst.max((real.pos - slow.pos).abs());
        }
        assert!(worst < 1e-9, "{worst}");
        let (we, pe) = (wrapped.estimates(), plain.estimates());
        assert!((we.vel - s * pe.vel).abs() < 1e-9, "{we:?} {pe:?}");
        // The flight tracked: the reference is followed, slowly but stably.
        assert!((real.pos - reference(4.0).pos).abs() < 0.05, "{}", real.pos);
    }

    #[test]
    fn the_derived_scale_is_capped_at_one() {
        assert_eq!(derived_scale(30.0), 1.0);
        assert_eq!(derived_scale(60.0), 1.0);
        assert_eq!(derived_scale(15.0), 0.5);
    }

    /// A scaled law that reads the sensors gets them in its own time: INDI at s = 0.5 still
    /// measures and cancels a constant 3 m/s² disturbance (as its PD alone it would keep
    /// d/k_p).
    #[test]
    fn a_scaled_law_gets_the_sensing_in_its_own_time() {
        use crate::control::differentiator::testkit::{constant, simulate};
        use crate::control::indi::{Indi, IndiParams};
        let c = ctx(Axis::X);
        let scale = 0.5;
        let inner = Indi::new(&IndiParams::preset(), &scaled_context(&c, scale)).unwrap();
        let mut l = TimeScaled::new(Box::new(inner), scale);
        assert!(l.senses());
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
        let e = out.last().unwrap().error();
        assert!(e.abs() < 1e-3, "{e}");
    }
}
