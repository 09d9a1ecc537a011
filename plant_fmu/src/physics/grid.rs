//! Absolute time grids `t_k = origin + k·period`.
//!
//! The integrator's substeps, the white-noise hold intervals, the Dryden samples, the
//! sensor-noise samples and the push windows all live on grids anchored at a fixed
//! origin, so the plant's trajectory cannot depend on how the importer splits time.
//!
//! Communication points computed by an importer carry rounding error (a master that
//! accumulates `t += 0.001` drifts by ~1e-13 s per step), so a time within
//! [`REL_TOL`] (relative to the number of periods from the origin, but never less than
//! `REL_TOL` of one period, and never more than [`MAX_TOL`] of one period) of a grid
//! point is treated as *on* that grid point.

/// Relative tolerance for "on a grid point" (the brief's 1e-9).
pub const REL_TOL: f64 = 1e-9;
/// Upper bound of the tolerance in periods, so that very long runs never merge substeps.
pub const MAX_TOL: f64 = 1e-3;

/// The time of grid point `k`: one multiplication and one addition, so it depends on `k`
/// only — never on how `k` was reached.
#[inline]
pub fn time_of(origin: f64, period: f64, k: i64) -> f64 {
    origin + (k as f64) * period
}

/// `Some(k)` when `t` is within tolerance of grid point `k`.
#[inline]
pub fn snap(t: f64, origin: f64, period: f64) -> Option<i64> {
    let r = (t - origin) / period;
    let n = r.round();
    let tol = (REL_TOL * r.abs().max(1.0)).min(MAX_TOL);
    if (r - n).abs() <= tol {
        Some(n as i64)
    } else {
        None
    }
}

/// The index of the grid interval `[t_k, t_{k+1})` containing `t` (right-continuous: a
/// time within tolerance of `t_k` belongs to interval `k`).
#[inline]
pub fn floor_index(t: f64, origin: f64, period: f64) -> i64 {
    match snap(t, origin, period) {
        Some(k) => k,
        None => ((t - origin) / period).floor() as i64,
    }
}

/// `t ≥ t0` with the same tolerance (used for the disturbance onset).
#[inline]
pub fn reached(t: f64, t0: f64) -> bool {
    t >= t0 - REL_TOL * t0.abs().max(t.abs()).max(1e-3)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn accumulated_times_snap_to_the_grid() {
        let h = 1e-4;
        let mut t = 0.0;
        for n in 1..=200_000i64 {
            t += 1e-3; // the importer's accumulated time, drifting by rounding
            let k = snap(t, 0.0, h).expect("accumulated time is within tolerance");
            assert_eq!(k, 10 * n);
            assert_eq!(floor_index(t, 0.0, h), 10 * n);
        }
    }

    #[test]
    fn off_grid_times_do_not_snap() {
        let h = 1e-4;
        assert_eq!(snap(0.5e-4, 0.0, h), None);
        assert_eq!(floor_index(0.5e-4, 0.0, h), 0);
        assert_eq!(floor_index(1.00001e-4, 0.0, h), 1);
        assert_eq!(floor_index(0.99999e-4, 0.0, h), 0);
        assert_eq!(floor_index(-0.5e-4, 0.0, h), -1);
        // Just below a grid point but within tolerance: belongs to the next interval.
        assert_eq!(floor_index(3.0 - 1e-15, 0.0, 0.1), 30);
        // Far away (1e5 s): the tolerance is capped at 1e-3 periods.
        assert_eq!(snap(1e5 + 0.2e-4, 0.0, h), None);
        assert_eq!(snap(1e5 + 1e-9, 0.0, h), Some(1_000_000_000));
    }

    #[test]
    fn nonzero_origin() {
        let o = 12.345;
        let h = 1e-4;
        for k in [0i64, 1, 17, 123_456] {
            let t = time_of(o, h, k);
            assert_eq!(snap(t, o, h), Some(k));
        }
    }

    #[test]
    fn reached_is_tolerant() {
        assert!(reached(20.0, 20.0));
        assert!(reached(20.0 - 1e-12, 20.0));
        assert!(!reached(20.0 - 1e-6, 20.0));
        assert!(reached(0.0, 0.0));
        assert!(!reached(-1e-6, 0.0));
    }
}
