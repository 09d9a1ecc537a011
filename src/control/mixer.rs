//! The rotor envelope and a prioritised, desaturating mixer (used by
//! [`InnerLoop::Cascaded`](super::cascade::InnerLoop::Cascaded)).
//!
//! # The rotors
//!
//! The plant (`plant_fmu/src/physics/rotors.rs`) has four rotors with thrusts
//! `f1..f4 ∈ [f_min, f_max]` (N, defaults 0 and 8 N) in one of two layouts (`frame`; body
//! frame x forward, y left, z up). `u2`, `u3` are the roll and pitch *forces* (torque over the
//! arm l, eq. (1)), `u4 = k_yaw (f1 − f2 + f3 − f4)` in both, rotors 1 and 3 spinning against 2
//! and 4:
//!
//! ```text
//! plus (default): rotor 1 on +x, 2 on −y, 3 on −x, 4 on +y, at l
//!     u2 = f4 − f2,              u3 = f3 − f1
//! x: plus turned by −45° about z; 1 front-right, 2 rear-right, 3 rear-left, 4 front-left
//!     u2 = (−f1 − f2 + f3 + f4)/√2,   u3 = (−f1 + f2 + f3 − f4)/√2
//! ```
//!
//! so, with `c = u1/4` (the collective per rotor) and `y = u4/(4 k_yaw)` (the yaw share),
//! every rotor is `f_i = c ± y + m_i` with the roll/pitch shares `m_i` of the pairs that spin
//! alike, `m1 = −p, m3 = +p` and `m2 = −q, m4 = +q`:
//!
//! ```text
//! f1 = c + y − p,   f3 = c + y + p,   f2 = c − y − q,   f4 = c − y + q,
//! plus: p = u3/2, q = u2/2;     x: p = (u2 + u3)/(2√2), q = (u2 − u3)/(2√2).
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
//! first). Over any four shares `m_i` the sequence is: the spread `max m − min m` must fit in
//! `f_max − f_min`, without airmode also `−min m ≤ c − f_min`; the collective is clamped to
//! `[f_min − min m, f_max − max m]`; the yaw share to the interval that keeps every rotor
//! inside. In both frames the shares come in opposite pairs (`m3 = −m1`, `m4 = −m2`), so
//! `max m = −min m = a = max(|p|, |q|)` and the sequence has a closed form, no iteration — the
//! same arithmetic for both frames, only `p` and `q` differ:
//!
//! 1. **Roll/pitch.** The spread `2a` must not exceed `f_max − f_min`; without `airmode` (the
//!    default, as PX4's `MC_AIRMODE = 0`) the collective must not *rise* for roll/pitch either,
//!    so also `a ≤ c − f_min`. If `a` is larger, `u2` and `u3` are scaled down together (the
//!    torque *direction* is kept).
//! 2. **Collective.** `c` is clamped to `[f_min + a, f_max − a]` (nonempty after step 1):
//!    near full thrust the thrust gives way (down) so the roll/pitch torque is kept; with
//!    `airmode` also near zero thrust (up).
//!
//! Without airmode the vehicle does not climb to make room for torque at low thrust. Measured
//! on case1/case2 with the lagging, saturating rotors and sensor noise (seed 1), airmode's
//! upward thrust kicks cost altitude: z RMSE of ladrc 0.76 m with airmode vs 0.06 m without,
//! eso_rbf 0.28 m vs 0.03 m (docs/guide/inner-loop.md).
//! 3. **Yaw.** `y` is clamped to the interval that keeps both pairs inside the envelope with the
//!    `c` of step 2; it contains 0, so yaw gives way and never disturbs steps 1–2.
//!
//! In the X frame a pure roll or pitch demand loads all four rotors by `|u|/(2√2)` each where
//! the plus frame loads one pair by `|u|/2`: the X frame has √2 times the plus frame's roll
//! (or pitch) authority alone, and 1/√2 of it per axis on the diagonal `|u2| = |u3|`, where
//! only one of its diagonal pairs works (the plus frame's envelope turned by 45°).
//!
//! The outputs `u1..u4` are `mix(f)` of the desaturated rotor thrusts, so the plant's own
//! unmix-and-clamp never changes them: the FMU never commands what the rotors cannot give —
//! provided the plant's `frame` is the controller's.

use super::law::require;
use fmi2::variables::{Kind, Variable};
use std::f64::consts::FRAC_1_SQRT_2;

const P: Kind = Kind::FixedParameter;

fmi2::enumeration! {
    /// The rotor layout the mixer allocates into (the plant's `frame`; body frame x forward,
    /// y left, z up). Both keep the spin pattern: rotors 1 and 3 against 2 and 4.
    Frame, "frame", "Frame", "Rotor layout: which rotor thrusts make u2 (roll) and u3 (pitch)." {
        /// Rotor 1 on +x, 2 on −y, 3 on −x, 4 on +y (default; the plant's default).
        Plus = 1, "plus", "Plus: rotor 1 on +x, 2 on -y, 3 on -x, 4 on +y, at distance l";
        /// The plus layout turned by −45° about z: rotor 1 front-right, 2 rear-right,
        /// 3 rear-left, 4 front-left, at l/√2 from both body axes.
        X = 2, "x", "X: rotor 1 front-right (+x,-y), 2 rear-right (-x,-y), 3 rear-left (-x,+y), 4 front-left (+x,+y), at l/sqrt(2) from both axes";
    }
}

impl Frame {
    /// The roll/pitch shares (p, q) of the pairs (1, 3) and (2, 4), N, for the roll and pitch
    /// forces u2, u3 (N): f1 = … − p, f3 = … + p, f2 = … − q, f4 = … + q (module docs).
    #[inline]
    pub fn shares(self, u2: f64, u3: f64) -> (f64, f64) {
        match self {
            Frame::Plus => (0.5 * u3, 0.5 * u2),
            // f3 − f1 = c (u2 + u3) and f4 − f2 = c (u2 − u3), c = 1/√2: half of each.
            Frame::X => {
                let h = 0.5 * FRAC_1_SQRT_2;
                (h * (u2 + u3), h * (u2 - u3))
            }
        }
    }
}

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
        /// The rotor layout (default plus, the plant's default); must be the plant's `frame`,
        /// or the plant turns the mixer's rotor thrusts into other roll/pitch torques.
        pub frame: Frame = 41 => Variable::enumeration_of::<Frame>(P, 1, "Rotor layout the mixer allocates into (inner_loop = cascaded): plus (rotor 1 on +x, 2 on -y, 3 on -x, 4 on +y) or x (plus turned by -45 deg about z: 1 front-right, 2 rear-right, 3 rear-left, 4 front-left); must be the plant's frame."),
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

/// Rotor thrusts f1..f4 (N) → u = (u1 N, u2 N, u3 N, u4 N·m), the plant's map for the rotor
/// layout `frame` (`k_yaw` in m).
#[inline]
pub fn mix(f: &[f64; 4], frame: Frame, k_yaw: f64) -> [f64; 4] {
    let yaw = k_yaw * (f[0] - f[1] + f[2] - f[3]);
    match frame {
        Frame::Plus => [f[0] + f[1] + f[2] + f[3], f[3] - f[1], f[2] - f[0], yaw],
        Frame::X => [
            f[0] + f[1] + f[2] + f[3],
            FRAC_1_SQRT_2 * ((f[2] + f[3]) - (f[0] + f[1])),
            FRAC_1_SQRT_2 * ((f[1] + f[2]) - (f[0] + f[3])),
            yaw,
        ],
    }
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
    let [u1, u2, u3, u4] = u.map(finite_or_zero);
    let c_want = 0.25 * u1;
    // The largest half-spread roll/pitch may take: the envelope's; without airmode the
    // collective must not rise for it, so also the room below the demanded collective.
    let mut h_max = 0.5 * (hi - lo);
    if !p.airmode {
        h_max = h_max.min((c_want.min(hi) - lo).max(0.0));
    }
    // The shares of the pairs (1, 3) and (2, 4): f1, f3 = c + y ∓ sp, f2, f4 = c − y ∓ sq. The
    // shares are linear in (u2, u3), so scaling them is scaling u2 and u3 (direction kept).
    // For the plus frame sp = u3/2, sq = u2/2 exactly, and every operation below is the
    // one the plus frame's closed form takes in the same order, so its results keep their
    // bits (multiplying by 0.5 commutes with the scaling exactly, apart from subnormals).
    let (mut sp, mut sq) = p.frame.shares(u2, u3);
    let a_max = sp.abs().max(sq.abs());
    let roll_pitch_limited = a_max > h_max;
    if roll_pitch_limited {
        let s = h_max / a_max;
        sp *= s;
        sq *= s;
    }
    let (hp, hq) = (sp.abs(), sq.abs());
    let a = hq.max(hp);
    let c = c_want.clamp(lo + a, (hi - a).max(lo + a));
    let thrust_limited = c != c_want;
    let y_want = u4 / (4.0 * k);
    // c + y ± hp and c − y ± hq inside [lo, hi].
    let y_lo = (lo + hp - c).max(c - hi + hq).min(0.0);
    let y_hi = (hi - hp - c).min(c - lo - hq).max(0.0);
    let y = y_want.clamp(y_lo, y_hi);
    let yaw_limited = y != y_want;
    let f = [c + y - sp, c - y - sq, c + y + sp, c - y + sq].map(|fi| fi.clamp(lo, hi));
    Mix {
        f,
        u: mix(&f, p.frame, k),
        roll_pitch_limited,
        thrust_limited,
        yaw_limited,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::control::differentiator::testkit::Rng;

    const FRAMES: [Frame; 2] = [Frame::Plus, Frame::X];

    /// The plus frame's closed form as a plus-only mixer writes it (roll/pitch from u2, u3
    /// directly), the reference the frame-generic [`desaturate`] must match bit for bit.
    fn plus_closed_form(u: [f64; 4], p: &RotorParams) -> Mix {
        let (lo, hi, k) = (
            p.rotor_thrust_min,
            p.rotor_thrust_max,
            p.rotor_yaw_coefficient,
        );
        let [u1, mut u2, mut u3, u4] = u.map(finite_or_zero);
        let c_want = 0.25 * u1;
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
            u: [
                f[0] + f[1] + f[2] + f[3],
                f[3] - f[1],
                f[2] - f[0],
                k * (f[0] - f[1] + f[2] - f[3]),
            ],
            roll_pitch_limited,
            thrust_limited,
            yaw_limited,
        }
    }

    /// Envelopes to test in: the default, a narrow one with airmode, airmode alone, a very
    /// narrow one, for the frame `frame`.
    fn envelopes(frame: Frame) -> [RotorParams; 4] {
        [
            RotorParams {
                frame,
                ..Default::default()
            },
            RotorParams {
                rotor_thrust_min: 0.5,
                rotor_thrust_max: 4.0,
                rotor_yaw_coefficient: 0.05,
                airmode: true,
                frame,
            },
            RotorParams {
                airmode: true,
                frame,
                ..Default::default()
            },
            RotorParams {
                rotor_thrust_min: 1.0,
                rotor_thrust_max: 1.5,
                rotor_yaw_coefficient: 0.01,
                airmode: false,
                frame,
            },
        ]
    }

    fn random_demand(rng: &mut Rng, p: &RotorParams, n: usize) -> [f64; 4] {
        let scale: f64 = [0.1, 1.0, 10.0, 100.0, 1e6][n % 5];
        [
            rng.range(-0.2, 1.2) * 4.0 * p.rotor_thrust_max * scale.min(10.0),
            rng.range(-1.0, 1.0) * scale,
            rng.range(-1.0, 1.0) * scale,
            rng.range(-1.0, 1.0) * scale * 0.05,
        ]
    }

    #[test]
    fn never_beyond_the_envelope_for_random_demands() {
        let mut rng = Rng(0xfeed_beef_1234_5678);
        for frame in FRAMES {
            for p in envelopes(frame) {
                for n in 0..50_000 {
                    let u = random_demand(&mut rng, &p, n);
                    let m = desaturate(u, &p);
                    for fi in m.f {
                        assert!(
                            fi >= p.rotor_thrust_min && fi <= p.rotor_thrust_max,
                            "{frame:?} {u:?} -> {:?}",
                            m.f
                        );
                    }
                    // That the plant recovers the same rotor thrusts from u1..u4 is checked
                    // with the plant's own unmix in closed_loop/tests/frames.rs.
                    // Inside the envelope nothing changes.
                    if !(m.roll_pitch_limited || m.thrust_limited || m.yaw_limited) {
                        for (got, want) in m.u.iter().zip(&u) {
                            assert!(
                                (got - want).abs() < 1e-9 * (1.0 + want.abs()),
                                "{frame:?} {u:?} -> {:?}",
                                m.u
                            );
                        }
                    }
                }
            }
            for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                let p = RotorParams {
                    frame,
                    ..Default::default()
                };
                let m = desaturate([bad, bad, bad, bad], &p);
                assert!(m.f.iter().all(|f| (0.0..=8.0).contains(f)), "{m:?}");
            }
        }
    }

    #[test]
    fn the_plus_frame_is_its_closed_form_bit_for_bit() {
        let mut rng = Rng(0x0dd_ba11_cafe_f00d);
        for p in envelopes(Frame::Plus) {
            for n in 0..100_000 {
                let mut u = random_demand(&mut rng, &p, n);
                // Exact ties and zeros too: |u2| = |u3|, u2 = 0, and the hover trim.
                match n % 7 {
                    0 => u[2] = -u[1],
                    1 => u[1] = 0.0,
                    2 => u = [11.76, 0.0, 0.0, 0.0],
                    _ => {}
                }
                let (got, want) = (desaturate(u, &p), plus_closed_form(u, &p));
                let bits = |m: &Mix| (m.f.map(f64::to_bits), m.u.map(f64::to_bits));
                assert_eq!(bits(&got), bits(&want), "{u:?}: {got:?} vs {want:?}");
                assert_eq!(
                    (got.roll_pitch_limited, got.thrust_limited, got.yaw_limited),
                    (
                        want.roll_pitch_limited,
                        want.thrust_limited,
                        want.yaw_limited
                    )
                );
            }
        }
    }

    #[test]
    fn sign_conventions_of_both_frames() {
        // Which rotors a positive roll (u2) or pitch (u3) demand raises at hover: plus, rotor
        // 4 (on +y) and rotor 3 (on −x); X, the left pair (3 rear-left, 4 front-left) and the
        // rear pair (2 rear-right, 3 rear-left).
        let hover = 2.94;
        for (frame, roll_up, pitch_up) in [
            (Frame::Plus, vec![3], vec![2]),
            (Frame::X, vec![2, 3], vec![1, 2]),
        ] {
            let p = RotorParams {
                frame,
                ..Default::default()
            };
            for (axis, up) in [(1, &roll_up), (2, &pitch_up)] {
                let mut u = [4.0 * hover, 0.0, 0.0, 0.0];
                u[axis] = 0.4;
                let m = desaturate(u, &p);
                assert!(!(m.roll_pitch_limited || m.thrust_limited || m.yaw_limited));
                for (i, f) in m.f.iter().enumerate() {
                    let want = if up.contains(&i) {
                        f > &hover
                    } else {
                        // Plus: the other axis' pair stays at hover; X: the two opposite rotors
                        // go down.
                        match frame {
                            Frame::Plus => f <= &hover,
                            Frame::X => f < &hover,
                        }
                    };
                    assert!(want, "{frame:?} u{}: {:?}", axis + 1, m.f);
                }
                // ... and the yaw torque stays zero: the spin pattern is the same.
                assert!(m.u[3].abs() < 1e-15, "{m:?}");
            }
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
    fn priorities_in_the_x_frame() {
        let p = RotorParams {
            frame: Frame::X,
            ..Default::default()
        };
        let c = FRAC_1_SQRT_2;
        // Near full thrust: u1 = 30 N with u2 = 4 N, u3 = −2 N. The shares are
        // p = c (4 − 2)/2 = c, q = c (4 + 2)/2 = 3c, so a = 3c: roll/pitch are kept and the
        // collective drops to 8 − 3c per rotor.
        let m = desaturate([30.0, 4.0, -2.0, 0.1], &p);
        assert!(
            (m.u[1] - 4.0).abs() < 1e-12 && (m.u[2] + 2.0).abs() < 1e-12,
            "{m:?}"
        );
        assert!(m.thrust_limited && !m.roll_pitch_limited, "{m:?}");
        assert!((m.u[0] - 4.0 * (8.0 - 3.0 * c)).abs() < 1e-12, "{m:?}");
        // Yaw gets the headroom left: with the collective C = 8 − 3c, f4 = C − y + 3c sits at
        // the maximum, so y ≥ 0 only, and f3 = C + y + c ≤ 8 gives y ≤ 2c; u4 = 4 k y =
        // 0.128 c N·m of the 0.1 asked.
        assert!(m.yaw_limited, "{m:?}");
        assert!((m.u[3] - 4.0 * 0.016 * 2.0 * c).abs() < 1e-12, "{m:?}");
        // Hover with a large yaw demand: roll/pitch and thrust kept, yaw cut first.
        let m = desaturate([11.76, 1.0, 0.5, 1.0], &p);
        assert_eq!((m.roll_pitch_limited, m.thrust_limited), (false, false));
        assert!((m.u[0] - 11.76).abs() < 1e-12 && (m.u[1] - 1.0).abs() < 1e-12);
        assert!((m.u[2] - 0.5).abs() < 1e-12, "{m:?}");
        assert!(m.yaw_limited && m.u[3] > 0.0 && m.u[3] < 1.0, "{m:?}");
        // Near zero thrust without airmode: the thrust stays, roll/pitch are scaled to the room
        // below it (a = c_want = 0.25 N), direction kept.
        let m = desaturate([1.0, -3.0, 1.0, 0.0], &p);
        assert!(m.roll_pitch_limited && !m.thrust_limited, "{m:?}");
        assert!((m.u[0] - 1.0).abs() < 1e-12, "{m:?}");
        assert!(
            (m.u[1] / m.u[2] + 3.0).abs() < 1e-12,
            "direction kept: {m:?}"
        );
        // q = c (−3 − 1)/2, scaled to |q| = 0.25: u2 − u3 = 2c (f4 − f2) = 4c q = −c.
        assert!((m.u[1] - m.u[2] + c).abs() < 1e-12, "{m:?}");
        // ... with airmode the thrust rises instead, and roll/pitch are kept.
        let air = RotorParams { airmode: true, ..p };
        let m = desaturate([1.0, -3.0, 1.0, 0.0], &air);
        assert!(
            !m.roll_pitch_limited && m.thrust_limited && m.u[0] > 1.0,
            "{m:?}"
        );
        assert!((m.u[1] + 3.0).abs() < 1e-12 && (m.u[2] - 1.0).abs() < 1e-12);
        // Authority: a pure roll demand fits √2 times further than in the plus frame (the
        // plus frame's limit at airmode is 8 N, the X frame's 8√2 N).
        let m = desaturate([16.0, 20.0, 0.0, 0.0], &air);
        assert!(
            m.roll_pitch_limited && (m.u[1] - 8.0 / c).abs() < 1e-9,
            "{m:?}"
        );
        let plus = desaturate(
            [16.0, 20.0, 0.0, 0.0],
            &RotorParams {
                airmode: true,
                ..Default::default()
            },
        );
        assert!((plus.u[1] - 8.0).abs() < 1e-12, "{plus:?}");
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
