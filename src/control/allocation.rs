//! From the virtual forces of the three axis laws to the total thrust and the desired roll and
//! pitch, by exact inversion of the translational part of eq. (1) (errata item 3: the paper
//! never gives this map `G(x)`).
//!
//! # The map
//!
//! Eq. (1) (with errata item 1's physical reading of gravity) gives the thrust force in the
//! world frame (N) as `u1·b3(φ, θ, ψ)`, the body z axis
//!
//! ```text
//! b3 = ( cφ cψ sθ + sφ sψ,   cφ sθ sψ − cψ sφ,   cθ cφ ).
//! ```
//!
//! The laws ask for a force `F = (u_x, u_y, u_z)` (N, world frame; `u_z` includes the weight
//! support). With the desired yaw `ψ_d` given, `F = u1·b3` is solved exactly:
//!
//! ```text
//! u1  = ‖F‖
//! φ_d = asin((F_x sψ − F_y cψ) / u1)
//! θ_d = atan2(F_x cψ + F_y sψ, F_z)
//! ```
//!
//! (indeed `F_x sψ − F_y cψ = u1 sφ`, `F_x cψ + F_y sψ = u1 cφ sθ`, `F_z = u1 cφ cθ`, and
//! `cφ > 0` on the branch `|φ| < 90°`).
//!
//! # Limits, in this order
//!
//! 1. **Vertical minimum.** A rotor thrust cannot pull down: `F_z` is raised to at least
//!    `fz_min` (N, derived by default: 10 % of the nominal weight) so the direction stays
//!    defined.
//! 2. **Tilt.** The angle between `F` and the vertical is limited to `max_tilt` (rad, derived by
//!    default from the thrust-to-weight ratio, at most π/4; the paper's configuration uses
//!    0.61 rad ≈ 35°, a horizontal acceleration of up to `g·tan 35° ≈ 6.9 m/s²`): the horizontal
//!    part is scaled down, keeping its direction, to `|F_h| ≤ F_z tan(max_tilt)`. The vertical
//!    part has priority — altitude is kept while the horizontal demand saturates.
//! 3. **Thrust.** `u1` is clamped to `[u1_min, u1_max]` (N; `u1_max` derived by default as
//!    what the four rotors give, the paper's configuration uses 30 N ≈ 2.5 mg for its 1.2 kg).
//!    The direction (hence `φ_d`, `θ_d`) is kept. (The thrust the rotors run short of first is
//!    usually the mixer's, not this limit: behind `inner_loop = cascaded` the roll and pitch
//!    torques have priority over the collective thrust, see [`mixer`](super::mixer).)
//!
//! # The heading of the tilt
//!
//! `φ_d`, `θ_d` solve `F = u1·b3(φ_d, θ_d, ψ)` at a heading ψ chosen by [`TiltHeading`]: the
//! measured yaw (default) or the desired yaw `ψ_d` (the paper's configuration). Both agree when
//! the yaw is tracked. When it is not — a rotor fault or saturated rotors make the mixer give up
//! yaw first, and the vehicle turns — the roll and pitch solved at `ψ_d` point the thrust the
//! wrong way by the yaw error (at 90° a roll command pitches, beyond it the position loop pushes
//! away from the reference and the flight diverges). Solved at the measured yaw, the thrust
//! points where the position law asks, whatever the heading, while the yaw loop brings the
//! heading back.
//!
//! A non-finite demand component (which a law can only produce from absurd inputs) is treated
//! as zero and huge ones are capped at ±[`FORCE_CAP`], so the allocation never emits NaN.
//!
//! # Applied forces
//!
//! [`applied_forces`] gives `u1·b3(φ, θ, ψ)` for the commanded `u1` and the *measured* attitude.
//! This, not the law's own demand, is what each axis law receives in `applied()`: the ESO
//! integrates `b0·u`, and if it integrated the demand while the vehicle produced something else
//! (thrust or tilt saturated, attitude still turning towards `φ_d`, `θ_d`), the difference would
//! show up in `Z3` as a fake disturbance, which eq. (21) would then "compensate" — a wind-up
//! that makes saturation and attitude lag far worse. With the applied force, `Z3` only carries
//! what really is unmodelled.

use super::law::require;
use fmi2::variables::{Kind, Variable};

const P: Kind = Kind::FixedParameter;

/// Force components beyond this magnitude (N) are capped before the allocation.
pub const FORCE_CAP: f64 = 1e9;

fmi2::enumeration! {
    /// The heading at which the desired roll and pitch are solved (see the module documentation).
    #[derive(Default)]
    TiltHeading, "tilt_heading", "TiltHeading", "The heading at which the desired roll and pitch are solved from the force demand." {
        /// At the desired yaw ψ_d (the paper's configuration).
        Desired = 1, "desired", "At the desired yaw psi_d (the paper's configuration).";
        /// At the measured yaw ψ, so a yaw error does not turn the thrust away from the demand.
        #[default]
        Measured = 2, "measured", "At the measured yaw psi, so a yaw error (a rotor fault, saturated rotors) does not turn the thrust away from the demand.";
    }
}

fmi2::block! {
    /// Limits of the allocation.
    #[derive(Copy)]
    pub struct AllocationParams {
        /// Maximum angle between the thrust vector and the vertical, rad. Default 0: derived
        /// from the thrust-to-weight ratio ([`super::params::derived_tilt`]; π/4 for the
        /// paper's vehicle with 4 × 8 N rotors).
        pub max_tilt: f64 = 7 => Variable::real(P, 0.0, "rad", "Tilt limit of the commanded thrust vector, below 1.5 rad. 0 (default): derived from the thrust-to-weight ratio, the largest tilt at which the rotors still hold altitude with 25 % thrust to spare, at most pi/4 (45 degrees, PX4's MPC_TILTMAX_AIR); a vehicle whose derived limit would be below 15 degrees is refused.").min(0.0).max(1.5).preset(0.61),
        /// Minimum total thrust, N. Default 0.
        pub u1_min: f64 = 8 => Variable::real(P, 0.0, "N", "Minimum total thrust.").min(0.0),
        /// Maximum total thrust, N. Default 0: derived, `4 × rotor_thrust_max` (32 N for the
        /// paper's vehicle).
        pub u1_max: f64 = 9 => Variable::real(P, 0.0, "N", "Maximum total thrust. 0 (default): derived, 4 x rotor_thrust_max (what the four rotors give).").min(0.0).preset(30.0),
        /// Minimum vertical force demand, N (> 0). Default 0: derived, `0.1 m g`.
        pub fz_min: f64 = 10 => Variable::real(P, 0.0, "N", "Minimum vertical thrust component kept by the tilt limit. 0 (default): derived, 0.1 m g.").min(0.0).preset(1.0),
        /// The heading at which φ_d, θ_d are solved. Default `measured`.
        pub tilt_heading: TiltHeading = 42 => Variable::enumeration_of::<TiltHeading>(P, 2, "The heading at which the desired roll and pitch are solved from the force demand: measured (default: the measured yaw, so the thrust points where the position law asks while the yaw is off) or desired (the paper's: psi_d).").preset(1.0),
    }
}
impl AllocationParams {
    pub fn validate(&self) -> Result<(), String> {
        for (n, v) in [
            ("max_tilt", self.max_tilt),
            ("u1_min", self.u1_min),
            ("u1_max", self.u1_max),
            ("fz_min", self.fz_min),
        ] {
            require(v.is_finite(), n, v, "it must be a finite number.")?;
        }
        require(
            self.max_tilt > 0.0 && self.max_tilt < 1.5,
            "max_tilt",
            self.max_tilt,
            "the tilt limit must lie in (0, 1.5) rad (below 86°).",
        )?;
        require(
            self.u1_min >= 0.0,
            "u1_min",
            self.u1_min,
            "the rotors cannot produce negative total thrust.",
        )?;
        require(
            self.fz_min > 0.0,
            "fz_min",
            self.fz_min,
            "the minimum vertical force must be positive so the thrust direction is defined.",
        )?;
        if self.u1_max <= self.u1_min || self.u1_max <= self.fz_min {
            return Err(format!(
                "Parameter u1_max = {} is invalid: it must exceed u1_min = {} and fz_min = {}.",
                self.u1_max, self.u1_min, self.fz_min
            ));
        }
        Ok(())
    }
}

/// Result of one allocation.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Allocation {
    /// Total thrust u1, N.
    pub u1: f64,
    /// Desired roll φ_d, rad.
    pub phi_d: f64,
    /// Desired pitch θ_d, rad.
    pub theta_d: f64,
    /// The force vector `u1·b3(φ_d, θ_d, ψ_d)` this allocation asks for, N, world frame.
    pub force: [f64; 3],
    /// Whether the vertical minimum or the tilt limit changed the direction.
    pub tilt_limited: bool,
    /// Whether the thrust limits changed the magnitude.
    pub thrust_limited: bool,
}

/// The body z axis `b3(φ, θ, ψ)` of eq. (1) (world frame, unit vector).
#[inline]
pub fn body_z(phi: f64, theta: f64, psi: f64) -> [f64; 3] {
    let (sf, cf) = libm::sincos(phi);
    let (st, ct) = libm::sincos(theta);
    let (sp, cp) = libm::sincos(psi);
    [cf * cp * st + sf * sp, cf * st * sp - cp * sf, ct * cf]
}

/// The body-frame vector `f` in the world frame, `R f` with `R = Rz(ψ) Ry(θ) Rx(φ)` of eq. (1)
/// (its third column is [`body_z`]).
#[inline]
pub fn body_to_world(f: [f64; 3], phi: f64, theta: f64, psi: f64) -> [f64; 3] {
    let (sf, cf) = libm::sincos(phi);
    let (st, ct) = libm::sincos(theta);
    let (sp, cp) = libm::sincos(psi);
    let b1 = [cp * ct, sp * ct, -st];
    let b2 = [cp * st * sf - sp * cf, sp * st * sf + cp * cf, ct * sf];
    let b3 = [cf * cp * st + sf * sp, cf * st * sp - cp * sf, ct * cf];
    std::array::from_fn(|i| b1[i] * f[0] + b2[i] * f[1] + b3[i] * f[2])
}

/// The force (N, world frame) the thrust `u1` (N) produces at the attitude `φ, θ, ψ` (rad):
/// `u1·b3`, fed back to the axis laws (see the module documentation for why).
#[inline]
pub fn applied_forces(u1: f64, phi: f64, theta: f64, psi: f64) -> [f64; 3] {
    let b = body_z(phi, theta, psi);
    [u1 * b[0], u1 * b[1], u1 * b[2]]
}

fn sanitize(v: f64) -> f64 {
    if v.is_nan() {
        0.0
    } else {
        v.clamp(-FORCE_CAP, FORCE_CAP)
    }
}

/// Allocates the virtual forces `f = [u_x, u_y, u_z]` (N, world frame) at the heading `psi`
/// (rad; the measured or the desired yaw, [`TiltHeading`]) with the limits `p` (see the module
/// documentation).
#[inline]
pub fn allocate(f: [f64; 3], psi: f64, p: &AllocationParams) -> Allocation {
    let (mut fx, mut fy, mut fz) = (sanitize(f[0]), sanitize(f[1]), sanitize(f[2]));
    let mut tilt_limited = false;
    if fz < p.fz_min {
        fz = p.fz_min;
        tilt_limited = true;
    }
    let h = (fx * fx + fy * fy).sqrt();
    let h_max = fz * libm::tan(p.max_tilt);
    if h > h_max {
        let s = h_max / h;
        fx *= s;
        fy *= s;
        tilt_limited = true;
    }
    let norm = (fx * fx + fy * fy + fz * fz).sqrt();
    let u1 = norm.clamp(p.u1_min, p.u1_max);
    let thrust_limited = u1 != norm;
    let (sp, cp) = libm::sincos(psi);
    let phi_d = libm::asin(((fx * sp - fy * cp) / norm).clamp(-1.0, 1.0));
    let theta_d = libm::atan2(fx * cp + fy * sp, fz);
    let s = u1 / norm;
    Allocation {
        u1,
        phi_d,
        theta_d,
        force: [fx * s, fy * s, fz * s],
        tilt_limited,
        thrust_limited,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::control::differentiator::testkit::Rng;

    #[test]
    fn exact_inversion_round_trip_inside_the_limits() {
        let p = AllocationParams::preset();
        let mut rng = Rng(0x1234_5678_9abc_def1);
        let mut n = 0;
        while n < 10_000 {
            let f = [
                rng.range(-10.0, 10.0),
                rng.range(-10.0, 10.0),
                rng.range(1.0, 25.0),
            ];
            let tilt = libm::atan2(libm::hypot(f[0], f[1]), f[2]);
            let norm = (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt();
            if tilt >= p.max_tilt || norm >= p.u1_max {
                continue;
            }
            n += 1;
            let psi = rng.range(-3.2, 3.2);
            let a = allocate(f, psi, &p);
            assert!(!a.tilt_limited && !a.thrust_limited);
            let back = applied_forces(a.u1, a.phi_d, a.theta_d, psi);
            for i in 0..3 {
                assert!((back[i] - f[i]).abs() < 1e-12, "{f:?} psi={psi} → {back:?}");
                assert!((a.force[i] - f[i]).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn tilt_and_thrust_limits_hold_at_extreme_inputs() {
        let p = AllocationParams::preset();
        let mut rng = Rng(42);
        let big = [0.0, 1e-3, 1.0, 50.0, 1e4, 1e12, 1e300, f64::INFINITY];
        for _ in 0..20_000 {
            let pick = |r: &mut Rng| {
                let m = big[(r.next() * big.len() as f64) as usize];
                if r.next() < 0.5 {
                    -m
                } else {
                    m
                }
            };
            let f = [pick(&mut rng), pick(&mut rng), pick(&mut rng)];
            let psi = rng.range(-10.0, 10.0);
            let a = allocate(f, psi, &p);
            assert!(
                a.u1.is_finite() && a.phi_d.is_finite() && a.theta_d.is_finite(),
                "{f:?}"
            );
            assert!(a.u1 >= p.u1_min && a.u1 <= p.u1_max, "{f:?}: u1 = {}", a.u1);
            let b = body_z(a.phi_d, a.theta_d, psi);
            let tilt = libm::acos(b[2].clamp(-1.0, 1.0));
            assert!(tilt <= p.max_tilt + 1e-9, "{f:?}: tilt = {tilt}");
            // The commanded force is u1·b3 of the desired attitude.
            let back = applied_forces(a.u1, a.phi_d, a.theta_d, psi);
            for (b, f) in back.iter().zip(&a.force) {
                assert!((b - f).abs() < 1e-9 * (1.0 + a.u1));
            }
        }
        // Horizontal direction is kept when the tilt limit acts.
        let a = allocate([30.0, 40.0, 10.0], 0.0, &p);
        assert!(a.tilt_limited);
        assert!((a.force[1] / a.force[0] - 4.0 / 3.0).abs() < 1e-12);
        assert!((a.force[2] - 10.0).abs() < 1e-12);
        // Thrust saturation keeps the direction.
        let a = allocate([0.0, 0.0, 100.0], 0.0, &p);
        assert!(a.thrust_limited && a.u1 == 30.0 && a.phi_d == 0.0 && a.theta_d == 0.0);
        // NaN demand falls back to a vertical minimum thrust, no NaN out.
        let a = allocate([f64::NAN, f64::NAN, f64::NAN], 0.0, &p);
        assert_eq!((a.u1, a.phi_d, a.theta_d), (p.fz_min, 0.0, 0.0));
    }

    #[test]
    fn the_tilt_solved_at_the_measured_heading_points_the_thrust_at_the_demand() {
        // The vehicle is turned 100 degrees away from psi_d = 0: solved at psi_d, the thrust
        // would point 100 degrees off; solved at the measured yaw it points at the demand.
        let p = AllocationParams::preset();
        let f = [3.0, 1.0, 12.0];
        let psi = 100f64.to_radians();
        let at_measured = allocate(f, psi, &p);
        let b = applied_forces(at_measured.u1, at_measured.phi_d, at_measured.theta_d, psi);
        for i in 0..3 {
            assert!((b[i] - f[i]).abs() < 1e-12, "{b:?}");
        }
        let at_desired = allocate(f, 0.0, &p);
        let b = applied_forces(at_desired.u1, at_desired.phi_d, at_desired.theta_d, psi);
        let cos = (b[0] * f[0] + b[1] * f[1]) / (libm::hypot(b[0], b[1]) * libm::hypot(f[0], f[1]));
        assert!((libm::acos(cos).to_degrees() - 100.0).abs() < 1e-9);
    }

    #[test]
    fn validation_names_the_parameter() {
        let ok = AllocationParams::preset();
        assert!(ok.validate().is_ok());
        let e = AllocationParams { u1_max: 0.0, ..ok }
            .validate()
            .unwrap_err();
        assert!(e.contains("u1_max = 0"), "{e}");
        let e = AllocationParams {
            max_tilt: -0.1,
            ..ok
        }
        .validate()
        .unwrap_err();
        assert!(e.contains("max_tilt = -0.1"), "{e}");
        let e = AllocationParams {
            fz_min: f64::NAN,
            ..ok
        }
        .validate()
        .unwrap_err();
        assert!(e.contains("fz_min = NaN"), "{e}");
        let e = AllocationParams { u1_min: -1.0, ..ok }
            .validate()
            .unwrap_err();
        assert!(e.contains("u1_min = -1"), "{e}");
    }
}
