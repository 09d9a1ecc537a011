//! The reference filter for `trajectory = external`: from a position-only reference to a smooth
//! position, velocity and acceleration.
//!
//! Every position law uses the reference velocity and acceleration (the error derivative
//! `ẋ_d − v̂` and the feed-forward `ẍ_d` of eq. 21). An importer that connects only `x_ref`,
//! `y_ref`, `z_ref` leaves them at 0, and the laws then brake against every motion of the
//! reference: on a circle of radius 2 m at 0.5 rad/s (1 m/s) the tracking error is about a metre
//! (1.29 m eso_rbf, 0.85 m ladrc, measured through fmpy on the plant FMU). With
//! `reference_filter = third_order` the controller derives them itself.
//!
//! # The filter: a type-3 tracking loop (the ESO's own structure)
//!
//! Per axis, with the position input `r` (m):
//!
//! ```text
//! ż1 = z2 + 3ω (r − z1)          z1: position (m)
//! ż2 = z3 + 3ω² (r − z1)         z2: velocity (m/s)
//! ż3 =      ω³ (r − z1)          z3: acceleration (m/s²)
//! ```
//!
//! the observer of eq. (4) with no input (`b0 = 0`) and all three poles at `−ω`
//! (`ω = reference_filter_bandwidth`). The position error `E = r − z1 = s³/(s + ω)³ · r` has
//! three zeros at s = 0: a reference moving at constant acceleration is followed with **no
//! steady lag** in position, velocity or acceleration (a chain of low-pass filters lags a ramp
//! by the sum of its time constants). What remains is proportional to the jerk `r⃛`: the
//! velocity error is `(s + 3ω)·E ≈ 3 r⃛/ω²` and the acceleration error `(s² + 3ωs + 3ω²)·E ≈
//! 3 r⃛/ω`. On a lemniscate `x = 2 sin(0.75 t)`, `y = sin(1.5 t)`, `z = 1 + 0.3 sin(1.5 t)` m (jerk
//! up to 3.4 m/s³ on y) and the default ω = 30 rad/s: 0.34 m/s² of the 2.25 m/s² and 11 mm/s.
//!
//! Measured on that lemniscate through fmpy on the plant FMU with real rotors (20 ms, 0–8 N) and
//! sensor noise (seed 1), every law at its defaults, RMSE per axis over 10–30 s (the test
//! `test_external_reference.py` flies it): at ω = 30 rad/s the worst is eso_rbf's y, 0.033 m
//! (ladrc 0.032, mftsmc 0.016, pid 0.015, adfoc 0.012, smc 0.011 m; x and z below 0.011 m); at
//! ω = 10 rad/s eso_rbf's y is 0.107 m and ladrc's 0.099 m: the acceleration lag, `3 r⃛/ω`,
//! is then 1 m/s². On the 2 m circle at 0.5 rad/s with ideal rotors, maximum position error
//! over 10–30 s (eso_rbf / ladrc, the published gains): `none` with positions only 1.29 /
//! 0.85 m; `none` with the exact velocity and acceleration connected 0.0017 / 0.0030 m;
//! `third_order` at ω = 2, 5, 10, 20, 40 rad/s: 0.27 / 0.24, 0.052 / 0.058, 0.019 / 0.024,
//! 0.0083 / 0.0115, 0.0035 / 0.0056 m.
//!
//! The price of type 3 is the response to a *step*: z1 overshoots by 20.6 % (at t = 1.27/ω), the
//! velocity peaks at 0.80·ω and the acceleration at 0.23·ω² per metre of step (ω = 30: 24 m/s
//! and 207 m/s², far beyond the allocation's tilt and thrust limits, which then shape the flight).
//! Measured with eso_rbf on the plant FMU (a 1 m step at hover, maximum overshoot and time to
//! stay within 5 %): in z 0 % / 1.7 s at ω = 10 (44 % / 1.5 s at ω = 5, where nothing saturates;
//! 0 % / 2.3 s with `none`); in x, where the law's slow pole dominates, 0 % / 4.4 s (4.0 s with
//! `none`). An importer that sends steps or waypoints shapes the reference itself or sets
//! `reference_filter = none`.
//!
//! # Discretisation
//!
//! Exact: `Φ = e^{A h}` (nalgebra's exponential, as for the ESO) with the input held over each
//! sample at the mean of its two end values, `r̄ = (r_{k−1} + r_k)/2`. The mean of the two ends
//! is the mean of a ramp over the sample, so a ramp is followed at the sample instants with a
//! lag of only `ω h²/4` (the held input's sawtooth through the loop; 2.5 µs at 1 kHz and
//! ω = 10 rad/s), where a zero-order hold of `r_{k−1}` would lag by half a sample, `h/2`. The update is
//! written in the deviation from the equilibrium `(r̄, 0, 0)`,
//!
//! ```text
//! z_k = (r̄, 0, 0) + Φ · (z_{k−1} − (r̄, 0, 0)),
//! ```
//!
//! algebraically the same as `Φ z + Γ r̄`, but a constant reference then stays *exactly* the
//! reference (`Φ · 0 = 0`) instead of drifting by rounding. The loop is stable for every `ω·h`
//! (the eigenvalues of Φ are `e^{−ωh}`).
//!
//! # Timing
//!
//! [`AxisTracker::reset`] starts at the first reference position with zero velocity and
//! acceleration; the first [`AxisTracker::update`] after it is the same instant and does not
//! advance. Each later `update(r_k)` advances from `t_{k−1}` to `t_k` and returns the estimate at
//! `t_k`.
//!
//! Yaw is not filtered: `psi_ref` goes through the attitude command filter like every desired
//! angle (its rates come from there).

use super::eso::Eso;
use super::law::{require, AxisReference};
use fmi2::persist_fields;

fmi2::enumeration! {
    /// How the external reference inputs become the reference the laws follow (an FMI
    /// enumeration, 1-based). Only `trajectory = external` uses it.
    #[derive(Default)]
    ReferenceFilter, "reference_filter", "ReferenceFilter", "How the external reference inputs become the reference (trajectory = external only)." {
        /// The inputs as given: position, velocity and acceleration.
        None = 1, "none", "The inputs x_ref..az_ref as given (connect the velocities and accelerations, or they are taken as 0).";
        /// Positions only: velocity and acceleration derived by the type-3 tracking loop.
        #[default]
        ThirdOrder = 2, "third_order", "Positions x_ref, y_ref, z_ref through a type-3 tracking loop (poles at -reference_filter_bandwidth) that derives velocity and acceleration; vx_ref..az_ref are ignored.";
    }
}

/// Checks the bandwidth (rad/s): finite and positive.
pub fn check_bandwidth(omega: f64) -> Result<(), String> {
    require(
        omega.is_finite() && omega > 0.0,
        "reference_filter_bandwidth",
        omega,
        "the reference filter's bandwidth must be a positive number of rad/s.",
    )
}

/// The tracking loop of one axis (see the module documentation).
#[derive(Debug, Clone, PartialEq)]
pub struct AxisTracker {
    /// `Φ = e^{A h}`, row-major.
    phi: [[f64; 3]; 3],
    /// `[z1 (m), z2 (m/s), z3 (m/s²)]` at the current sample.
    z: [f64; 3],
    /// The position input of the last update (m).
    r_prev: f64,
    /// False right after a reset: the next update is the reset's instant.
    primed: bool,
}

persist_fields!(AxisTracker { z, r_prev, primed });

impl AxisTracker {
    /// A loop with all three poles at `−omega` (rad/s, > 0) sampled every `dt` (s, > 0), at rest
    /// at 0. Panics on a non-positive `omega` or `dt` (the parameter check refuses them first).
    pub fn new(omega: f64, dt: f64) -> Self {
        assert!(
            omega.is_finite() && omega > 0.0 && dt.is_finite() && dt > 0.0,
            "reference filter: omega = {omega} rad/s and dt = {dt} s must be positive"
        );
        let (a, _) = Eso::continuous_matrices(omega, 0.0);
        let e = super::expm::expm(&(a * dt));
        AxisTracker {
            phi: std::array::from_fn(|i| std::array::from_fn(|j| e[(i, j)])),
            z: [0.0; 3],
            r_prev: 0.0,
            primed: false,
        }
    }

    /// Starts at position `pos` (m) with zero velocity and acceleration.
    pub fn reset(&mut self, pos: f64) {
        self.z = [pos, 0.0, 0.0];
        self.r_prev = pos;
        self.primed = false;
    }

    /// Takes the position input at the new sample and returns the reference at that sample
    /// (see the module documentation for the timing).
    pub fn update(&mut self, r: f64) -> AxisReference {
        if self.primed {
            // The mean of the two ends, without overflow for huge inputs.
            let r_mean = 0.5 * self.r_prev + 0.5 * r;
            let d = [self.z[0] - r_mean, self.z[1], self.z[2]];
            let p = &self.phi;
            let next: [f64; 3] =
                std::array::from_fn(|i| p[i][0] * d[0] + p[i][1] * d[1] + p[i][2] * d[2]);
            self.z = [r_mean + next[0], next[1], next[2]];
            if !self.z.iter().all(|v| v.is_finite()) {
                // Overflow from absurd inputs: restart at the input rather than spread NaN.
                self.z = [if r.is_finite() { r } else { 0.0 }, 0.0, 0.0];
            }
        }
        self.r_prev = r;
        self.primed = true;
        self.reference()
    }

    /// The current reference: position (m), velocity (m/s), acceleration (m/s²).
    pub fn reference(&self) -> AxisReference {
        AxisReference {
            pos: self.z[0],
            vel: self.z[1],
            acc: self.z[2],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DT: f64 = 1e-3;

    #[test]
    fn items_and_default() {
        assert_eq!(ReferenceFilter::default(), ReferenceFilter::ThirdOrder);
        assert_eq!(
            ReferenceFilter::from_name("none"),
            Some(ReferenceFilter::None)
        );
        assert_eq!(ReferenceFilter::ThirdOrder.index(), 2);
        assert!(check_bandwidth(5.0).is_ok());
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let e = check_bandwidth(bad).unwrap_err();
            assert!(e.contains("reference_filter_bandwidth = "), "{e}");
        }
    }

    /// A constant reference stays exactly the reference, bit for bit.
    #[test]
    fn a_constant_reference_is_exact() {
        let mut f = AxisTracker::new(5.0, DT);
        f.reset(1.234_567);
        for _ in 0..10_000 {
            let r = f.update(1.234_567);
            assert_eq!((r.pos, r.vel, r.acc), (1.234_567, 0.0, 0.0));
        }
    }

    /// Type 3: constant-acceleration motion is followed with no steady lag in position,
    /// velocity or acceleration (after the start transient from rest); what is left is the
    /// sawtooth of the held input: a lag of ω h²/4 in time, so errors of ω v h²/4, ω² v h²/4 and
    /// about ω³ v h²/4 (v the velocity, up to 14.5 m/s here).
    #[test]
    fn constant_acceleration_is_followed_without_lag() {
        let omega = 5.0;
        let (p0, v0, a0) = (0.3, -1.5, 2.0);
        let traj = |t: f64| (p0 + v0 * t + 0.5 * a0 * t * t, v0 + a0 * t, a0);
        let mut f = AxisTracker::new(omega, DT);
        f.reset(p0);
        let mut worst = [0.0f64; 3];
        let mut v_max = 0.0f64;
        for k in 0..8_000 {
            let t = k as f64 * DT;
            let r = f.update(traj(t).0);
            if t >= 6.0 {
                let (p, v, a) = traj(t);
                v_max = v_max.max(v.abs());
                worst[0] = worst[0].max((r.pos - p).abs());
                worst[1] = worst[1].max((r.vel - v).abs());
                worst[2] = worst[2].max((r.acc - a).abs());
            }
        }
        // Measured: 1.8e-5 m, 9.1e-5 m/s, 1.5e-4 m/s².
        let lag = omega * DT * DT / 4.0;
        assert!(
            worst[0] < 1.05 * v_max * lag
                && worst[1] < 1.05 * omega * v_max * lag
                && worst[2] < omega * omega * v_max * lag,
            "{worst:?}"
        );
        // A zero-order hold of the previous input would lag by v·h/2 = 7 mm here.
        assert!(worst[0] < 0.01 * v_max * DT / 2.0);
    }

    /// The 2 m circle at 0.5 rad/s: the errors of the module documentation, |E|, |jν + 3ω|·|E|
    /// and |3ω² − ν² + 3jων|·|E| with |E| = A (ν/√(ν² + ω²))³, within a few per cent.
    #[test]
    fn a_circle_is_followed_as_the_transfer_functions_say() {
        let (radius, nu) = (2.0, 0.5);
        // (At higher bandwidths the hold's lag ω h²/4, above, is no longer negligible beside |E|.)
        for omega in [5.0, 10.0] {
            let mut f = AxisTracker::new(omega, DT);
            f.reset(radius);
            let mut worst = [0.0f64; 3];
            for k in 0..30_000 {
                let t = k as f64 * DT;
                let r = f.update(radius * libm::cos(nu * t));
                if t >= 10.0 {
                    let (s, c) = libm::sincos(nu * t);
                    worst[0] = worst[0].max((r.pos - radius * c).abs());
                    worst[1] = worst[1].max((r.vel + radius * nu * s).abs());
                    worst[2] = worst[2].max((r.acc + radius * nu * nu * c).abs());
                }
            }
            let e = radius * (nu / libm::hypot(nu, omega)).powi(3);
            let expected = [
                e,
                e * libm::hypot(nu, 3.0 * omega),
                e * libm::hypot(3.0 * omega * omega - nu * nu, 3.0 * omega * nu),
            ];
            for i in 0..3 {
                let ratio = worst[i] / expected[i];
                assert!(
                    (0.97..1.03).contains(&ratio),
                    "omega {omega}: error {i} is {} against {}",
                    worst[i],
                    expected[i]
                );
            }
        }
    }

    /// The step response of the module documentation: overshoot 20.6 % at 1.27/ω, peak velocity
    /// 0.80·ω and peak acceleration 0.23·ω² per metre, settling to the step.
    #[test]
    fn step_response_figures() {
        let omega = 5.0;
        let mut f = AxisTracker::new(omega, DT);
        f.reset(0.0);
        let (mut peak, mut t_peak, mut v_max, mut a_max) = (0.0f64, 0.0, 0.0f64, 0.0f64);
        let mut last = AxisReference::default();
        for k in 0..10_000 {
            let r = f.update(if k == 0 { 0.0 } else { 1.0 });
            if r.pos > peak {
                peak = r.pos;
                t_peak = k as f64 * DT;
            }
            v_max = v_max.max(r.vel);
            a_max = a_max.max(r.acc);
            last = r;
        }
        assert!((peak - 1.206).abs() < 2e-3, "overshoot {peak}");
        assert!((t_peak * omega - 1.27).abs() < 0.02, "peak at {t_peak} s");
        assert!((v_max / omega - 0.80).abs() < 0.01, "peak velocity {v_max}");
        assert!(
            (a_max / (omega * omega) - 0.23).abs() < 0.01,
            "peak acceleration {a_max}"
        );
        assert!((last.pos - 1.0).abs() < 1e-9 && last.vel.abs() < 1e-9);
    }

    #[test]
    fn the_first_update_after_reset_does_not_advance_and_huge_inputs_stay_finite() {
        let mut f = AxisTracker::new(5.0, DT);
        f.reset(2.0);
        let r = f.update(7.0);
        assert_eq!((r.pos, r.vel, r.acc), (2.0, 0.0, 0.0));
        let r = f.update(7.0);
        assert!(r.pos > 2.0 && r.vel > 0.0 && r.acc > 0.0);
        for k in 0..100 {
            let r = f.update(if k % 2 == 0 { 1e308 } else { -1e308 });
            assert!(r.pos.is_finite() && r.vel.is_finite() && r.acc.is_finite());
        }
    }
}
