//! Rotor mixing (plus and X frames), first-order motor lag and thrust limits.
//!
//! Eq. (1) is driven by u1 (total thrust, N), u2 and u3 (roll and pitch *forces*, N, that
//! enter as l/I·u — erratum 12: the torques are l·u2 and l·u3, l the centre-to-rotor arm)
//! and u4 (yaw torque, N·m). Body frame: x forward, y left, z up; every rotor's thrust f_i (N)
//! acts along body z, so a rotor at (p_x, p_y) gives the torque τ_x = p_y f_i, τ_y = −p_x f_i.
//!
//! **Plus** ([`Frame::Plus`], the default): rotor 1 on +x, 2 on −y, 3 on −x, 4 on +y, at l.
//!
//! ```text
//! u1 = f1 + f2 + f3 + f4
//! u2 = f4 − f2                 (τ_x = l (f4 − f2): rotor 4 on +y rolls +φ)
//! u3 = f3 − f1                 (τ_y = l (f3 − f1): rotor 3 on −x pitches +θ)
//! u4 = k_yaw (f1 − f2 + f3 − f4)   (rotors 1 and 3 spin against 2 and 4)
//! ```
//!
//! **X** ([`Frame::X`]): the plus layout turned by −45° about z (clockwise seen from above):
//! rotor 1 front-right (+x, −y)·l/√2, 2 rear-right (−x, −y), 3 rear-left (−x, +y), 4
//! front-left (+x, +y). With c = 1/√2 the torques are l·c·(…), so
//!
//! ```text
//! u1 = f1 + f2 + f3 + f4
//! u2 = c (−f1 − f2 + f3 + f4)  (the two left rotors against the two right ones)
//! u3 = c (−f1 + f2 + f3 − f4)  (the two rear rotors against the two front ones)
//! u4 = k_yaw (f1 − f2 + f3 − f4)   (the diagonal pairs 1, 3 and 2, 4 spin against each other)
//! ```
//!
//! and the inverse, with a = u2/c, b = u3/c, y = u4/k_yaw:
//! f1 = (u1 − a − b + y)/4, f2 = (u1 − a + b − y)/4, f3 = (u1 + a + b + y)/4,
//! f4 = (u1 + a − b − y)/4.
//!
//! The signs follow from eq. (1)'s rotation (Z-Y-X Euler angles, thrust along the body z
//! axis). The first-order model clamps each commanded rotor thrust to [min, max] and lags it
//! with ḟ = (f_cmd − f)/τ, τ = τ_up while the thrust rises (f_cmd ≥ f) and τ_down while it
//! falls; because the lag moves f towards a value inside the limits, the achieved thrust stays
//! inside them too.

use super::params::Frame;
use std::f64::consts::FRAC_1_SQRT_2;

/// Requested u = (u1 N, u2 N, u3 N, u4 N·m) → rotor thrusts f1..f4, N (exact inverse of
/// [`mix`] up to rounding) for the rotor layout `frame`; `k_yaw` in m.
#[inline]
pub fn unmix(u: &[f64; 4], frame: Frame, k_yaw: f64) -> [f64; 4] {
    match frame {
        Frame::Plus => {
            let yaw = u[3] / k_yaw;
            let s13 = 0.5 * (u[0] + yaw); // f1 + f3
            let s24 = 0.5 * (u[0] - yaw); // f2 + f4
            [
                0.5 * (s13 - u[2]),
                0.5 * (s24 - u[1]),
                0.5 * (s13 + u[2]),
                0.5 * (s24 + u[1]),
            ]
        }
        Frame::X => {
            let (a, b, y) = (u[1] / FRAC_1_SQRT_2, u[2] / FRAC_1_SQRT_2, u[3] / k_yaw);
            [
                0.25 * (u[0] - a - b + y),
                0.25 * (u[0] - a + b - y),
                0.25 * (u[0] + a + b + y),
                0.25 * (u[0] + a - b - y),
            ]
        }
    }
}

/// Rotor thrusts f1..f4, N → u = (u1 N, u2 N, u3 N, u4 N·m) for the rotor layout `frame`;
/// `k_yaw` in m.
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

/// The per-rotor thrust commands for requested u: unmixed and clamped to [min, max], N.
/// Computed once per communication step (the request is zero-order held).
#[inline]
pub fn commands(u: &[f64; 4], frame: Frame, k_yaw: f64, f_min: f64, f_max: f64) -> [f64; 4] {
    unmix(u, frame, k_yaw).map(|f| f.clamp(f_min, f_max))
}

/// The first-order lag's rate ḟ = (f_cmd − f)/τ, N/s, with 1/τ = `inv_tau_up` (1/s) while
/// the thrust rises or holds (f_cmd ≥ f) and `inv_tau_down` while it falls (f_cmd < f). With
/// equal constants it is the symmetric lag exactly (the same product).
#[inline(always)]
pub fn lag_rate(f_cmd: f64, f: f64, inv_tau_up: f64, inv_tau_down: f64) -> f64 {
    let e = f_cmd - f;
    e * if e < 0.0 { inv_tau_down } else { inv_tau_up }
}

#[cfg(test)]
mod tests {
    use super::*;

    const FRAMES: [Frame; 2] = [Frame::Plus, Frame::X];

    #[test]
    fn mix_and_unmix_are_inverse() {
        let k = 0.016;
        for frame in FRAMES {
            for u in [
                [11.76, 0.0, 0.0, 0.0],
                [10.0, 0.3, -0.2, 0.01],
                [0.0, -1.0, 2.0, -0.05],
                [3.0, 0.7, 0.7, 0.0],
            ] {
                let f = unmix(&u, frame, k);
                let back = mix(&f, frame, k);
                for i in 0..4 {
                    assert!(
                        (back[i] - u[i]).abs() < 1e-12,
                        "{frame:?}: {u:?} -> {f:?} -> {back:?}"
                    );
                }
                // ... and the other way round: rotor thrusts → u → the same thrusts.
                let f = [1.0, 2.5, 0.25, 4.0];
                let again = unmix(&mix(&f, frame, k), frame, k);
                for i in 0..4 {
                    assert!(
                        (again[i] - f[i]).abs() < 1e-12,
                        "{frame:?}: {f:?} -> {again:?}"
                    );
                }
            }
            // Hover: four equal thrusts.
            let f = unmix(&[12.0, 0.0, 0.0, 0.0], frame, k);
            assert_eq!(f, [3.0; 4], "{frame:?}");
        }
    }

    /// The torque (τ_x, τ_y) of unit thrust on rotor i from its position, per arm length:
    /// τ_x = p_y f, τ_y = −p_x f, divided by l (u2 and u3 are torques over l).
    fn torque_per_l(frame: Frame, i: usize) -> (f64, f64) {
        let c = FRAC_1_SQRT_2;
        let (px, py) = match frame {
            Frame::Plus => [(1.0, 0.0), (0.0, -1.0), (-1.0, 0.0), (0.0, 1.0)][i],
            Frame::X => [(c, -c), (-c, -c), (-c, c), (c, c)][i],
        };
        (py, -px)
    }

    #[test]
    fn sign_convention() {
        let k = 0.016;
        // Plus: only rotor 4 (on +y) up gives positive roll force u2; only rotor 3 (on −x)
        // positive pitch force u3.
        assert_eq!(
            mix(&[0.0, 0.0, 0.0, 1.0], Frame::Plus, k),
            [1.0, 1.0, 0.0, -k]
        );
        assert_eq!(
            mix(&[0.0, 0.0, 1.0, 0.0], Frame::Plus, k),
            [1.0, 0.0, 1.0, k]
        );
        // X: the two left rotors (3 rear-left, 4 front-left) roll +φ, the two rear rotors
        // (2 rear-right, 3 rear-left) pitch +θ; rotor 3 does both, rotor 1 neither.
        let c = FRAC_1_SQRT_2;
        assert_eq!(mix(&[0.0, 0.0, 1.0, 0.0], Frame::X, k), [1.0, c, c, k]);
        assert_eq!(mix(&[0.0, 0.0, 0.0, 1.0], Frame::X, k), [1.0, c, -c, -k]);
        assert_eq!(mix(&[0.0, 1.0, 0.0, 0.0], Frame::X, k), [1.0, -c, c, -k]);
        assert_eq!(mix(&[1.0, 0.0, 0.0, 0.0], Frame::X, k), [1.0, -c, -c, k]);
        // Both frames: u2, u3 are the torques of the rotors' positions divided by l.
        for frame in FRAMES {
            for i in 0..4 {
                let mut f = [0.0; 4];
                f[i] = 1.0;
                let u = mix(&f, frame, k);
                let (tx, ty) = torque_per_l(frame, i);
                assert!(
                    (u[1] - tx).abs() < 1e-15 && (u[2] - ty).abs() < 1e-15,
                    "{frame:?} {i}"
                );
            }
        }
        // A positive roll request raises the left rotors in X (3, 4) and rotor 4 in plus.
        let f = unmix(&[4.0, 0.4, 0.0, 0.0], Frame::X, k);
        assert!(
            f[2] > 1.0 && f[3] > 1.0 && f[0] < 1.0 && f[1] < 1.0,
            "{f:?}"
        );
        let f = unmix(&[4.0, 0.4, 0.0, 0.0], Frame::Plus, k);
        assert!(
            f[3] > 1.0 && f[1] < 1.0 && f[0] == 1.0 && f[2] == 1.0,
            "{f:?}"
        );
    }

    #[test]
    fn commands_are_clamped() {
        let f = commands(&[100.0, 0.0, 0.0, 0.0], Frame::Plus, 0.016, 0.0, 8.0);
        assert_eq!(f, [8.0; 4]);
        let f = commands(&[4.0, 0.0, 6.0, 0.0], Frame::Plus, 0.016, 0.0, 8.0);
        // f1 = (2 - 6)/2 = -2 → 0, f3 = (2 + 6)/2 = 4.
        assert_eq!(f, [0.0, 1.0, 4.0, 1.0]);
        // X: a pure pitch request b = u3/c = 8 shares out over the rear (+2) and front (−2)
        // pairs: f1 = f4 = 1 − 2 → 0, f2 = f3 = 1 + 2 = 3.
        let f = commands(
            &[4.0, 0.0, 8.0 * FRAC_1_SQRT_2, 0.0],
            Frame::X,
            0.016,
            0.0,
            8.0,
        );
        assert_eq!(f, [0.0, 3.0, 3.0, 0.0]);
        for frame in FRAMES {
            let f = commands(&[100.0, 5.0, -5.0, 1.0], frame, 0.016, 0.5, 8.0);
            assert!(
                f.iter().all(|f| (0.5..=8.0).contains(f)),
                "{frame:?}: {f:?}"
            );
        }
    }

    #[test]
    fn the_lag_uses_the_down_constant_only_while_the_thrust_falls() {
        assert_eq!(lag_rate(3.0, 1.0, 80.0, 40.0), 160.0);
        assert_eq!(lag_rate(1.0, 3.0, 80.0, 40.0), -80.0);
        assert_eq!(lag_rate(2.0, 2.0, 80.0, 40.0), 0.0);
        // Equal constants: the symmetric lag's product, bit for bit.
        for (cmd, f) in [(3.1, 1.7), (0.3, 7.9), (2.0, 2.0)] {
            let inv = 1.0 / 0.02;
            assert_eq!(
                lag_rate(cmd, f, inv, inv).to_bits(),
                ((cmd - f) * inv).to_bits()
            );
        }
    }
}
