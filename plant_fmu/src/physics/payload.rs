//! Payload disturbances: the paper's Case 1/Case 2 signals `d_q`, the cable-suspended
//! point-mass pendulum, and the random pushes of the experiment.
//!
//! The pendulum replaces the paper's prescribed `d_q(t)` by the physics it stands for: a
//! point mass m_p on a cable of unstretched length L attached at the quadrotor's centre of
//! mass. The cable is a tension-only spring–damper, T = max(0, k·s + c·ṡ) for stretch s > 0
//! and T = 0 when slack: a cable can pull but never push. Its force T·r̂ (r̂ the unit vector
//! from the quadrotor to the payload) enters the quadrotor's translational dynamics as the
//! acceleration T·r̂/m, exactly where eq. (1) adds `d_q`; the attitude is unaffected,
//! consistent with eq. (1)'s attachment at the centre of mass (the paper: "the attitude
//! system of UAV is not affected by multiple disturbances").

use super::grid;
use super::rng::{streams, Stream};
use std::cell::Cell;

/// The paper's Case 1 payload signals d_q1..d_q3 at absolute time `t` (s), m/s²
/// (section "Numerical results", Case 1).
#[inline]
pub fn paper_case1(t: f64) -> [f64; 3] {
    [
        -1.6 * libm::sin(0.1 * t) + 0.8 * libm::sin(0.44 * t),
        1.5 * libm::sin(0.4 * t) + 1.5 * libm::cos(0.7 * t),
        libm::cos(0.7 * t),
    ]
}

/// The paper's Case 2 payload signals at absolute time `t` (s), m/s² (Case 2).
#[inline]
pub fn paper_case2(t: f64) -> [f64; 3] {
    [
        -1.5 * libm::sin(0.2 * t) + 0.7 * libm::cos(0.6 * t),
        2.0 * libm::sin(t),
        2.0 * libm::cos(0.3 * t),
    ]
}

/// The paper's payload signals as sums of `amp·sin(ωt)` / `amp·cos(ωt)` terms, evaluated by the
/// angle-addition formula around an anchor time: `sin(ω(t0+δ)) = sin ωt0 cos ωδ + cos ωt0 sin ωδ`
/// with `cos ωδ`, `sin ωδ` from their Taylor series (anchors on a fixed 1 ms grid, |ωδ| ≤ 1e−3,
/// so the truncation — x⁶/720 and x⁷/5040 — is below 2e−21). One sin/cos pair per
/// frequency per anchor (about once per 1 ms step) instead of one call per term and stage time:
/// the same values as [`paper_case1`]/[`paper_case2`] to 1.3e−14 m/s² over 60 s (the libm calls round
/// ω·t first, an error of ω·t·2^−53 that the anchor shares), measured in the tests.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PaperSignal {
    /// Which case's terms [`PaperSignal::at`] sums.
    case: PaperCase,
    /// The four frequencies ω, rad/s.
    omega: [f64; 4],
    /// Anchor index k (anchor time t0 = k·ANCHOR_WINDOW) and sin ωt0, cos ωt0 per frequency;
    /// NaN before the first evaluation. The anchor is a function of t alone (not of the
    /// history), so a restored FMU state continues bit for bit.
    k: f64,
    t0: f64,
    sin0: [f64; 4],
    cos0: [f64; 4],
}

/// The paper's two payload signals.
#[derive(Clone, Copy, Debug, PartialEq)]
enum PaperCase {
    One,
    Two,
}

/// Anchors sit at multiples of this, s: t0 = floor(t/W)·W, so 0 ≤ t − t0 < W.
pub const ANCHOR_WINDOW: f64 = 1e-3;

impl PaperSignal {
    fn new(case: PaperCase, omega: [f64; 4]) -> Self {
        Self {
            case,
            omega,
            k: f64::NAN,
            t0: f64::NAN,
            sin0: [0.0; 4],
            cos0: [0.0; 4],
        }
    }

    /// Case 1: −1.6 sin(0.1t) + 0.8 sin(0.44t), 1.5 sin(0.4t) + 1.5 cos(0.7t), cos(0.7t).
    pub fn case1() -> Self {
        Self::new(PaperCase::One, [0.1, 0.44, 0.4, 0.7])
    }

    /// Case 2: −1.5 sin(0.2t) + 0.7 cos(0.6t), 2 sin(t), 2 cos(0.3t).
    pub fn case2() -> Self {
        Self::new(PaperCase::Two, [0.2, 0.6, 1.0, 0.3])
    }

    /// The signal at `t` (s), from the anchor floor(t/W)·W (computed when it changes), m/s².
    #[inline]
    pub fn at(&mut self, t: f64) -> [f64; 3] {
        self.anchor_for(t);
        let [v, _] = self.eval([t - self.t0; 2]);
        v
    }

    /// [`PaperSignal::at`] of two times, `(at(t1), at(t2))` (the two evaluated together when
    /// they share an anchor).
    #[inline]
    pub fn at2(&mut self, t1: f64, t2: f64) -> ([f64; 3], [f64; 3]) {
        self.anchor_for(t1);
        if !self.anchored(t2) {
            let [v1, _] = self.eval([t1 - self.t0; 2]);
            return (v1, self.at(t2));
        }
        let [v1, v2] = self.eval([t1 - self.t0, t2 - self.t0]);
        (v1, v2)
    }

    /// Whether `t` (s) belongs to the current anchor: floor(t/W) = k exactly when
    /// k ≤ t/W < k + 1 (k integral), the test without the floor. NaN (no anchor yet, or t
    /// not finite) fails it.
    #[inline(always)]
    fn anchored(&self, t: f64) -> bool {
        let x = t * (1.0 / ANCHOR_WINDOW);
        self.k <= x && x < self.k + 1.0
    }

    /// Moves the anchor to `t`'s (s) if it is not there.
    #[inline(always)]
    fn anchor_for(&mut self, t: f64) {
        if !self.anchored(t) {
            self.anchor(grid::floor(t * (1.0 / ANCHOR_WINDOW)));
        }
    }

    /// The signal at the two times t0 + δ of `d` = [δ1, δ2] (s), as lanes of the same
    /// operations (one pair of them a vector instruction).
    #[inline(always)]
    fn eval(&self, d: [f64; 2]) -> [[f64; 3]; 2] {
        // sin ωt or cos ωt of frequency i: sin ωt0 cos ωδ + cos ωt0 sin ωδ or
        // cos ωt0 cos ωδ − sin ωt0 sin ωδ.
        #[inline(always)]
        fn lane(omega: f64, s0: f64, c0: f64, sine: bool, d: f64) -> f64 {
            let x = omega * d;
            let x2 = x * x;
            let c = 1.0 - x2 * (0.5 - x2 * (1.0 / 24.0));
            let s = x * (1.0 - x2 * (1.0 / 6.0 - x2 * (1.0 / 120.0)));
            if sine {
                s0 * c + c0 * s
            } else {
                c0 * c - s0 * s
            }
        }
        let term = |i: usize, sine: bool| -> [f64; 2] {
            let (w, s0, c0) = (self.omega[i], self.sin0[i], self.cos0[i]);
            [lane(w, s0, c0, sine, d[0]), lane(w, s0, c0, sine, d[1])]
        };
        // Each axis sums its terms from 0 in the order the formulas print them.
        let mut out = [[0.0; 3]; 2];
        match self.case {
            PaperCase::One => {
                let (a, b, c, e) = (term(0, true), term(1, true), term(2, true), term(3, false));
                for (o, l) in out.iter_mut().zip(0..2) {
                    o[0] += -1.6 * a[l];
                    o[0] += 0.8 * b[l];
                    o[1] += 1.5 * c[l];
                    o[1] += 1.5 * e[l];
                    o[2] += 1.0 * e[l];
                }
            }
            PaperCase::Two => {
                let (a, b, c, e) = (term(0, true), term(1, false), term(2, true), term(3, false));
                for (o, l) in out.iter_mut().zip(0..2) {
                    o[0] += -1.5 * a[l];
                    o[0] += 0.7 * b[l];
                    o[1] += 2.0 * c[l];
                    o[2] += 2.0 * e[l];
                }
            }
        }
        out
    }

    /// Moves the anchor to index `k` (t0 = k·W) with its sin ωt0, cos ωt0 from libm.
    #[inline(never)]
    fn anchor(&mut self, k: f64) {
        self.k = k;
        self.t0 = k * ANCHOR_WINDOW;
        for i in 0..4 {
            (self.sin0[i], self.cos0[i]) = libm::sincos(self.omega[i] * self.t0);
        }
    }
}

/// The cable between the quadrotor (position `q`, velocity `vq`) and the payload (`p`, `vp`),
/// world frame, m and m/s. Returns (tension T ≥ 0 in N, force on the quadrotor T·r̂ in N);
/// the payload feels the opposite force.
#[inline]
pub fn cable(
    q: &[f64; 3],
    vq: &[f64; 3],
    p: &[f64; 3],
    vp: &[f64; 3],
    length: f64,
    stiffness: f64,
    damping: f64,
) -> (f64, [f64; 3]) {
    let r = [p[0] - q[0], p[1] - q[1], p[2] - q[2]];
    let dist = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt();
    // Slack (including the degenerate dist = 0, which implies slack since L > 0).
    if dist <= length {
        return (0.0, [0.0; 3]);
    }
    let inv = 1.0 / dist;
    let n = [r[0] * inv, r[1] * inv, r[2] * inv];
    let stretch_rate = n[0] * (vp[0] - vq[0]) + n[1] * (vp[1] - vq[1]) + n[2] * (vp[2] - vq[2]);
    let t = (stiffness * (dist - length) + damping * stretch_rate).max(0.0);
    (t, [t * n[0], t * n[1], t * n[2]])
}

/// One push: force `force·(cos α, sin α, 0)` N on the substeps with grid index in
/// [start, start + len).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Push {
    start: i64,
    fx: f64,
    fy: f64,
}

/// The push schedule, drawn once from the seed at construction.
///
/// Start times are uniform in [onset, onset + window] and rounded to the solver grid, and
/// the duration is rounded to whole substeps (at least one): a push then switches exactly
/// at substep boundaries, so RK4 never straddles a discontinuity, and what the outputs show
/// at a communication point is exactly what the next substep applies.
#[derive(Clone, Debug)]
pub struct Pushes {
    /// Sorted by start index.
    pushes: Vec<Push>,
    /// Duration in substeps.
    len: i64,
    /// The last force looked up and the grid indices [from, to) over which the same pushes
    /// are active, so the same sum: consecutive substeps reuse it instead of two binary
    /// searches (the value is the one [`Pushes::force`] computes, bit for bit).
    last: Cell<(i64, i64, [f64; 3])>,
}

/// Two schedules are equal when their pushes are (the lookup cache is no part of it).
impl PartialEq for Pushes {
    fn eq(&self, other: &Self) -> bool {
        self.pushes == other.pushes && self.len == other.len
    }
}

impl Pushes {
    /// `count` pushes of `force` N lasting `duration` s, starts uniform in
    /// [onset, onset + window] s, on the solver grid `origin + k·step`.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        seed: i32,
        count: i32,
        force: f64,
        duration: f64,
        onset: f64,
        window: f64,
        origin: f64,
        step: f64,
    ) -> Self {
        let times = Stream::new(seed, streams::PUSH_TIME);
        let dirs = Stream::new(seed, streams::PUSH_DIRECTION);
        let mut pushes: Vec<Push> = (0..count.max(0) as i64)
            .map(|i| {
                let t = onset + window * times.uniform(i);
                let alpha = std::f64::consts::TAU * dirs.uniform(i);
                Push {
                    start: libm::round((t - origin) / step) as i64,
                    fx: force * libm::cos(alpha),
                    fy: force * libm::sin(alpha),
                }
            })
            .collect();
        pushes.sort_by_key(|p| p.start);
        Self {
            pushes,
            len: (libm::round(duration / step) as i64).max(1),
            // An empty range: no index hits it.
            last: Cell::new((0, 0, [0.0; 3])),
        }
    }

    /// The total push force during substep `k` of the solver grid, N (horizontal).
    /// O(log n): the active pushes are those starting in (k − len, k].
    #[inline]
    pub fn force(&self, k: i64) -> [f64; 3] {
        if self.pushes.is_empty() {
            return [0.0; 3];
        }
        let (from, to, f) = self.last.get();
        if from <= k && k < to {
            return f;
        }
        let (f, from, to) = self.force_and_range(k);
        self.last.set((from, to, f));
        f
    }

    /// The force during substep `k` (the sum, in start order, of the pushes active then),
    /// and the grid indices [from, to) around `k` over which the same pushes are active:
    /// from the last start or end at or before `k` to the first one after it.
    fn force_and_range(&self, k: i64) -> ([f64; 3], i64, i64) {
        let lo = self
            .pushes
            .partition_point(|p| p.start <= k.saturating_sub(self.len));
        let hi = self.pushes.partition_point(|p| p.start <= k);
        let mut f = [0.0; 3];
        for p in &self.pushes[lo..hi.max(lo)] {
            f[0] += p.fx;
            f[1] += p.fy;
        }
        let p = &self.pushes;
        // Pushes lo.. end after k (the earliest first); pushes hi.. start after k.
        let next_end = p
            .get(lo)
            .map_or(i64::MAX, |q| q.start.saturating_add(self.len));
        let next_start = p.get(hi).map_or(i64::MAX, |q| q.start);
        let last_end = lo
            .checked_sub(1)
            .map_or(i64::MIN, |i| p[i].start.saturating_add(self.len));
        let last_start = hi.checked_sub(1).map_or(i64::MIN, |i| p[i].start);
        (f, last_end.max(last_start), next_end.min(next_start))
    }

    /// The push force at time `t` (s): that of the grid interval containing `t`.
    #[inline]
    pub fn force_at(&self, t: f64, origin: f64, step: f64) -> [f64; 3] {
        if self.pushes.is_empty() {
            return [0.0; 3];
        }
        self.force(grid::floor_index(t, origin, step))
    }

    /// Start times of the pushes on the grid `origin + k·step`, s (for tests and logs).
    pub fn start_times(&self, origin: f64, step: f64) -> Vec<f64> {
        self.pushes
            .iter()
            .map(|p| grid::time_of(origin, step, p.start))
            .collect()
    }

    /// The rounded push duration, s.
    pub fn duration(&self, step: f64) -> f64 {
        self.len as f64 * step
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_signals_are_the_printed_formulas() {
        for i in 0..1000 {
            let t = i as f64 * 0.0731;
            let c1 = paper_case1(t);
            assert_eq!(c1[0], -1.6 * libm::sin(0.1 * t) + 0.8 * libm::sin(0.44 * t));
            assert_eq!(c1[1], 1.5 * libm::sin(0.4 * t) + 1.5 * libm::cos(0.7 * t));
            assert_eq!(c1[2], libm::cos(0.7 * t));
            let c2 = paper_case2(t);
            assert_eq!(c2[0], -1.5 * libm::sin(0.2 * t) + 0.7 * libm::cos(0.6 * t));
            assert_eq!(c2[1], 2.0 * libm::sin(t));
            assert_eq!(c2[2], 2.0 * libm::cos(0.3 * t));
        }
        // Spot values (hand-computed).
        assert!((paper_case1(0.0)[1] - 1.5).abs() < 1e-15);
        assert!((paper_case2(0.0)[0] - 0.7).abs() < 1e-15);
        assert!((paper_case2(std::f64::consts::FRAC_PI_2)[1] - 2.0).abs() < 1e-15);
    }

    /// The anchored evaluation against the printed formulas at the stage times of 60 s of 1e−4 s
    /// RK4 substeps (grid points and midpoints), and after jumps backwards and forwards.
    #[test]
    fn anchored_signals_match_the_formulas() {
        let h = 1e-4;
        for (mut sig, f) in [
            (PaperSignal::case1(), paper_case1 as fn(f64) -> [f64; 3]),
            (PaperSignal::case2(), paper_case2 as fn(f64) -> [f64; 3]),
        ] {
            let mut worst = 0.0_f64;
            let mut times = Vec::new();
            for k in 0..600_000i64 {
                let ta = grid::time_of(0.0, h, k);
                let tb = grid::time_of(0.0, h, k + 1);
                times.extend([ta, ta + 0.5 * (tb - ta), tb]);
            }
            times.extend([3.0, 1.0, 59.0, 59.0005, 0.0]);
            for &t in &times {
                let (a, b) = (sig.at(t), f(t));
                for i in 0..3 {
                    worst = worst.max((a[i] - b[i]).abs());
                }
            }
            eprintln!("anchored paper signal vs the formulas over 60 s: max |difference| {worst:.2e} m/s2");
            assert!(worst < 3e-14, "{worst}");
        }
    }

    /// The table-driven form the anchored evaluation had (per term: axis, frequency, amplitude,
    /// cosine?), summed in table order: what [`PaperSignal::at`] must give bit for bit.
    fn table_signal(case1: bool, t: f64) -> [f64; 3] {
        // Per term: (axis, frequency index, amplitude, cosine?).
        type Terms = &'static [(usize, usize, f64, bool)];
        let (omega, terms): ([f64; 4], Terms) = if case1 {
            (
                [0.1, 0.44, 0.4, 0.7],
                &[
                    (0, 0, -1.6, false),
                    (0, 1, 0.8, false),
                    (1, 2, 1.5, false),
                    (1, 3, 1.5, true),
                    (2, 3, 1.0, true),
                ],
            )
        } else {
            (
                [0.2, 0.6, 1.0, 0.3],
                &[
                    (0, 0, -1.5, false),
                    (0, 1, 0.7, true),
                    (1, 2, 2.0, false),
                    (2, 3, 2.0, true),
                ],
            )
        };
        let t0 = grid::floor(t * (1.0 / ANCHOR_WINDOW)) * ANCHOR_WINDOW;
        let d = t - t0;
        let rot: Vec<(f64, f64)> = omega
            .iter()
            .map(|&w| {
                let (s0, c0) = libm::sincos(w * t0);
                let x = w * d;
                let x2 = x * x;
                let c = 1.0 - x2 * (0.5 - x2 * (1.0 / 24.0));
                let s = x * (1.0 - x2 * (1.0 / 6.0 - x2 * (1.0 / 120.0)));
                (s0 * c + c0 * s, c0 * c - s0 * s)
            })
            .collect();
        let mut out = [0.0; 3];
        for &(axis, k, amp, cos) in terms {
            out[axis] += amp * if cos { rot[k].1 } else { rot[k].0 };
        }
        out
    }

    #[test]
    fn anchored_signals_are_the_table_form_bit_for_bit() {
        let h = 1e-4;
        for case1 in [true, false] {
            let mut sig = if case1 {
                PaperSignal::case1()
            } else {
                PaperSignal::case2()
            };
            for k in (0..600_000i64).step_by(7).chain([599_999, 3, 0]) {
                let ta = grid::time_of(0.0, h, k);
                let tb = grid::time_of(0.0, h, k + 1);
                for t in [ta, ta + 0.5 * (tb - ta), tb] {
                    let (a, b) = (sig.at(t), table_signal(case1, t));
                    assert_eq!(a.map(f64::to_bits), b.map(f64::to_bits), "t = {t}");
                }
            }
        }
    }

    #[test]
    fn cable_pulls_only_when_taut() {
        let q = [0.0; 3];
        let v0 = [0.0; 3];
        // Taut by 1 mm straight below: tension k·s = 4 N, pulling the quadrotor down.
        let (t, f) = cable(&q, &v0, &[0.0, 0.0, -0.501], &v0, 0.5, 4000.0, 1.0);
        assert!((t - 4.0).abs() < 1e-9);
        assert!((f[2] + 4.0).abs() < 1e-9 && f[0] == 0.0);
        // Slack: no force, whatever the velocities.
        let (t, f) = cable(
            &q,
            &v0,
            &[0.0, 0.0, -0.3],
            &[0.0, 0.0, -10.0],
            0.5,
            4000.0,
            1.0,
        );
        assert_eq!((t, f), (0.0, [0.0; 3]));
        // Coincident points (slack, no division by zero).
        assert_eq!(cable(&q, &v0, &q, &v0, 0.5, 4000.0, 1.0).0, 0.0);
        // Taut but closing fast: the damper would push, the cable does not.
        let (t, _) = cable(
            &q,
            &v0,
            &[0.0, 0.0, -0.501],
            &[0.0, 0.0, 10.0],
            0.5,
            4000.0,
            1.0,
        );
        assert_eq!(t, 0.0);
        // Opening: the damper adds tension.
        let (t, _) = cable(
            &q,
            &v0,
            &[0.0, 0.0, -0.501],
            &[0.0, 0.0, -1.0],
            0.5,
            4000.0,
            1.0,
        );
        assert!((t - 5.0).abs() < 1e-9);
    }

    #[test]
    fn pushes_schedule() {
        let h = 1e-4;
        let p = Pushes::new(1, 50, 1.0, 0.2, 10.0, 30.0, 0.0, h);
        let starts = p.start_times(0.0, h);
        assert_eq!(starts.len(), 50);
        assert!(starts.windows(2).all(|w| w[0] <= w[1]));
        assert!(starts
            .iter()
            .all(|&t| (10.0 - 1e-9..=40.0 + 1e-9).contains(&t)));
        assert!((p.duration(h) - 0.2).abs() < 1e-12);
        // Reproducible; another seed differs.
        assert_eq!(p, Pushes::new(1, 50, 1.0, 0.2, 10.0, 30.0, 0.0, h));
        assert_ne!(p, Pushes::new(2, 50, 1.0, 0.2, 10.0, 30.0, 0.0, h));
        // Force = sum of the active pushes, by brute force.
        let mut seen_active = 0;
        for k in (90_000..410_000).step_by(37) {
            let f = p.force(k);
            let mut g = [0.0; 3];
            for pu in &p.pushes {
                if pu.start <= k && k < pu.start + p.len {
                    g[0] += pu.fx;
                    g[1] += pu.fy;
                }
            }
            assert!((f[0] - g[0]).abs() < 1e-12 && (f[1] - g[1]).abs() < 1e-12);
            assert_eq!(f[2], 0.0);
            if g != [0.0; 3] {
                seen_active += 1;
            }
        }
        assert!(seen_active > 100);
        // The cached lookup equals the search, bit for bit: forwards substep by substep,
        // backwards, and jumping about; and pushes overlapping (several active at once).
        for q in [
            p.clone(),
            Pushes::new(3, 400, 0.7, 0.05, 10.0, 20.0, 0.0, h),
        ] {
            let fresh = |k: i64| q.force_and_range(k).0;
            let bits = |f: [f64; 3]| f.map(f64::to_bits);
            for k in (90_000..410_000).chain((90_000..110_000).rev()) {
                assert_eq!(bits(q.force(k)), bits(fresh(k)), "substep {k}");
            }
            let mut s: u64 = 77;
            for _ in 0..20_000 {
                s = s
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                let k = 80_000 + (s >> 33) as i64 % 340_000;
                assert_eq!(bits(q.force(k)), bits(fresh(k)), "substep {k}");
                let (_, from, to) = q.force_and_range(k);
                assert!(from <= k && k < to);
                // The same pushes over the whole range: the same force at both ends.
                if from > i64::MIN {
                    assert_eq!(bits(fresh(from)), bits(fresh(k)));
                }
                assert_eq!(bits(fresh(to - 1)), bits(fresh(k)));
            }
        }
        // A single push has magnitude push_force.
        let one = Pushes::new(5, 1, 2.5, 0.2, 0.0, 0.0, 0.0, h);
        let f = one.force(0);
        assert!(((f[0] * f[0] + f[1] * f[1]).sqrt() - 2.5).abs() < 1e-12);
        assert_eq!(one.force(-1), [0.0; 3]);
        assert_eq!(one.force(2000), [0.0; 3]);
        assert_ne!(one.force(1999), [0.0; 3]);
        // None at all.
        assert_eq!(
            Pushes::new(1, 0, 1.0, 0.2, 0.0, 30.0, 0.0, h).force(5),
            [0.0; 3]
        );
    }
}
