//! Velocity (and acceleration) estimator for the laws without a disturbance observer.
//!
//! The controller's inputs hold positions only. The SMC, MFTSMC and ADFOC baselines need a
//! velocity, and they get it from this *state* observer of the nominal double integrator
//!
//! ```text
//!   ṗ = v,   v̇ = a,   a = b0·u_applied − g      (g = ctx.gravity: 9.8 m/s² on z, 0 on x, y)
//! ```
//!
//! a second-order Luenberger observer / linear tracking differentiator fed with the measured
//! position y *and* the known acceleration a:
//!
//! ```text
//!   dp̂/dt = v̂ + l1 (y − p̂),   dv̂/dt = a + l2 (y − p̂),   l1 = 2ω, l2 = ω²
//! ```
//!
//! (both observer poles at −ω). There is deliberately **no extended (disturbance) state**:
//! the baselines must not quietly receive the paper's disturbance estimation. The price is a
//! velocity bias under an unmodelled acceleration d: the error obeys
//! `e_v = (s + 2ω)/(s + ω)² · d`, i.e. `2d/ω` for a constant d (0.4 m/s for 8 m/s² at the
//! default ω = 40 rad/s) and `d/ω²` in position. Because the applied control enters the
//! observer, the estimate has no lag with respect to the control itself: for an undisturbed
//! nominal plant the error decays to the small hold error of the discretisation below
//! (v̂ off by ≈ a·h/2, 1 mm/s per 2 m/s² at 1 kHz), whatever the control does.
//!
//! Bandwidth: default ω = [`DEFAULT_OMEGA`] = 40 rad/s — about ten times the position loops'
//! bandwidth (a few rad/s) so its dynamics do not interfere, and low enough that white
//! position noise, whose effect on v̂ grows like ω^{3/2}, is not amplified excessively.
//!
//! # Discretisation
//!
//! Exact zero-order hold of the 2×2 linear system with the inputs (y_k, a_k) held over the
//! sample: `x_{k+1} = Φ x_k + Γ [y_k; a_k]` with, for the double pole (A + ωI)² = 0,
//!
//! ```text
//!   Φ = e^{Ah} = e^{−ωh} [[1 − ωh, h], [−ω²h, 1 + ωh]]
//!   M = ∫₀ʰ e^{Aτ}dτ = [[I0 − ωI1, I1], [−ω²I1, I0 + ωI1]],
//!   I0 = (1 − e^{−ωh})/ω,  I1 = (1 − e^{−ωh}(1 + ωh))/ω²,   Γ = M·[[2ω, 0], [ω², 1]]
//! ```
//!
//! The measured y is held over the sample (that is what makes it a ZOH discretisation); the
//! position actually moves within the sample, so p̂ lags by ≈ v·h/2 and v̂ by ≈ a·h/2 — an
//! O(h) error, i.e. half a sample (0.5 ms) of lag at 1 kHz.
//!
//! # Timing
//!
//! `update(y_k)` first advances the estimate from t_{k−1} to t_k with the inputs held over the
//! last sample (y_{k−1} and the acceleration of the last [`Differentiator::applied`] call),
//! then stores y_k. So after `update(y_k)`, `pos()`/`vel()` are the estimates at t_k (built
//! from samples up to k − 1, as the exact ZOH solution is). The first `update` after `reset`
//! does not advance (it is the same instant as the reset). If `applied` is not called between
//! two updates, the previous acceleration is held.

/// Default observer bandwidth, rad/s.
pub const DEFAULT_OMEGA: f64 = 40.0;

/// Checks the bandwidth (named `name` in the message) and the sample period.
pub fn check_omega(name: &str, omega: f64, dt: f64) -> Result<(), String> {
    if !(omega.is_finite() && omega > 0.0) {
        return Err(format!(
            "Parameter {name} = {omega} is invalid: the velocity-observer bandwidth must be a positive number of rad/s."
        ));
    }
    if !(dt.is_finite() && dt > 0.0) {
        return Err(format!(
            "The sample period dt = {dt} s is invalid: it must be a positive number of seconds."
        ));
    }
    Ok(())
}

/// Second-order state observer of a double integrator with known input (no disturbance state).
#[derive(Debug, Clone, PartialEq)]
pub struct Differentiator {
    omega: f64,
    b0: f64,
    gravity: f64,
    dt: f64,
    phi: [[f64; 2]; 2],
    gamma: [[f64; 2]; 2],
    // Dynamic state.
    p: f64,
    v: f64,
    y: f64,
    a: f64,
    acc: f64,
    primed: bool,
}

fmi2::persist_fields!(Differentiator {
    p,
    v,
    y,
    a,
    acc,
    primed
});

impl Differentiator {
    /// `omega` bandwidth (rad/s), `b0` nominal input gain (1/kg), `gravity` the known
    /// acceleration to counter (m/s², subtracted from b0·u), `dt` the sample period (s).
    /// Panics on a non-positive bandwidth or period (check with [`check_omega`]).
    pub fn new(omega: f64, b0: f64, gravity: f64, dt: f64) -> Self {
        if let Err(msg) = check_omega("omega", omega, dt) {
            panic!("{msg}");
        }
        let x = omega * dt;
        let e = libm::exp(-x);
        let i0 = -libm::expm1(-x) / omega;
        let i1 = (-libm::expm1(-x) - x * e) / (omega * omega);
        let phi = [
            [e * (1.0 - x), e * dt],
            [-omega * omega * dt * e, e * (1.0 + x)],
        ];
        let m = [
            [i0 - omega * i1, i1],
            [-omega * omega * i1, i0 + omega * i1],
        ];
        let (l1, l2) = (2.0 * omega, omega * omega);
        let gamma = [
            [m[0][0] * l1 + m[0][1] * l2, m[0][1]],
            [m[1][0] * l1 + m[1][1] * l2, m[1][1]],
        ];
        let mut d = Self {
            omega,
            b0,
            gravity,
            dt,
            phi,
            gamma,
            p: 0.0,
            v: 0.0,
            y: 0.0,
            a: 0.0,
            acc: 0.0,
            primed: false,
        };
        d.reset(0.0, 0.0);
        d
    }

    /// Starts at position `pos` (m) and velocity `vel` (m/s); the held acceleration is 0
    /// (hover) until the first [`applied`](Self::applied).
    pub fn reset(&mut self, pos: f64, vel: f64) {
        self.p = pos;
        self.v = vel;
        self.y = pos;
        self.a = 0.0;
        self.acc = 0.0;
        self.primed = false;
    }

    /// Takes the measured position at the new sample (see the module docs for the timing).
    /// A non-finite measurement is ignored (the previous one is held).
    pub fn update(&mut self, y_measured: f64) {
        let y_measured = if y_measured.is_finite() {
            y_measured
        } else {
            self.y
        };
        if self.primed {
            let (p, v) = (self.p, self.v);
            let (y, a) = (self.y, self.a);
            self.p = self.phi[0][0] * p
                + self.phi[0][1] * v
                + self.gamma[0][0] * y
                + self.gamma[0][1] * a;
            self.v = self.phi[1][0] * p
                + self.phi[1][1] * v
                + self.gamma[1][0] * y
                + self.gamma[1][1] * a;
            self.acc = (self.v - v) / self.dt;
            if !(self.p.is_finite() && self.v.is_finite() && self.acc.is_finite()) {
                // Overflow (absurd inputs): restart at the measurement rather than spread NaN.
                self.p = if y_measured.is_finite() {
                    y_measured
                } else {
                    0.0
                };
                self.v = 0.0;
                self.acc = 0.0;
            }
        }
        self.y = y_measured;
        self.primed = true;
    }

    /// The virtual control applied over the coming sample (N): the observer's input becomes
    /// `b0·u − g`.
    pub fn applied(&mut self, u: f64) {
        let a = self.b0 * u - self.gravity;
        if a.is_finite() {
            self.a = a;
        }
    }

    /// Estimated position at the current sample, m.
    pub fn pos(&self) -> f64 {
        self.p
    }

    /// Estimated velocity at the current sample, m/s.
    pub fn vel(&self) -> f64 {
        self.v
    }

    /// Estimated acceleration over the last sample, m/s²: the mean of the observer's
    /// `dv̂/dt` over it, `(v̂_k − v̂_{k−1})/h` (0 right after a reset). `a + l2 (y − p̂)` would
    /// be the instantaneous value but carries the hold error of p̂ multiplied by ω².
    pub fn acc(&self) -> f64 {
        self.acc
    }

    pub fn omega(&self) -> f64 {
        self.omega
    }

    pub fn dt(&self) -> f64 {
        self.dt
    }
}

/// Shared by the laws' tests: a toy double integrator, references, disturbances.
#[cfg(test)]
pub(crate) mod testkit {
    use crate::control::law::{Axis, AxisContext, AxisLaw, AxisReference, AxisSensing};
    use fmi2::persist::{StateReader, StateWriter};

    pub const MASS: f64 = 1.2;
    pub const G: f64 = 9.8;
    pub const DT: f64 = 1e-3;

    /// A small deterministic generator (xorshift64*), uniform in [0, 1), for the tests' random
    /// demands.
    pub struct Rng(pub u64);
    impl Rng {
        pub fn next(&mut self) -> f64 {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
        }
        /// Uniform in [a, b).
        pub fn range(&mut self, a: f64, b: f64) -> f64 {
            a + (b - a) * self.next()
        }
    }

    pub fn ctx(axis: Axis) -> AxisContext {
        AxisContext {
            axis,
            dt: DT,
            nominal_gain: 1.0 / MASS,
            gravity: if axis == Axis::Z { G } else { 0.0 },
        }
    }

    /// ẍ = b·u − g + d(t), integrated with RK4 in `SUBSTEPS` substeps, u held over dt.
    #[derive(Debug, Clone, Copy)]
    pub struct Toy {
        pub pos: f64,
        pub vel: f64,
        pub gain: f64,
        pub gravity: f64,
    }

    const SUBSTEPS: usize = 10;

    impl Toy {
        pub fn new(ctx: &AxisContext, pos: f64, vel: f64) -> Self {
            Self {
                pos,
                vel,
                gain: ctx.nominal_gain,
                gravity: ctx.gravity,
            }
        }

        /// What an ideal accelerometer and actuator telemetry report with the force `held` (N)
        /// acting and the disturbance `d` (m/s²): the acceleration and that force.
        pub fn sensing(&self, held: f64, d: f64) -> AxisSensing {
            AxisSensing {
                acc: self.gain * held - self.gravity + d,
                force: held,
                accelerometer: true,
            }
        }

        pub fn step(&mut self, u: f64, t0: f64, dt: f64, d: &dyn Fn(f64) -> f64) {
            let h = dt / SUBSTEPS as f64;
            let acc = |t: f64| self.gain * u - self.gravity + d(t);
            let (mut x, mut v) = (self.pos, self.vel);
            for i in 0..SUBSTEPS {
                let t = t0 + i as f64 * h;
                let (k1x, k1v) = (v, acc(t));
                let (k2x, k2v) = (v + 0.5 * h * k1v, acc(t + 0.5 * h));
                let (k3x, k3v) = (v + 0.5 * h * k2v, acc(t + 0.5 * h));
                let (k4x, k4v) = (v + h * k3v, acc(t + h));
                x += h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
                v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
            }
            self.pos = x;
            self.vel = v;
        }
    }

    /// `offset + amp·sin(w t)` with its derivatives.
    pub fn sine(amp: f64, w: f64, offset: f64) -> impl Fn(f64) -> AxisReference {
        move |t| AxisReference {
            pos: offset + amp * libm::sin(w * t),
            vel: amp * w * libm::cos(w * t),
            acc: -amp * w * w * libm::sin(w * t),
        }
    }

    pub fn constant(pos: f64) -> impl Fn(f64) -> AxisReference {
        move |_| AxisReference {
            pos,
            vel: 0.0,
            acc: 0.0,
        }
    }

    /// Uniform in [−1, 1] from an integer (splitmix64).
    fn noise(k: u64) -> f64 {
        let mut z = k.wrapping_add(0x9E37_79B9_7F4A_7C15);
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }

    /// Bounded test disturbance, m/s²: payload-like sinusoids (peak 3.1) plus a "wind" of
    /// uniform noise in ±2 held for 20 ms. |d| ≤ 5.1 < the SMC's η = 8.
    pub fn disturbance(t: f64) -> f64 {
        1.6 * libm::sin(0.5 * t)
            + 1.5 * libm::cos(0.7 * t)
            + 2.0 * noise(libm::floor(t / 0.02) as u64)
    }

    pub const DISTURBANCE_BOUND: f64 = 5.1;

    pub fn no_disturbance(_t: f64) -> f64 {
        0.0
    }

    #[allow(dead_code)]
    #[derive(Debug, Clone, Copy)]
    pub struct Sample {
        pub t: f64,
        pub pos: f64,
        pub vel: f64,
        pub reference: AxisReference,
        pub u: f64,
    }

    impl Sample {
        pub fn error(&self) -> f64 {
            self.pos - self.reference.pos
        }
    }

    /// Closed loop: reset at (x0, v0), then `t_end/dt` samples. Calls `each` after every
    /// `update` (before the plant step) and asserts a finite control.
    #[allow(clippy::too_many_arguments)]
    pub fn simulate(
        law: &mut dyn AxisLaw,
        ctx: &AxisContext,
        x0: f64,
        v0: f64,
        reference: &dyn Fn(f64) -> AxisReference,
        d: &dyn Fn(f64) -> f64,
        t_end: f64,
        mut each: impl FnMut(&Sample, &dyn AxisLaw),
    ) -> Vec<Sample> {
        let mut toy = Toy::new(ctx, x0, v0);
        law.reset(x0, &reference(0.0));
        let n = libm::round(t_end / ctx.dt) as usize;
        let mut out = Vec::with_capacity(n);
        // The force the toy's actuator holds (instant: the last command; hover before the first).
        let mut held = ctx.gravity / ctx.nominal_gain;
        for k in 0..n {
            let t = k as f64 * ctx.dt;
            let r = reference(t);
            law.sense(&toy.sensing(held, d(t)));
            let u = law.update(toy.pos, &r);
            held = u;
            assert!(u.is_finite(), "non-finite control {u} at t = {t}");
            law.applied(u);
            let s = Sample {
                t,
                pos: toy.pos,
                vel: toy.vel,
                reference: r,
                u,
            };
            each(&s, law);
            out.push(s);
            toy.step(u, t, ctx.dt, d);
        }
        out
    }

    /// The sine-tracking experiment every law's test runs: reference 1 + 2 sin(0.5 t) for 30 s
    /// from (1 m, 1 m/s), once undisturbed with `clean` and once under [`disturbance`] with
    /// `disturbed` (`each` sees its samples). Returns the undisturbed RMSE after 5 s and the
    /// disturbed samples.
    pub fn sine_tracking(
        clean: &mut dyn AxisLaw,
        disturbed: &mut dyn AxisLaw,
        ctx: &AxisContext,
        each: impl FnMut(&Sample, &dyn AxisLaw),
    ) -> (f64, Vec<Sample>) {
        let reference = sine(2.0, 0.5, 1.0);
        let undisturbed = simulate(
            clean,
            ctx,
            1.0,
            1.0,
            &reference,
            &no_disturbance,
            30.0,
            |_, _| {},
        );
        let dist = simulate(
            disturbed,
            ctx,
            1.0,
            1.0,
            &reference,
            &disturbance,
            30.0,
            each,
        );
        (rmse(&undisturbed, 5.0), dist)
    }

    pub fn rmse(samples: &[Sample], t_from: f64) -> f64 {
        let e: Vec<f64> = samples
            .iter()
            .filter(|s| s.t >= t_from)
            .map(|s| s.error())
            .collect();
        (e.iter().map(|x| x * x).sum::<f64>() / e.len() as f64).sqrt()
    }

    pub fn max_abs_error(samples: &[Sample], t_from: f64) -> f64 {
        samples
            .iter()
            .filter(|s| s.t >= t_from)
            .map(|s| s.error().abs())
            .fold(0.0, f64::max)
    }

    /// Runs `a` for `n1` samples, saves, runs `n2` more, loads the save into `fresh`, runs
    /// `fresh` for `n2`: the outputs must be bit-identical. Truncated data must be refused.
    pub fn persist_round_trip(a: &mut dyn AxisLaw, fresh: &mut dyn AxisLaw, ctx: &AxisContext) {
        let reference = sine(1.0, 1.0, 0.5);
        let d = disturbance;
        let mut toy = Toy::new(ctx, 0.2, 0.0);
        a.reset(0.2, &reference(0.0));
        let step = |law: &mut dyn AxisLaw, toy: &mut Toy, k: usize| -> f64 {
            let t = k as f64 * ctx.dt;
            let u = law.update(toy.pos, &reference(t));
            law.applied(u * 0.97);
            toy.step(u, t, ctx.dt, &d);
            u
        };
        for k in 0..1500 {
            step(a, &mut toy, k);
        }
        let mut w = StateWriter::new();
        a.save(&mut w);
        let bytes = w.into_bytes();
        let toy_at_save = toy;
        let first: Vec<u64> = (1500..2500)
            .map(|k| step(a, &mut toy, k).to_bits())
            .collect();
        let est_a = a.estimates();
        let mut r = StateReader::new(&bytes);
        fresh.load(&mut r).expect("load");
        r.finish().expect("no trailing bytes");
        let mut toy = toy_at_save;
        let second: Vec<u64> = (1500..2500)
            .map(|k| step(fresh, &mut toy, k).to_bits())
            .collect();
        assert_eq!(first, second, "continuation after load differs");
        assert_eq!(est_a, fresh.estimates());
        // The boxed clone continues identically as well.
        let mut c = fresh.clone_box();
        let u1 = fresh.update(0.3, &reference(2.5));
        let u2 = c.update(0.3, &reference(2.5));
        assert_eq!(u1.to_bits(), u2.to_bits());
        for n in [0, 1, bytes.len() / 2, bytes.len() - 1] {
            let mut probe = fresh.clone_box();
            assert!(
                probe.load(&mut StateReader::new(&bytes[..n])).is_err(),
                "truncation to {n} of {} bytes accepted",
                bytes.len()
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::testkit::*;
    use super::*;
    use crate::control::law::Axis;
    use fmi2::persist::{Persist, StateReader, StateWriter};

    /// e^{Ah} and ∫e^{Aτ}dτ·B by a long Taylor series of the augmented matrix.
    fn zoh_series(omega: f64, h: f64) -> ([[f64; 2]; 2], [[f64; 2]; 2]) {
        // Augmented 4×4: [[A, B], [0, 0]].
        let a = [
            [-2.0 * omega, 1.0, 2.0 * omega, 0.0],
            [-omega * omega, 0.0, omega * omega, 1.0],
            [0.0; 4],
            [0.0; 4],
        ];
        let mut sum = [[0.0; 4]; 4];
        let mut term = [[0.0; 4]; 4];
        for i in 0..4 {
            sum[i][i] = 1.0;
            term[i][i] = 1.0;
        }
        for n in 1..40 {
            let mut next = [[0.0; 4]; 4];
            for i in 0..4 {
                for j in 0..4 {
                    for k in 0..4 {
                        next[i][j] += term[i][k] * a[k][j] * h / n as f64;
                    }
                }
            }
            term = next;
            for i in 0..4 {
                for j in 0..4 {
                    sum[i][j] += term[i][j];
                }
            }
        }
        (
            [[sum[0][0], sum[0][1]], [sum[1][0], sum[1][1]]],
            [[sum[0][2], sum[0][3]], [sum[1][2], sum[1][3]]],
        )
    }

    #[test]
    fn closed_form_discretisation_matches_the_matrix_exponential() {
        for &(omega, h) in &[(40.0, 1e-3), (5.0, 0.01), (200.0, 1e-3)] {
            let d = Differentiator::new(omega, 1.0, 0.0, h);
            let (phi, gamma) = zoh_series(omega, h);
            for i in 0..2 {
                for j in 0..2 {
                    let tol = 1e-13 * (1.0 + phi[i][j].abs());
                    assert!((d.phi[i][j] - phi[i][j]).abs() < tol, "Φ[{i}][{j}]");
                    let tol = 1e-12 * (1.0 + gamma[i][j].abs());
                    assert!((d.gamma[i][j] - gamma[i][j]).abs() < tol, "Γ[{i}][{j}]");
                }
            }
        }
    }

    /// On the exact nominal plant (u known, no disturbance) the estimate converges to the true
    /// state from a wrong start, and the constant-disturbance velocity bias is 2d/ω.
    #[test]
    fn tracks_the_nominal_plant_and_shows_the_documented_bias() {
        let c = ctx(Axis::Z);
        let mut d = Differentiator::new(DEFAULT_OMEGA, c.nominal_gain, c.gravity, c.dt);
        let mut toy = Toy::new(&c, 1.0, 0.5);
        d.reset(0.0, 0.0);
        let mut worst_late = 0.0_f64;
        for k in 0..2000 {
            let t = k as f64 * c.dt;
            d.update(toy.pos);
            if t > 0.7 {
                // Only the O(h) hold error ≈ a·h/2, filtered by the observer, remains
                // (|a| ≤ 2 m/s² here, so ≈ 1e-3 m/s; measured 1.17e-3).
                worst_late = worst_late.max((d.vel() - toy.vel).abs());
            }
            let u = (c.gravity + 2.0 * libm::sin(3.0 * t)) / c.nominal_gain;
            d.applied(u);
            toy.step(u, t, c.dt, &no_disturbance);
        }
        assert!(
            worst_late < 0.75 * 2.0 * c.dt,
            "velocity error {worst_late}"
        );
        // Over the last sample the applied acceleration was 2 sin(3·1.998).
        let acc_err = (d.acc() - 2.0 * libm::sin(3.0 * 1.998f64)).abs();
        assert!(acc_err < 1e-2, "acceleration error {acc_err}");

        // Constant unmodelled acceleration: bias 2d/ω in velocity, d/ω² in position.
        let dist = 4.0;
        let mut d = Differentiator::new(DEFAULT_OMEGA, c.nominal_gain, c.gravity, c.dt);
        let mut toy = Toy::new(&c, 0.0, 0.0);
        d.reset(0.0, 0.0);
        let mut bias = 0.0;
        for k in 0..3000 {
            d.update(toy.pos);
            bias = toy.vel - d.vel();
            let u = c.gravity / c.nominal_gain;
            d.applied(u);
            toy.step(u, k as f64 * c.dt, c.dt, &|_| dist);
        }
        let expected = 2.0 * dist / DEFAULT_OMEGA;
        assert!(
            (bias - expected).abs() < 0.02 * expected,
            "bias {bias}, expected {expected}"
        );
    }

    #[test]
    fn constant_position_is_a_fixed_point_and_reset_is_exact() {
        let mut d = Differentiator::new(40.0, 1.0 / 1.2, 9.8, 1e-3);
        d.reset(3.0, 0.0);
        d.applied(9.8 * 1.2);
        for _ in 0..100 {
            d.update(3.0);
            assert!((d.pos() - 3.0).abs() < 1e-12 && d.vel().abs() < 1e-12);
        }
        d.reset(-1.0, 2.0);
        d.update(-1.0);
        assert_eq!((d.pos(), d.vel()), (-1.0, 2.0));
    }

    #[test]
    fn persist_round_trip_is_bit_exact() {
        let c = ctx(Axis::X);
        let mut a = Differentiator::new(40.0, c.nominal_gain, c.gravity, c.dt);
        a.reset(0.1, 0.0);
        let input = |k: usize| libm::sin((k as f64) * 0.01);
        for k in 0..500 {
            a.update(input(k));
            a.applied(input(k) * 3.0);
        }
        let mut w = StateWriter::new();
        a.save(&mut w);
        let bytes = w.into_bytes();
        let run = |d: &mut Differentiator| -> Vec<u64> {
            (500..900)
                .flat_map(|k| {
                    d.update(input(k));
                    d.applied(input(k) * 3.0);
                    [d.pos().to_bits(), d.vel().to_bits()]
                })
                .collect()
        };
        let first = run(&mut a);
        let mut b = Differentiator::new(40.0, c.nominal_gain, c.gravity, c.dt);
        let mut r = StateReader::new(&bytes);
        b.load(&mut r).unwrap();
        r.finish().unwrap();
        assert_eq!(first, run(&mut b));
        for n in 0..bytes.len() {
            let mut probe = b.clone();
            assert!(probe.load(&mut StateReader::new(&bytes[..n])).is_err());
        }
    }

    #[test]
    fn rejects_bad_bandwidth_by_name() {
        let e = check_omega("smc_observer_omega", -3.0, 1e-3).unwrap_err();
        assert!(
            e.starts_with("Parameter smc_observer_omega = -3 is invalid"),
            "{e}"
        );
        assert!(check_omega("x", 40.0, 0.0).is_err());
        assert!(check_omega("x", f64::INFINITY, 1e-3).is_err());
    }
}
