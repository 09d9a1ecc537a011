//! Reference trajectories of the paper, analytic position, velocity and acceleration per axis
//! (world frame, z up), desired yaw `ψ_d = 0`.
//!
//! | index | name     | reference                                                            |
//! |-------|----------|----------------------------------------------------------------------|
//! | 1     | external | the controller's reference inputs, through `reference_filter`        |
//! | 2     | case1    | eq. (35): `x_d = 5 sin(t/3)`, `y_d = −5 sin(t/3) cos(t/3)`, `z_d = 0.7 t` |
//! | 3     | case2    | helix: `x_d = 5 sin(t/3)`, `y_d = 5 cos(t/3)`, `z_d = 0.8 t`          |
//! | 4     | hover    | `[0, 0, 1]` m, the flight experiment                                 |
//!
//! Time `t` is the simulation time in seconds, as in the paper (its trajectories start at
//! `t = 0`); a simulation starting at `t0 ≠ 0` sees the trajectory from `t0` on.
//!
//! **Hover.** The experiment's vehicle "continuously climbs up to the desired height"; the paper
//! gives no climb profile, so the reference is the constant point `[0, 0, 1]` m with zero
//! velocity and acceleration. The climb from the ground is then whatever the closed loop does
//! with a 1 m step (limited by the tilt and thrust limits); a shaped climb can be fed through
//! the external reference.
//!
//! **Case 2 start (errata item 11).** The paper starts every case from `[0, 0, 0]`, which is
//! 5 m off the helix in y (`y_d(0) = 5`); this module does not hide that.

use super::law::AxisReference;

/// A reference point: one [`AxisReference`] per axis (x, y, z) and the desired yaw (rad).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ReferencePoint {
    pub axes: [AxisReference; 3],
    /// Desired yaw ψ_d, rad.
    pub psi: f64,
}

fmi2::enumeration! {
    /// Which reference the controller follows (an FMI enumeration, 1-based).
    #[derive(Default)]
    Trajectory, "trajectory", "Trajectory", "The reference the controller follows." {
        /// The reference inputs of the controller, through the
        /// [reference filter](super::reference_filter) (default: positions only).
        External = 1, "external", "The reference inputs x_ref ... psi_ref, through reference_filter (default third_order: positions only, velocity and acceleration derived).";
        /// Eq. (35), the paper's Case 1 "spiral" (a figure-eight climbing at 0.7 m/s).
        #[default]
        Case1 = 2, "case1", "Paper Case 1, eq. (35): x = 5 sin(t/3), y = -5 sin(t/3) cos(t/3), z = 0.7 t.";
        /// The paper's Case 2 cylindrical helix, radius 5 m, climbing at 0.8 m/s.
        Case2 = 3, "case2", "Paper Case 2 helix: x = 5 sin(t/3), y = 5 cos(t/3), z = 0.8 t.";
        /// Constant `[0, 0, 1]` m (the flight experiment).
        Hover = 4, "hover", "The flight experiment: hover at [0, 0, 1] m.";
    }
}

impl Trajectory {
    /// The analytic reference at time `t` (s), or `None` for [`Trajectory::External`].
    pub fn evaluate(self, t: f64) -> Option<ReferencePoint> {
        let ax = |pos, vel, acc| AxisReference { pos, vel, acc };
        let w = 1.0 / 3.0;
        let axes = match self {
            Trajectory::External => return None,
            Trajectory::Case1 => {
                let (s, c) = (w * t).sin_cos();
                // y_d = −5 sin(t/3) cos(t/3) = −2.5 sin(2t/3).
                let (s2, c2) = (2.0 * w * t).sin_cos();
                [
                    ax(5.0 * s, 5.0 * w * c, -5.0 * w * w * s),
                    ax(-2.5 * s2, -5.0 * w * c2, 10.0 * w * w * s2),
                    ax(0.7 * t, 0.7, 0.0),
                ]
            }
            Trajectory::Case2 => {
                let (s, c) = (w * t).sin_cos();
                [
                    ax(5.0 * s, 5.0 * w * c, -5.0 * w * w * s),
                    ax(5.0 * c, -5.0 * w * s, -5.0 * w * w * c),
                    ax(0.8 * t, 0.8, 0.0),
                ]
            }
            Trajectory::Hover => [ax(0.0, 0.0, 0.0), ax(0.0, 0.0, 0.0), ax(1.0, 0.0, 0.0)],
        };
        Some(ReferencePoint { axes, psi: 0.0 })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn indices_and_names_round_trip() {
        for t in Trajectory::ALL {
            assert_eq!(Trajectory::from_index(t.index()), Some(t));
            assert_eq!(Trajectory::from_name(t.name()), Some(t));
        }
        assert_eq!(Trajectory::External.index(), 1);
        assert_eq!(Trajectory::Hover.index(), 4);
        assert_eq!(Trajectory::from_index(0), None);
        assert_eq!(Trajectory::from_index(5), None);
        assert!(Trajectory::External.evaluate(1.0).is_none());
    }

    #[test]
    fn positions_are_the_papers_formulas() {
        let t = 2.7;
        let p = Trajectory::Case1.evaluate(t).unwrap();
        assert!((p.axes[0].pos - 5.0 * (t / 3.0).sin()).abs() < 1e-14);
        assert!((p.axes[1].pos + 5.0 * (t / 3.0).sin() * (t / 3.0).cos()).abs() < 1e-14);
        assert!((p.axes[2].pos - 0.7 * t).abs() < 1e-14);
        let p = Trajectory::Case2.evaluate(t).unwrap();
        assert!((p.axes[1].pos - 5.0 * (t / 3.0).cos()).abs() < 1e-14);
        assert!((p.axes[2].pos - 0.8 * t).abs() < 1e-14);
        let p = Trajectory::Hover.evaluate(t).unwrap();
        assert_eq!(p.axes[2].pos, 1.0);
        assert_eq!(p.psi, 0.0);
    }

    #[test]
    fn derivatives_match_central_differences() {
        let h = 1e-5;
        for traj in [Trajectory::Case1, Trajectory::Case2, Trajectory::Hover] {
            for k in 0..50 {
                let t = 0.37 * k as f64;
                let p = traj.evaluate(t).unwrap();
                let a = traj.evaluate(t + h).unwrap();
                let b = traj.evaluate(t - h).unwrap();
                for i in 0..3 {
                    let vel_fd = (a.axes[i].pos - b.axes[i].pos) / (2.0 * h);
                    let acc_fd = (a.axes[i].vel - b.axes[i].vel) / (2.0 * h);
                    assert!(
                        (vel_fd - p.axes[i].vel).abs() < 1e-8,
                        "{traj:?} axis {i} t={t}"
                    );
                    assert!(
                        (acc_fd - p.axes[i].acc).abs() < 1e-8,
                        "{traj:?} axis {i} t={t}"
                    );
                }
            }
        }
    }
}
