//! Robust versions of the weight update (22) of the ESO-RBF law, selected by the
//! `adaptive_law` parameter, and an optional parameter-space projection of the weights.
//!
//! Notation as in [`super::eso_rbf`]: per axis `s = QᵀΞΘ = Ξ12 q + Ξ22 q̇` (m·s), `h = h([q, q̇])`
//! the hidden layer (dimensionless), `u` the virtual control (N), `Ŵ` the weights (1/kg),
//! `Ŵ0 = G_nom·h(0)/‖h(0)‖²` the initial weights (`Ĝ = G_nom` at zero error), `dt` the sample
//! period (s) and `γ` the adaptation gain. Every law is one step per sample; the explicit or
//! semi-implicit order of [`super::eso_rbf::Adaptation`] applies to all of them unchanged.
//!
//! ```text
//! paper           Ŵ ← Ŵ − dt·γ·s·u·h                                           eq. (22)
//! e_modification  Ŵ ← Ŵ0 + (Ŵ − dt·γ·s·u·h − Ŵ0) / (1 + dt·γ·ν·|s|)
//! normalized      Ŵ ← Ŵ − dt·γ·s·u·h / m²,   m² = 1 + ‖h‖²·u²/ū²
//! ```
//!
//! after which, for every law alike, `‖Ŵ‖` is capped at `weight_norm_max` and
//! `Ĝ = Ŵᵀh` is projected onto `[g_hat_min, g_hat_max]` along `h` (errata item 9). With
//! `weight_projection = true` the weights are finally projected onto the ball
//! `‖Ŵ − Ŵ0‖ ≤ M` (`M = weight_projection_radius`).
//!
//! **e-modification** (K. S. Narendra, A. M. Annaswamy, "A new adaptive law for robust
//! adaptation without persistent excitation", IEEE Trans. Automatic Control 32(2), 1987,
//! pp. 134–145): the leakage `−γ·ν·|e|·Ŵ` of the original, with the tracking-error signal
//! `e = s`, is centred on `Ŵ0` instead of 0 (Ioannou & Sun 1996, §8.4.1, allow any prior
//! estimate as the centre of the leakage): leaking towards 0 would pull `Ĝ` towards 0, whereas
//! here the gain that cancels the lumped disturbance is the ESO's own nominal `b0 = G_nom`
//! ([`super::eso_rbf`]'s measured caveat). `ν` (N·kg: `ν·|s|·Ŵ` has the unit of `s·u·h`
//! whatever the unit of `s`, since Ŵ is in 1/kg and u in N) weighs the leakage against the
//! gradient `s·u·h`. The leakage is discretised by backward Euler (the division above), so it
//! contracts `Ŵ − Ŵ0` for any `|s|`, however large; forward
//! Euler would overshoot and diverge once `dt·γ·ν·|s| > 2` (with `γ = 1000`, `ν = 100` that is
//! `|s| > 0.02 m·s`, an ordinary transient). The leakage vanishes with the error, so unlike
//! σ-modification it does not bias the estimate at zero error.
//!
//! **Normalised gradient** (P. A. Ioannou, J. Sun, *Robust Adaptive Control*, Prentice Hall
//! 1996, ch. 8, §8.5.2, the normalising signal `m² = 1 + n_s²`, `n_s² = αφᵀφ`): the regressor
//! of (22) is `φ = h·u`, and `α = 1/ū²` with the reference force `ū`
//! (`normalization_force`, N). The normalisation bounds the step by `γ·|s|·ū/(2‖h‖)·dt`
//! independently of `u`, which is exactly the term that makes the paper's weight loop high-gain
//! on z (`u ≈ mg`: the effective gain there is `γ/(1 + ‖h‖²(mg)²/ū²) ≈ γ/600` for `ū = 1 N`)
//! while leaving x and y (`u ≈ 0`) almost untouched.
//!
//! **Parameter projection** (Ioannou & Sun 1996, §8.5.5 / §4.11.3, projection onto a closed
//! convex set; in discrete time the orthogonal projection after each step): the set is the ball
//! `S = {Ŵ : ‖Ŵ − Ŵ0‖ ≤ M}`, whose Euclidean projection is the radial one
//! `Ŵ ← Ŵ0 + M·(Ŵ − Ŵ0)/‖Ŵ − Ŵ0‖` whenever `‖Ŵ − Ŵ0‖ > M`. It is applied last, so the
//! weights are always in `S`; on `S`, `|Ĝ − Ŵ0ᵀh| ≤ M‖h‖ ≤ M·√n` (every `h_j ≤ 1`; in flight
//! `‖h‖ ∈ [1.8, 2.12]` for the default network, so the default `M = 0.25` 1/kg keeps `Ĝ` within
//! about ±0.6·G_nom of `Ŵ0ᵀh`, `M = 0.12` within ±0.3·G_nom). The clamp of `Ĝ` remains. The projection is combinable with every law;
//! it bounds the whole weight vector in parameter space, unlike the clamp of `Ĝ`, which only
//! bounds the current output along the current `h` and lets the orthogonal components drift.

//!
//! # Parameters (the same on all three axes; `gamma` is the shared γ of eq. 22)
//!
//! | parameter | unit | default | range | used by |
//! |---|---|---|---|---|
//! | `adaptive_law` | – | `paper` | `paper`, `e_modification`, `normalized` | – |
//! | `e_modification_nu` | N·kg | 100 | ≥ 0 | `e_modification` |
//! | `normalization_force` | N | 1 | > 0 (declared ≤ 1e6) | `normalized` |
//! | `weight_projection` | Boolean | false | – | every law |
//! | `weight_projection_radius` | 1/kg | 0.25 | > 0 (declared ≤ 1000) | `weight_projection` |
//!
//! # Measured: the high-gain finding, and how the defaults were chosen
//!
//! **Why γ = 1000 misbehaves.** Linearised about a trim `u`, eq. (22) and (21) give
//! `δu̇ = γ‖h‖²u²/Ĝ · s`: through the plant gain `b0` the weight loop closes a third-order loop
//! `δë' ≈ −K(Ξ12 e + Ξ22 ė)`, `K = γ‖h‖²u²b0/Ĝ`, whose crossover is
//! `ω_a ≈ |u|·‖h‖·√(γΞ22·b0/Ĝ)`. It grows with `|u|`: on z at hover (`u = mg = 11.8 N`,
//! `‖h‖ = 2.12`, `Ξ22 = 0.075`) `ω_a = 216 rad/s = 34 Hz` for γ = 1000 (11 Hz for γ = 100),
//! on x and y `18 rad/s ≈ 2.9 Hz` per newton of `|u|` (γ = 1000). 34 Hz is ten times the ESO
//! bandwidth (3.2 Hz) and far above the 20 ms rotor lag of the realistic plant (77° of phase at
//! 34 Hz). On the ideal plant this high-gain loop acts as extra fast feedback and *helps* Case 1
//! (z RMSE 0.0106 m against 0.0383 m with the network frozen); with the rotor lag it limit-cycles
//! between the `Ĝ` bounds. The normalisation divides `K` by `m² = 1 + ‖h‖²u²/ū²`, so
//! `ω_a → ū·√(γΞ22) = 8.7 rad/s = 1.4 Hz` on z for `ū = 1 N` (x and y unchanged while
//! `|u|‖h‖ ≪ ū`); the e-modification does not move the crossover but adds the weight-error
//! decay rate `γν|s|` (200 1/s at `|s| = 0.002 m·s`), i.e. damping that grows with the error;
//! the weight projection changes neither, it only bounds the weight excursion in parameter space
//! (with `M = 0.25` it is rarely reached before the `Ĝ` clamp).
//!
//! **Rule, written before the measurements.** E = sum over the axes of the experiment's mean |e|
//! after the onset (t ≥ 10 s); C1 = sum of the Case 1 (ideal) RMSE, whole run. Each law's own
//! parameter from the grids ν ∈ {10, 100, 1000}, ū ∈ {0.3, 1, 3} N, M ∈ {0.06, 0.12, 0.25} 1/kg
//! (seed 1): lowest E with C1 ≤ 1.10 × the paper's; if none qualifies, the pilot's value. The
//! default law among {paper, e_modification, normalized} × {projection off, on} and the paper's
//! law with γ = 100, `Ĝ ∈ [0.7, 1.3]/m`: lowest median E over seeds 1–5 with median C1 no worse
//! than the paper's and no lost flight; if none qualifies, `paper` stays the default.
//!
//! Tuning (seed 1; E in m, C1 relative to the paper's 0.1741 m): ν = 10: E 0.285, 1.01×;
//! **ν = 100: 0.0133, 1.08×**; ν = 1000: 0.0098, 1.40×. ū = 0.3 N: 0.0170, 1.18×; ū = 1 N:
//! 0.0135, 1.36×; ū = 3 N: 0.267, 1.16× (none qualifies: **ū = 1 N**, the pilot's). M = 0.06:
//! 0.0102, 1.25×; M = 0.12: 0.0259, 1.12×; **M = 0.25: 0.381, 1.01×** — the radius trades the
//! experiment against Case 1 monotonically; no radius helps both.
//!
//! Medians over seeds 1–5 (`scripts/fly run SCENARIO --algorithms eso_rbf --seed N --set
//! controller.adaptive_law=…`; “bound” = share of the samples after the onset with `Ĝ` on
//! `g_hat_min` or `g_hat_max`, x/y/z; Δu1 = std of the per-sample difference of u1, N;
//! realistic Case 1 = `--set plant.rotor_model=first_order --set plant.measurement_noise=true`):
//!
//! | law | experiment mean abs e, m | bound % | Δu1 | Case 1 RMSE, m | bound % | Δu1 | realistic Case 1 RMSE, m | bound % | Δu1 |
//! |---|---|---|---|---|---|---|---|---|---|
//! | paper | 0.2210 / 0.0709 / 0.0135 | 82/70/13 | 5.84 | 0.0858 / 0.1232 / 0.0106 | 85/85/7 | 3.03 | 0.428 / 0.500 / 0.225 | 91/93/62 | 4.10 |
//! | e_modification, ν = 100 | 0.0089 / 0.0038 / 0.0009 | 0/0/0 | 4.01 | 0.0860 / 0.1239 / 0.0201 | 34/37/1 | 2.21 | 0.426 / 0.606 / 0.249 | 55/60/20 | 2.98 |
//! | normalized, ū = 1 N | 0.0044 / 0.0053 / 0.0030 | 0/55/0 | 0.13 | 0.1030 / 0.1431 / 0.0495 | 77/71/2 | 0.61 | 0.415 / 0.556 / 0.329 | 73/74/34 | 0.65 |
//! | paper + projection, M = 0.25 | 0.2513 / 0.0688 / 0.0152 | 80/66/4 | 5.53 | 0.0868 / 0.1231 / 0.0125 | 81/81/1 | 3.18 | 0.529 / 0.571 / 0.225 | 81/83/29 | 3.91 |
//! | e_modification + projection | 0.0089 / 0.0038 / 0.0009 | 0/0/0 | 4.01 | 0.0860 / 0.1239 / 0.0201 | 34/37/1 | 2.21 | 0.476 / 0.628 / 0.211 | 56/62/20 | 3.04 |
//! | normalized + projection | 0.0041 / 0.0053 / 0.0030 | 0/56/0 | 0.13 | 0.1006 / 0.1419 / 0.0426 | 78/71/0 | 0.61 | 0.371 / 0.586 / 0.312 | 73/72/21 | 0.66 |
//! | paper, γ = 100, Ĝ ∈ [0.7, 1.3]/m | 0.0047 / 0.0048 / 0.0008 | 12/64/0 | 0.96 | 0.0919 / 0.1307 / 0.0275 | 85/82/56 | 1.29 | 0.398 / 0.666 / 0.254 | 88/89/81 | 1.15 |
//! | paper, γ = 0 (frozen) | 0.0046 / 0.0038 / 0.0023 | 0/0/0 | 0.12 | 0.1064 / 0.1459 / 0.0383 | 0/0/0 | 0.43 | 0.485 / 0.594 / 0.312 | 0/0/0 | 0.54 |
//! | ladrc (reference) | 0.0066 / 0.0051 / 0.0031 | – | 0.10 | 0.0877 / 0.1289 / 0.0463 | – | 0.35 | 0.404 / 0.462 / 0.307 | – | 0.41 |
//!
//! Median E / C1 (m): paper 0.299 / 0.223; e_modification 0.0135 / 0.242 (1.08×); normalized
//! 0.0131 / 0.289 (1.29×); paper + projection 0.308 / 0.227 (1.02×); e_modification +
//! projection 0.0135 / 0.242; normalized + projection 0.0128 / 0.276 (1.24×); γ = 100 with
//! tight bounds 0.0105 / 0.256 (1.15×); γ = 0 0.0109 / 0.301 (1.35×). Every robust law cuts the
//! experiment error by a factor 20–30 and every one of them raises Case 1 (the high-gain loop
//! was what made the paper's law good there), so by the rule **`paper` stays the default**
//! (no table of the paper's scenarios changes). The realistic Case 1 (rotor lag, noise, ±5 m/s² wind) is
//! at the edge of the vehicle's authority for every eso_rbf variant: at least one of the five
//! seeds ends "lost" (error above 2 m in the last tenth of the run) for every variant except paper + projection,
//! including the frozen network; ladrc lost none.

use super::rbf::RbfNetwork;

fmi2::enumeration! {
    /// The weight update (an FMI enumeration, 1-based).
    #[derive(Default)]
    AdaptiveLaw, "adaptive_law", "AdaptiveLaw", "The weight update of the ESO-RBF law (eq. 22 or a robust version)." {
        /// Eq. (22) as printed, with the clamp of Ĝ (errata item 9).
        #[default]
        Paper = 1, "paper", "Eq. (22) with the projection of G-hat onto [g_hat_min, g_hat_max] (errata item 9).";
        /// Narendra–Annaswamy e-modification, leakage centred on the initial weights.
        EModification = 2, "e_modification", "Eq. (22) plus the leakage -gamma*nu*|s|*(W - W0) (Narendra & Annaswamy 1987), backward Euler.";
        /// Ioannou–Sun normalised gradient.
        Normalized = 3, "normalized", "Eq. (22) divided by m^2 = 1 + |h|^2 u^2 / u_ref^2 (Ioannou & Sun 1996, ch. 8).";
    }
}

/// One weight step of the selected law on `rbf` (whose stored `h` is this sample's), before the
/// norm cap and the projections. `s` = QᵀΞΘ (m·s), `u` (N), `n2 = ‖h‖²`, `w0` the initial
/// weights. Returns whether the weights changed. A non-finite step leaves the weights
/// unchanged (the paper's guard); an infinite leakage puts them on `Ŵ0`.
#[allow(clippy::too_many_arguments)]
#[inline]
pub fn step(
    law: AdaptiveLaw,
    rbf: &mut RbfNetwork,
    w0: &[f64],
    dt_gamma: f64,
    s: f64,
    u: f64,
    n2: f64,
    nu: f64,
    u_ref: f64,
) -> bool {
    match law {
        AdaptiveLaw::Paper => {
            let scale = -dt_gamma * s * u;
            if scale != 0.0 && scale.is_finite() {
                rbf.add_along_h(scale);
                true
            } else {
                false
            }
        }
        AdaptiveLaw::Normalized => {
            let r = u / u_ref;
            let m2 = 1.0 + n2 * r * r;
            let scale = -dt_gamma * s * u / m2;
            if scale != 0.0 && scale.is_finite() {
                rbf.add_along_h(scale);
                true
            } else {
                false
            }
        }
        AdaptiveLaw::EModification => {
            let mut scale = -dt_gamma * s * u;
            if !scale.is_finite() {
                scale = 0.0;
            }
            let a = dt_gamma * nu * s.abs();
            if a == 0.0 {
                if scale != 0.0 {
                    rbf.add_along_h(scale);
                    return true;
                }
                return false;
            }
            if a.is_finite() {
                rbf.step_with_leakage(scale, w0, 1.0 / (1.0 + a));
            } else {
                rbf.set_weights(w0);
            }
            true
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::eso_rbf::{Adaptation, EsoRbf, EsoRbfParams};
    use super::super::law::{Axis, AxisLaw, AxisReference};
    use super::super::rbf::H_NORM2_MIN;
    use super::AdaptiveLaw;

    use crate::control::differentiator::testkit::ctx;

    /// A 64-bit LCG (Knuth's MMIX constants): reproducible pseudo-random numbers in [−1, 1).
    struct Lcg(u64);
    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        }
    }

    /// FNV-1a over the bits of every control, gain and weight of a 20 s run on a double
    /// integrator with a wrong mass, a disturbance, measurement noise and, from 12 s on, hostile
    /// measurement jumps (errors up to 1e6 m): the record of the law's trajectory.
    pub(super) fn trajectory_hash(p: &EsoRbfParams, axis: Axis) -> u64 {
        let c = ctx(axis);
        let mut law = EsoRbf::new(p, &c).unwrap();
        let mut rng = Lcg(12345 + axis.index() as u64);
        let (mut x, mut v, dt) = (0.0f64, 0.0f64, 1e-3);
        let reference = |t: f64| AxisReference {
            pos: 1.0 + libm::sin(0.5 * t),
            vel: 0.5 * libm::cos(0.5 * t),
            acc: -0.25 * libm::sin(0.5 * t),
        };
        law.reset(x, &reference(0.0));
        let mut hash = 0xcbf2_9ce4_8422_2325u64;
        let mut mix = |b: u64| {
            for k in 0..8 {
                hash ^= (b >> (8 * k)) & 0xff;
                hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
            }
        };
        for k in 0..20_000i32 {
            let t = f64::from(k) * dt;
            let mut y = x + 2e-3 * rng.next();
            if k >= 12_000 && k % 97 < 5 {
                y += 10f64.powi(k % 7) * rng.next();
            }
            let u = law.update(y, &reference(t));
            let ua = u.clamp(-40.0, 40.0);
            law.applied(ua);
            let e = law.estimates();
            mix(u.to_bits());
            mix(e.gain.to_bits());
            for w in law.weights() {
                mix(w.to_bits());
            }
            let a = ua / 1.5 - c.gravity + 2.0 * libm::sin(1.3 * t) + 0.5 * rng.next();
            x += v * dt + 0.5 * a * dt * dt;
            v += a * dt;
        }
        hash
    }

    /// The recorded trajectories of the paper's law, for both discretisations and all axes, bit
    /// for bit (they change only with a commit that says why: the law's arithmetic or libm's).
    #[test]
    fn paper_law_reproduces_the_recorded_trajectories() {
        let mut got = Vec::new();
        for adaptation in Adaptation::ALL {
            for gamma in [1000.0, 100.0] {
                for axis in [Axis::X, Axis::Z] {
                    let p = EsoRbfParams {
                        adaptation,
                        gamma,
                        ..EsoRbfParams::preset()
                    };
                    got.push(trajectory_hash(&p, axis));
                }
            }
        }
        println!("recorded trajectory hashes: {got:#018x?}");
        assert_eq!(got, RECORDED);
    }

    const RECORDED: [u64; 8] = [
        0xf267_5d17_4dd6_2c6e,
        0x2f5f_ff0b_45c8_0ab2,
        0xfc33_3339_cc15_9241,
        0xf1bf_f81f_7bc5_605a,
        0x675a_ca87_83aa_847f,
        0xf007_7554_efdb_2826,
        0xd972_3d67_ce8c_bfe1,
        0x99eb_7325_bd8b_65df,
    ];

    /// Every law, with and without the weight projection, on long hostile sequences
    /// (pseudo-random references and measurements from 1e-3 to 1e7 m, reference jumps, NaN-free
    /// but absurd): Ĝ stays in [g_hat_min, g_hat_max], u and the weights stay finite, ‖Ŵ‖ stays
    /// bounded, and with the projection the weights never leave the ball ‖Ŵ − Ŵ0‖ ≤ M.
    #[test]
    fn every_law_keeps_the_gain_bounded_under_hostile_inputs() {
        for law_kind in AdaptiveLaw::ALL {
            for weight_projection in [false, true] {
                for adaptation in Adaptation::ALL {
                    for axis in [Axis::X, Axis::Z] {
                        let p = EsoRbfParams {
                            adaptive_law: law_kind,
                            weight_projection,
                            adaptation,
                            ..EsoRbfParams::preset()
                        };
                        let mut law = EsoRbf::new(&p, &ctx(axis)).unwrap();
                        law.reset(0.0, &AxisReference::default());
                        let w0 = law.initial_weights().to_vec();
                        let mut rng = Lcg(7 + axis.index() as u64);
                        let mut worst_ball = 0.0f64;
                        for k in 0..60_000u64 {
                            let mag = 10f64.powi((k % 11) as i32 - 3);
                            let r = AxisReference {
                                pos: mag * rng.next(),
                                vel: mag * rng.next(),
                                acc: 20.0 * rng.next(),
                            };
                            let y = if k % 5 == 0 {
                                mag * rng.next()
                            } else {
                                rng.next()
                            };
                            let u = law.update(y, &r);
                            assert!(u.is_finite(), "{law_kind:?} sample {k}: u = {u}");
                            let e = law.estimates();
                            assert!(
                                e.gain >= p.for_nominal_gain(1.0 / 1.2).g_hat_min
                                    && e.gain <= p.for_nominal_gain(1.0 / 1.2).g_hat_max,
                                "{law_kind:?} {adaptation:?} sample {k}: Ĝ = {}",
                                e.gain
                            );
                            let bound = 2.0 * p.weight_norm_max
                                + p.for_nominal_gain(1.0 / 1.2).g_hat_max / H_NORM2_MIN.sqrt();
                            assert!(e.weight_norm.is_finite() && e.weight_norm <= bound);
                            let d: f64 = law
                                .weights()
                                .iter()
                                .zip(&w0)
                                .map(|(a, b)| (a - b) * (a - b))
                                .sum::<f64>()
                                .sqrt();
                            if weight_projection {
                                assert!(
                                    d <= p.weight_projection_radius * (1.0 + 1e-12),
                                    "{law_kind:?} sample {k}: ‖Ŵ − Ŵ0‖ = {d}"
                                );
                            }
                            worst_ball = worst_ball.max(d);
                            law.applied(u.clamp(-30.0, 30.0));
                        }
                        if weight_projection {
                            // The projection was active (the set is reached, not avoided).
                            assert!(
                                worst_ball > 0.999 * p.weight_projection_radius,
                                "{law_kind:?}: {worst_ball}"
                            );
                        }
                    }
                }
            }
        }
    }

    /// The robust laws really differ from the paper's on the recorded run, and with γ = 0 every
    /// law is the frozen network (the same controls bit for bit).
    #[test]
    fn laws_differ_with_adaptation_and_agree_without() {
        let hash = |adaptive_law, weight_projection, gamma| {
            let p = EsoRbfParams {
                adaptive_law,
                weight_projection,
                gamma,
                ..EsoRbfParams::preset()
            };
            trajectory_hash(&p, Axis::Z)
        };
        let paper = hash(AdaptiveLaw::Paper, false, 1000.0);
        for l in AdaptiveLaw::ALL {
            for wp in [false, true] {
                if (l, wp) != (AdaptiveLaw::Paper, false) {
                    assert_ne!(hash(l, wp, 1000.0), paper, "{l:?} {wp}");
                }
                assert_eq!(
                    hash(l, wp, 0.0),
                    hash(AdaptiveLaw::Paper, false, 0.0),
                    "{l:?} {wp}"
                );
            }
        }
    }

    /// Each law tracks on a double integrator 30 % heavier than nominal with a disturbance
    /// (the test of eso_rbf.rs, every law and the projection).
    #[test]
    fn every_law_tracks_with_a_wrong_mass() {
        for adaptive_law in AdaptiveLaw::ALL {
            for weight_projection in [false, true] {
                let p = EsoRbfParams {
                    adaptive_law,
                    weight_projection,
                    ..EsoRbfParams::preset()
                };
                let mut law = EsoRbf::new(&p, &ctx(Axis::Z)).unwrap();
                let (mut x, mut v, dt) = (0.0f64, 0.0f64, 1e-3);
                let reference = |t: f64| AxisReference {
                    pos: 1.0 + libm::sin(0.5 * t),
                    vel: 0.5 * libm::cos(0.5 * t),
                    acc: -0.25 * libm::sin(0.5 * t),
                };
                law.reset(x, &reference(0.0));
                let mut max_late = 0.0f64;
                for k in 0..30_000 {
                    let t = k as f64 * dt;
                    let r = reference(t);
                    let u = law.update(x, &r).clamp(0.0, 30.0);
                    law.applied(u);
                    let a = u / 1.56 - 9.8 + libm::cos(0.7 * t) + 0.5;
                    x += v * dt + 0.5 * a * dt * dt;
                    v += a * dt;
                    if t > 10.0 {
                        max_late = max_late.max((r.pos - x).abs());
                    }
                }
                println!("{adaptive_law:?}, projection {weight_projection}: max |e| after 10 s = {max_late:.4} m");
                assert!(
                    max_late < 0.02,
                    "{adaptive_law:?} {weight_projection}: {max_late}"
                );
            }
        }
    }

    /// Saving the state mid-run and loading it into a freshly built law continues bit for bit
    /// (the robust laws add no state: Ŵ0 is derived from the parameters).
    #[test]
    fn state_round_trip_continues_bit_for_bit() {
        use fmi2::persist::{Persist, StateReader, StateWriter};
        let p = EsoRbfParams {
            adaptive_law: AdaptiveLaw::EModification,
            weight_projection: true,
            ..EsoRbfParams::preset()
        };
        let c = ctx(Axis::Z);
        let mut a = EsoRbf::new(&p, &c).unwrap();
        let r = |k: usize| AxisReference {
            pos: libm::sin(k as f64 * 1e-3),
            vel: libm::cos(k as f64 * 1e-3),
            acc: 0.0,
        };
        a.reset(0.0, &r(0));
        for k in 0..3000 {
            let u = a.update(0.3 * libm::sin(k as f64 * 7e-3), &r(k));
            a.applied(u.clamp(0.0, 30.0));
        }
        let mut w = StateWriter::new();
        a.save(&mut w);
        let bytes = w.into_bytes();
        let mut b = EsoRbf::new(&p, &c).unwrap();
        b.load(&mut StateReader::new(&bytes)).unwrap();
        for k in 3000..6000 {
            let y = 0.3 * libm::sin(k as f64 * 7e-3);
            let (ua, ub) = (a.update(y, &r(k)), b.update(y, &r(k)));
            assert_eq!(ua.to_bits(), ub.to_bits(), "sample {k}");
            a.applied(ua.clamp(0.0, 30.0));
            b.applied(ub.clamp(0.0, 30.0));
        }
        assert_eq!(a.weights(), b.weights());
    }

    #[test]
    fn validation_of_the_new_parameters() {
        let d = EsoRbfParams::preset();
        for (p, msg) in [
            (
                EsoRbfParams {
                    e_modification_nu: -1.0,
                    ..d
                },
                "e_modification_nu = -1",
            ),
            (
                EsoRbfParams {
                    normalization_force: 0.0,
                    ..d
                },
                "normalization_force = 0",
            ),
            (
                EsoRbfParams {
                    weight_projection_radius: 0.0,
                    ..d
                },
                "weight_projection_radius = 0",
            ),
            (
                EsoRbfParams {
                    normalization_force: f64::NAN,
                    ..d
                },
                "normalization_force = NaN",
            ),
        ] {
            let e = p.validate().unwrap_err();
            assert!(e.contains(msg), "{e}");
        }
        for l in AdaptiveLaw::ALL {
            assert_eq!(AdaptiveLaw::from_index(l.index()), Some(l));
            assert_eq!(AdaptiveLaw::from_name(l.name()), Some(l));
        }
        assert_eq!(AdaptiveLaw::from_index(4), None);
        assert_eq!(AdaptiveLaw::default(), AdaptiveLaw::Paper);
    }
}
