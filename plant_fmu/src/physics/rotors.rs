//! Rotor mixing (plus configuration), first-order motor lag and thrust limits.
//!
//! Eq. (1) is driven by u1 (total thrust, N), u2 and u3 (roll and pitch *forces*, N, that
//! enter as l/I·u — erratum 12) and u4 (yaw torque, N·m). With four rotors in the plus
//! configuration, rotor thrusts f1..f4 (N) map to them as
//!
//! ```text
//! u1 = f1 + f2 + f3 + f4
//! u2 = f4 − f2                 (rotor 4 on +y, rotor 2 on −y: positive u2 rolls +φ)
//! u3 = f3 − f1                 (rotor 3 on −x, rotor 1 on +x: positive u3 pitches +θ)
//! u4 = k_yaw (f1 − f2 + f3 − f4)   (rotors 1 and 3 spin against 2 and 4)
//! ```
//!
//! The signs follow from eq. (1)'s rotation (Z-Y-X Euler angles, thrust along the body z
//! axis): a positive roll torque about body x comes from the rotor on +y, a positive pitch
//! torque about body y from the rotor on −x. The first-order model clamps each commanded
//! rotor thrust to [min, max] and lags it with ḟ = (f_cmd − f)/τ; because the lag is a convex
//! combination of values inside the limits, the achieved thrust stays inside them too.

/// Requested u = (u1 N, u2 N, u3 N, u4 N·m) → rotor thrusts f1..f4, N (exact inverse of
/// [`mix`]).
#[inline]
pub fn unmix(u: &[f64; 4], k_yaw: f64) -> [f64; 4] {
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

/// Rotor thrusts f1..f4, N → u = (u1 N, u2 N, u3 N, u4 N·m).
#[inline]
pub fn mix(f: &[f64; 4], k_yaw: f64) -> [f64; 4] {
    [
        f[0] + f[1] + f[2] + f[3],
        f[3] - f[1],
        f[2] - f[0],
        k_yaw * (f[0] - f[1] + f[2] - f[3]),
    ]
}

/// The per-rotor thrust commands for requested u: unmixed and clamped to [min, max], N.
/// Computed once per communication step (the request is zero-order held).
#[inline]
pub fn commands(u: &[f64; 4], k_yaw: f64, f_min: f64, f_max: f64) -> [f64; 4] {
    unmix(u, k_yaw).map(|f| f.clamp(f_min, f_max))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mix_and_unmix_are_inverse() {
        let k = 0.016;
        for u in [
            [11.76, 0.0, 0.0, 0.0],
            [10.0, 0.3, -0.2, 0.01],
            [0.0, -1.0, 2.0, -0.05],
        ] {
            let f = unmix(&u, k);
            let back = mix(&f, k);
            for i in 0..4 {
                assert!((back[i] - u[i]).abs() < 1e-12, "{u:?} -> {f:?} -> {back:?}");
            }
        }
        // Hover: four equal thrusts.
        let f = unmix(&[12.0, 0.0, 0.0, 0.0], k);
        assert_eq!(f, [3.0; 4]);
    }

    #[test]
    fn sign_convention() {
        let k = 0.016;
        // Only rotor 4 (on +y) up: positive roll force u2; only rotor 3 (on −x): positive u3.
        assert_eq!(mix(&[0.0, 0.0, 0.0, 1.0], k), [1.0, 1.0, 0.0, -k]);
        assert_eq!(mix(&[0.0, 0.0, 1.0, 0.0], k), [1.0, 0.0, 1.0, k]);
    }

    #[test]
    fn commands_are_clamped() {
        let f = commands(&[100.0, 0.0, 0.0, 0.0], 0.016, 0.0, 8.0);
        assert_eq!(f, [8.0; 4]);
        let f = commands(&[4.0, 0.0, 6.0, 0.0], 0.016, 0.0, 8.0);
        // f1 = (2 - 6)/2 = -2 → 0, f3 = (2 + 6)/2 = 4.
        assert_eq!(f, [0.0, 1.0, 4.0, 1.0]);
    }
}
