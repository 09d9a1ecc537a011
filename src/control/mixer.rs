//! The rotor envelope and a prioritised, desaturating mixer (used by
//! [`InnerLoop::Cascaded`](super::cascade::InnerLoop::Cascaded)).
//!
//! # The rotors
//!
//! The plant (`plant_fmu/src/physics/rotors.rs`) has four rotors in the plus configuration,
//! thrusts `f1..f4 ∈ [f_min, f_max]` (N, defaults 0 and 8 N), and
//!
//! ```text
//! u1 = f1 + f2 + f3 + f4,   u2 = f4 − f2,   u3 = f3 − f1,   u4 = k_yaw (f1 − f2 + f3 − f4)
//! ```
//!
//! so, with `c = u1/4` (the collective per rotor) and `y = u4/(4 k_yaw)` (the yaw share),
//!
//! ```text
//! f1 = c + y − u3/2,   f3 = c + y + u3/2,   f2 = c − y − u2/2,   f4 = c − y + u2/2.
//! ```
//!
//! # Priorities (roll/pitch, then collective thrust, then yaw)
//!
//! The idea is the sequential desaturation of a flight stack's mixer (PX4's
//! `ControlAllocationSequentialDesaturation` with "airmode": roll and pitch torque are mixed
//! first, the collective thrust is then shifted so that they fit, and the yaw torque is added
//! last, as far as the remaining headroom allows), and the priorities Faessler, Falanga &
//! Scaramuzza argue for ("Thrust mixing, saturation, and body-rate control for accurate
//! aggressive quadrotor flight", IEEE RA-L 2(2), 2017: the roll/pitch torques keep the thrust
//! *direction*, which a quadrotor cannot do without; collective thrust and yaw are given up
//! first). For the plus configuration the sequence has a closed form, no iteration:
//!
//! 1. **Roll/pitch.** Both members of a pair must fit in `[f_min, f_max]`, so the spread
//!    `a = max(|u2|, |u3|)` must not exceed `f_max − f_min`; without `airmode` (the default, as
//!    PX4's `MC_AIRMODE = 0`) the collective must not *rise* for roll/pitch either, so also
//!    `a/2 ≤ c − f_min`. If `a` is larger, `u2` and `u3` are scaled down together (the torque
//!    *direction* is kept).
//! 2. **Collective.** `c` is clamped to `[f_min + a/2, f_max − a/2]` (nonempty after step 1):
//!    near full thrust the thrust gives way (down) so the roll/pitch torque is kept; with
//!    `airmode` also near zero thrust (up).
//!
//! Without airmode the vehicle does not climb to make room for torque at low thrust. Measured
//! on case1/case2 with the lagging, saturating rotors and sensor noise (seed 1), airmode's
//! upward thrust kicks cost altitude: z RMSE of ladrc 0.76 m with airmode vs 0.06 m without,
//! eso_rbf 0.28 m vs 0.03 m (see the README).
//! 3. **Yaw.** `y` is clamped to the interval that keeps both pairs inside the envelope with the
//!    `c` of step 2; it contains 0, so yaw gives way and never disturbs steps 1–2.
//!
//! The outputs `u1..u4` are `mix(f)` of the desaturated rotor thrusts, so the plant's own
//! unmix-and-clamp never changes them: the FMU never commands what the rotors cannot give.

use super::law::require;
use fmi2::variables::{Kind, Variable};

const P: Kind = Kind::FixedParameter;

fmi2::block! {
    /// The rotor envelope the cascaded inner loop allocates into (defaults equal the plant's).
    #[derive(Copy)]
    pub struct RotorParams {
        /// Minimum thrust of one rotor, N. Default 0 (the plant's).
        pub rotor_thrust_min: f64 = 120 => Variable::real(P, 0.0, "N", "Minimum thrust of one rotor (inner_loop = cascaded; the plant's default).").min(0.0),
        /// Maximum thrust of one rotor, N. Default 8 (the plant's).
        pub rotor_thrust_max: f64 = 121 => Variable::real(P, 8.0, "N", "Maximum thrust of one rotor (inner_loop = cascaded; the plant's default).").min(0.0),
        /// Yaw torque per unit rotor-thrust difference, m: u4 = k (f1 - f2 + f3 - f4). Default 0.016.
        /// Whether the collective may rise to make room for roll/pitch at low thrust ("airmode"). Default false.
        pub airmode: bool = 10 => Variable::boolean(P, false, "Airmode: at low thrust the collective rises so roll/pitch are kept; off: only lowered at high thrust, roll/pitch scaled at low thrust (inner_loop = cascaded)."),
        pub rotor_yaw_coefficient: f64 = 122 => Variable::real(P, 0.016, "m", "Rotor yaw-torque coefficient: u4 = k (f1 - f2 + f3 - f4) (the plant's default).").min(1e-9),
    }
}

impl RotorParams {
    pub fn validate(&self) -> Result<(), String> {
        for (n, v) in [
            ("rotor_thrust_min", self.rotor_thrust_min),
            ("rotor_thrust_max", self.rotor_thrust_max),
            ("rotor_yaw_coefficient", self.rotor_yaw_coefficient),
        ] {
            require(v.is_finite(), n, v, "it must be a finite number.")?;
        }
        require(
            self.rotor_thrust_min >= 0.0,
            "rotor_thrust_min",
            self.rotor_thrust_min,
            "a rotor cannot pull down.",
        )?;
        require(
            self.rotor_thrust_max > self.rotor_thrust_min,
            "rotor_thrust_max",
            self.rotor_thrust_max,
            "it must exceed rotor_thrust_min.",
        )?;
        require(
            self.rotor_yaw_coefficient > 0.0,
            "rotor_yaw_coefficient",
            self.rotor_yaw_coefficient,
            "it must be positive.",
        )
    }
}

/// Rotor thrusts f1..f4 (N) → u = (u1 N, u2 N, u3 N, u4 N·m), the plant's map.
#[inline]
pub fn mix(f: &[f64; 4], k_yaw: f64) -> [f64; 4] {
    [
        f[0] + f[1] + f[2] + f[3],
        f[3] - f[1],
        f[2] - f[0],
        k_yaw * (f[0] - f[1] + f[2] - f[3]),
    ]
}

/// The outcome of one desaturation.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Mix {
    /// Rotor thrusts f1..f4, N, each in `[rotor_thrust_min, rotor_thrust_max]`.
    pub f: [f64; 4],
    /// `mix(f)`: what is commanded (u1 N, u2 N, u3 N, u4 N·m).
    pub u: [f64; 4],
    /// Roll/pitch were scaled down (they alone did not fit).
    pub roll_pitch_limited: bool,
    /// The collective thrust was moved.
    pub thrust_limited: bool,
    /// The yaw torque was cut.
    pub yaw_limited: bool,
}

fn finite_or_zero(v: f64) -> f64 {
    if v.is_finite() {
        v
    } else if v.is_nan() {
        0.0
    } else {
        v.signum() * 1e9
    }
}

/// Desaturates the demand `u = (u1, u2, u3, u4)` into the rotor envelope with the priorities
/// roll/pitch → collective thrust → yaw (see the module documentation).
#[inline]
pub fn desaturate(u: [f64; 4], p: &RotorParams) -> Mix {
    let (lo, hi, k) = (
        p.rotor_thrust_min,
        p.rotor_thrust_max,
        p.rotor_yaw_coefficient,
    );
    let [u1, mut u2, mut u3, u4] = u.map(finite_or_zero);
    let c_want = 0.25 * u1;
    // The largest half-spread roll/pitch may take: the envelope's; without airmode the
    // collective must not rise for it, so also the room below the demanded collective.
    let mut h_max = 0.5 * (hi - lo);
    if !p.airmode {
        h_max = h_max.min((c_want.min(hi) - lo).max(0.0));
    }
    let a_max = 0.5 * u2.abs().max(u3.abs());
    let roll_pitch_limited = a_max > h_max;
    if roll_pitch_limited {
        let s = h_max / a_max;
        u2 *= s;
        u3 *= s;
    }
    let (h2, h3) = (0.5 * u2.abs(), 0.5 * u3.abs());
    let a = h2.max(h3);
    let c = c_want.clamp(lo + a, (hi - a).max(lo + a));
    let thrust_limited = c != c_want;
    let y_want = u4 / (4.0 * k);
    // c + y ± h3 and c − y ± h2 inside [lo, hi].
    let y_lo = (lo + h3 - c).max(c - hi + h2).min(0.0);
    let y_hi = (hi - h3 - c).min(c - lo - h2).max(0.0);
    let y = y_want.clamp(y_lo, y_hi);
    let yaw_limited = y != y_want;
    let f = [
        c + y - 0.5 * u3,
        c - y - 0.5 * u2,
        c + y + 0.5 * u3,
        c - y + 0.5 * u2,
    ]
    .map(|fi| fi.clamp(lo, hi));
    Mix {
        f,
        u: mix(&f, k),
        roll_pitch_limited,
        thrust_limited,
        yaw_limited,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::control::differentiator::testkit::Rng;

    /// The plant's unmix (rotors.rs), to check the plant gets exactly our rotor thrusts.
    fn unmix(u: &[f64; 4], k: f64) -> [f64; 4] {
        let yaw = u[3] / k;
        let s13 = 0.5 * (u[0] + yaw);
        let s24 = 0.5 * (u[0] - yaw);
        [
            0.5 * (s13 - u[2]),
            0.5 * (s24 - u[1]),
            0.5 * (s13 + u[2]),
            0.5 * (s24 + u[1]),
        ]
    }

    #[test]
    fn never_beyond_the_envelope_for_random_demands() {
        let mut rng = Rng(0xfeed_beef_1234_5678);
        for case in 0..4 {
            let p = match case {
                0 => RotorParams::default(),
                1 => RotorParams {
                    rotor_thrust_min: 0.5,
                    rotor_thrust_max: 4.0,
                    rotor_yaw_coefficient: 0.05,
                    airmode: true,
                },
                2 => RotorParams {
                    airmode: true,
                    ..Default::default()
                },
                _ => RotorParams {
                    rotor_thrust_min: 1.0,
                    rotor_thrust_max: 1.5,
                    rotor_yaw_coefficient: 0.01,
                    airmode: false,
                },
            };
            for n in 0..50_000 {
                let scale: f64 = [0.1, 1.0, 10.0, 100.0, 1e6][n % 5];
                let u = [
                    rng.range(-0.2, 1.2) * 4.0 * p.rotor_thrust_max * scale.min(10.0),
                    rng.range(-1.0, 1.0) * scale,
                    rng.range(-1.0, 1.0) * scale,
                    rng.range(-1.0, 1.0) * scale * 0.05,
                ];
                let m = desaturate(u, &p);
                for fi in m.f {
                    assert!(
                        fi >= p.rotor_thrust_min && fi <= p.rotor_thrust_max,
                        "{u:?} -> {:?}",
                        m.f
                    );
                }
                // The plant recovers the same rotor thrusts from u1..u4.
                let back = unmix(&m.u, p.rotor_yaw_coefficient);
                for i in 0..4 {
                    assert!(
                        (back[i] - m.f[i]).abs() < 1e-9,
                        "{u:?}: {back:?} vs {:?}",
                        m.f
                    );
                }
                // Inside the envelope nothing changes.
                if !(m.roll_pitch_limited || m.thrust_limited || m.yaw_limited) {
                    for (got, want) in m.u.iter().zip(&u) {
                        assert!((got - want).abs() < 1e-9 * (1.0 + want.abs()));
                    }
                }
            }
        }
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let m = desaturate([bad, bad, bad, bad], &RotorParams::default());
            assert!(m.f.iter().all(|f| (0.0..=8.0).contains(f)), "{m:?}");
        }
    }

    #[test]
    fn priorities_roll_pitch_then_thrust_then_yaw() {
        let p = RotorParams::default();
        // Roll/pitch that fit are kept exactly while thrust and yaw give way.
        // Near full thrust: u1 = 30 N (7.5 per rotor) with u2 = 4 N: thrust drops to fit.
        let m = desaturate([30.0, 4.0, -2.0, 0.1], &p);
        assert!(
            (m.u[1] - 4.0).abs() < 1e-12 && (m.u[2] + 2.0).abs() < 1e-12,
            "{m:?}"
        );
        assert!(m.thrust_limited && m.u[0] < 30.0);
        assert!((m.u[0] - 4.0 * (8.0 - 2.0)).abs() < 1e-12, "{m:?}");
        // ... and yaw gets only the headroom left: f4 sits at the maximum, so y ≥ 0 only, and
        // f3 = c + y + 1 ≤ 8 gives y ≤ 1, u4 = 4 k y = 0.064 N·m of the 0.1 asked.
        assert!(m.yaw_limited && (m.u[3] - 0.064).abs() < 1e-12, "{m:?}");
        // Near zero thrust with airmode: thrust rises so the torque is still produced ...
        let air = RotorParams { airmode: true, ..p };
        let m = desaturate([1.0, -3.0, 0.0, 0.0], &air);
        assert!((m.u[1] + 3.0).abs() < 1e-12 && m.thrust_limited && m.u[0] > 1.0);
        assert!((m.u[0] - 6.0).abs() < 1e-12, "{m:?}");
        // ... without (the default, PX4's default too) the thrust stays, roll/pitch are scaled
        // to the room below it (f2 = 0.25 + 0.25 = 0.5, f4 = 0.25 - 0.25 = 0).
        let m = desaturate([1.0, -3.0, 1.0, 0.0], &p);
        assert!(m.roll_pitch_limited && !m.thrust_limited, "{m:?}");
        assert!(
            (m.u[0] - 1.0).abs() < 1e-12 && (m.u[1] + 0.5).abs() < 1e-12,
            "{m:?}"
        );
        assert!((m.u[2] - 1.0 / 6.0).abs() < 1e-12, "direction kept: {m:?}");
        // Hover with a large yaw demand: roll/pitch and thrust kept, yaw cut.
        let m = desaturate([11.76, 1.0, 0.5, 1.0], &p);
        assert_eq!((m.roll_pitch_limited, m.thrust_limited), (false, false));
        assert!((m.u[0] - 11.76).abs() < 1e-12 && (m.u[1] - 1.0).abs() < 1e-12);
        assert!((m.u[2] - 0.5).abs() < 1e-12);
        assert!(m.yaw_limited && m.u[3] > 0.0 && m.u[3] < 1.0);
        // Roll/pitch alone beyond the envelope: scaled together, direction kept.
        let m = desaturate([11.76, 20.0, 10.0, 0.0], &air);
        assert!(m.roll_pitch_limited);
        assert!(
            (m.u[1] - 8.0).abs() < 1e-12 && (m.u[2] - 4.0).abs() < 1e-12,
            "{m:?}"
        );
        // Hover trim passes unchanged.
        let m = desaturate([11.76, 0.0, 0.0, 0.0], &p);
        assert_eq!(m.f, [2.94; 4]);
    }

    #[test]
    fn validation() {
        assert!(RotorParams::default().validate().is_ok());
        let e = RotorParams {
            rotor_thrust_max: 0.0,
            ..Default::default()
        }
        .validate()
        .unwrap_err();
        assert!(e.contains("rotor_thrust_max = 0"), "{e}");
    }
}
